/* ABI fixture: a parameter spec whose default (1) lies below its own minimum (2). */
#define FX_ID "spec_outside"
#define FX_SPEC_MIN 2.0
#include "fixture.h"
