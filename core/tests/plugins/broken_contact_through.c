/* check-plugin fixture: a contact that lets a fast body through, the restitution law (r = 0,
 * body moved out) acting only while the overlap is below dx/20: a body that crosses that zone
 * in one step (faster than dx/20/dt = 1.3 m/s at the case's step) tunnels through the wall.
 * The no-penetration check fails (slow impacts and a resting body are caught). */
#define CF_ID "contact_through"
#define CF_RESPOND through_respond
#define CF_PARAMS NULL
#define CF_FLAGS SPH2D_CONTACT_SHIFTS
#include "contact_fixture.h"

static int through_respond(void *state, const sph2d_contact_batch *batch, sph2d_contact_response *out)
{
    (void)state;
    for (size_t i = 0; i < batch->n; i++) {
        const sph2d_contact_pair *c = sph2d_contact_pair_at(batch, i);
        sph2d_contact_response *o = sph2d_contact_response_at(batch, out, i);
        if (!(c->gap < 0.0 && c->gap > -batch->spacing / 20.0))
            continue;
        double un = c->a->vx * c->nx + c->a->vy * c->ny;
        if (un < 0.0)
            o->vx_a -= un * c->nx, o->vy_a -= un * c->ny;
        o->active = 1;
        o->sx_a = -c->gap * c->nx, o->sy_a = -c->gap * c->ny;
    }
    return SPH2D_OK;
}
