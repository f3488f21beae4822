/* ABI fixture: a kernel built for a later minor version (2.9), whose descriptor is 32 bytes
 * longer: a 2.0 host reads the fields it knows and must accept it. */
#define FX_ID "newer_minor"
#define FX_ABI ((SPH2D_ABI_MAJOR << 16) | 9u)
#define FX_PAD 32
#define FX_SIZE (sizeof(sph2d_plugin_descriptor) + 32u)
#include "fixture.h"
