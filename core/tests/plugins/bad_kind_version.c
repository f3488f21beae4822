/* ABI fixture: a 2.0 descriptor whose function table says it follows ABI 3.0. */
#define FX_ID "kind_version"
#define FX_KIND_VERSION (((SPH2D_ABI_MAJOR + 1u) << 16) | 0u)
#include "fixture.h"
