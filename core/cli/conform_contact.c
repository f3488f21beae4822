/* Conformance checks of a contact plugin: not written yet. */
#include "conform.h"

void conform_contact(conform_ctx *c) { conform_row(c, "checks", 0.0, 0.0, CONFORM_NA, "no checks of this kind yet"); }
