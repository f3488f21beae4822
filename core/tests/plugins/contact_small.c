/* A contact law whose function table claims fewer bytes than ABI 2.0's layout: refused. */
#define CF_ID "small"
#define CF_SIZE (SPH2D_CONTACT_FUNCTIONS_SIZE_2_0 - 8u)
#define CF_RESPOND small_respond
#define CF_PARAMS NULL
#include "contact_fixture.h"

static int small_respond(void *state, const sph2d_contact_batch *batch, sph2d_contact_response *out)
{
    (void)state, (void)batch, (void)out;
    return SPH2D_OK;
}
