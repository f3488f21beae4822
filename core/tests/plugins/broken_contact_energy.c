/* check-plugin fixture: a contact that creates energy, the restitution law (r = 0, body moved
 * out of the contact zone) with a tangential factor of 1.2: v2.t = 1.2 v1.t speeds up a body
 * sliding on the wall.  The energy check fails (a body at rest has no tangential speed). */
#define CF_ID "contact_energy"
#define CF_RESPOND energy_respond
#define CF_PARAMS NULL
#define CF_FLAGS SPH2D_CONTACT_SHIFTS
#include "contact_fixture.h"

static int energy_respond(void *state, const sph2d_contact_batch *batch, sph2d_contact_response *out)
{
    (void)state;
    for (size_t i = 0; i < batch->n; i++) {
        const sph2d_contact_pair *c = sph2d_contact_pair_at(batch, i);
        sph2d_contact_response *o = sph2d_contact_response_at(batch, out, i);
        if (!(c->gap < 0.0))
            continue;
        double un = c->a->vx * c->nx + c->a->vy * c->ny, ut = -c->a->vx * c->ny + c->a->vy * c->nx;
        un = un < 0.0 ? 0.0 : un;
        ut *= 1.2;
        o->active = 1;
        o->vx_a = un * c->nx - ut * c->ny, o->vy_a = un * c->ny + ut * c->nx;
        o->sx_a = -c->gap * c->nx, o->sy_a = -c->gap * c->ny;
    }
    return SPH2D_OK;
}
