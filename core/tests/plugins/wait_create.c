/* ABI fixture: a kernel whose create() waits for a signal, then fails (the signal tests). */
#define FX_ID "wait_create"
#define FX_WAIT_CREATE 1
#include "fixture.h"
