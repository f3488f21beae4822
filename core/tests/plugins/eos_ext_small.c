/* ABI fixture: an EOS whose internal energy extension claims fewer bytes than ABI 2.0's
 * layout of sph2d_eos_internal_energy_ext: its instance is refused when it is created. */
#define LF_ID "ext_small"
#define LF_KIND LF_EOS
#define LF_EOS_EXTENSION small_extension
#include "law_fixture.h"

static int small_energy(void *state, const sph2d_eos_block *block, double *e)
{
    (void)state, (void)block, (void)e;
    return SPH2D_OK;
}

static const sph2d_eos_internal_energy_ext small_ext = {8u, SPH2D_ABI_VERSION, small_energy};

static const void *small_extension(void *state, const char *id)
{
    (void)state;
    return strcmp(id, SPH2D_EXT_EOS_INTERNAL_ENERGY) == 0 ? &small_ext : NULL;
}
