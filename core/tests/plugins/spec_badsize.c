/* ABI fixture: a parameter spec whose struct_size is smaller than ABI 2.0's. */
#define FX_ID "spec_badsize"
#define FX_SPEC_SIZE 8u
#include "fixture.h"
