/* check-plugin fixture: an EOS whose create() fails with a message. */
#define LF_ID "eos_create"
#define LF_KIND LF_EOS
#define LF_CREATE failing_create
#include "law_fixture.h"

static int failing_create(const sph2d_host *host, void **state)
{
    (void)state;
    host->error(host->ctx, SPH2D_ERR_PARAM, "deliberate failure in create()");
    return SPH2D_ERR_PARAM;
}
