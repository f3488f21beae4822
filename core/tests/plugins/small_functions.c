/* ABI fixture: a kernel whose function table claims fewer bytes than ABI 2.0's layout. */
#define FX_ID "small_functions"
#define FX_FUNCTIONS_SIZE (SPH2D_KERNEL_FUNCTIONS_SIZE_2_0 - 8u)
#include "fixture.h"
