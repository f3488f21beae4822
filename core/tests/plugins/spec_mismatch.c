/* ABI fixture: create() reads "scale" with a default of 2 where the spec declares 1. */
#define FX_ID "spec_mismatch"
#define FX_READ_DEFAULT 2.0
#include "fixture.h"
