/* ABI fixture: a kernel descriptor claiming fewer bytes than ABI 2.0's layout. */
#define FX_ID "small"
#define FX_SIZE (SPH2D_PLUGIN_DESCRIPTOR_SIZE_2_0 - 8u)
#include "fixture.h"
