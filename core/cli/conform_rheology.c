/* Conformance checks of a rheology plugin: not written yet. */
#include "conform.h"

void conform_rheology(conform_ctx *c) { conform_row(c, "checks", 0.0, 0.0, CONFORM_NA, "no checks of this kind yet"); }
