/* ABI fixture: a parameter spec whose name is not lower_snake_case. */
#define FX_ID "spec_badname"
#define FX_SPEC_NAME "Scale factor"
#include "fixture.h"
