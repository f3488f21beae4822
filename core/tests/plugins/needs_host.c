/* ABI fixture: a kernel that needs a host extension no host of ABI 2.0 offers: its create()
 * refuses with SPH2D_ERR_UNSUPPORTED (plugin.h, sph2d_host.get_extension). */
#define FX_ID "needs_host"
#define FX_NEEDS_HOST_EXT "sph2d.host.example/1"
#include "fixture.h"
