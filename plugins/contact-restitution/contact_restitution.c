/* Contact plugin "restitution": the velocity-projection law of Cebron & Sigrist (section 4.1),
 * an impulse law that also moves the body back out of the contact zone. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "sph2d/plugin.h"

/* Cebron & Sigrist, section 4.1 (eqs. 16-19): a body is in contact with a wall when their
 * particles are closer than the initial spacing (the host's gap < 0) and the load presses it
 * on the wall, n.F <= 0.  Its velocity relative to the wall, v1, then becomes v2 with
 *     v2.n = -r v1.n,     v2.t = f v1.t                          (the normal n, tangent t)
 * r the coefficient of restitution, f the tangential one (1: no friction).  The seed projects
 * the velocity estimated at the end of the step, v1 = v^n + dt F/M (for the inelastic case
 * r = 0 the dt F/M term is what keeps a body on the wall); sph2d calls the law after the
 * step, so the body's velocity then is that estimate, its dt F/M term included.  The body
 * is then moved along n by -gap, out of the contact zone: a body at rest on a wall is put
 * back on it every step (it sinks g dt^2/2 a step and is shifted out), with v2.n = 0.
 * f acts at every step in contact, so a body sliding on a wall loses its tangential
 * velocity at the rate -ln(f)/dt: the friction depends on the step (the seed's law).
 *
 * This law's readings where the seed is silent:
 *   - with r > 0 the normal velocity is reversed where the body met the surface, not at the
 *     end of the step: the normal motion of the step, x(t) with the loads' relative
 *     acceleration a_n held constant (the symplectic step's, exactly), is traced back from
 *     the end state (gap, v1.n) to the crossing x = 0 at u before the end (within the step;
 *     at its start if the body was already in the zone), the velocity there,
 *     v_c = v1.n - a_n u, becomes -r v_c, and the motion goes on for u:
 *         v2.n = -r v_c + a_n u,     gap2 = -r v_c u + a_n u^2 / 2;
 *     the body is moved by gap2 - gap.  Reversing v1.n itself, after a step of the load,
 *     gives a body at rest on a wall a bounce of g dt each step and each bounce g dt more
 *     (with r = 1, 0.04 m/s after 0.2 s at dt = 1e-4 s).  When the motion so continued is
 *     still into the surface (gap2 <= 0 and v2.n <= 0: a body pressed on it, not bouncing
 *     off) the inelastic answer applies, v2.n = 0 on the surface; gap2 < 0 with v2.n > 0
 *     puts it on the surface leaving.  r = 0 is the seed's projection exactly;
 *   - v1 is the velocity of G relative to the other side's velocity at the contact point; a
 *     body already leaving (v1.n >= 0) keeps its normal velocity (only the shift applies);
 *   - between two free bodies the change of relative velocity and the shift are shared in
 *     proportion to the inverse masses, so that momentum is conserved;
 *   - rotation "slide" (default) leaves omega as it is (the seed's law acts on the velocity
 *     of G only); "roll" stops the contact point's slip on a wall (or an imposed body) by a
 *     tangential impulse J t at the contact point p, after the projection: it changes V by
 *     J t / M and omega by J (q x t) / I_G (q = p - G), so that the slip
 *     u = (V + omega e_z x q - v_other(p)).t becomes 0 with
 *         J = -u / (1/M + (q x t)^2 / I_G),
 *     the impulse of a perfectly rough contact (Brach, "Mechanical Impact Dynamics", the
 *     sticking case): it changes the kinetic energy by -u^2 / (2 (1/M + (q x t)^2 / I_G)),
 *     never more. */

enum { ROT_SLIDE = 0, ROT_ROLL = 1 };

typedef struct rs_state {
    double r, f;
    int rotation;
} rs_state;

static int rs_create(const sph2d_host *host, void **state)
{
    rs_state v;
    const char *rot = NULL;
    int rc;
    if ((rc = host->param_double(host->ctx, "restitution", 0.0, &v.r)) != SPH2D_OK ||
        (rc = host->param_double(host->ctx, "friction", 1.0, &v.f)) != SPH2D_OK ||
        (rc = host->param_string(host->ctx, "rotation", "slide", &rot)) != SPH2D_OK)
        return rc;
    if (strcmp(rot, "slide") == 0)
        v.rotation = ROT_SLIDE;
    else if (strcmp(rot, "roll") == 0)
        v.rotation = ROT_ROLL;
    else {
        host->error(host->ctx, SPH2D_ERR_PARAM,
                    "restitution: parameter rotation must be \"slide\" or \"roll\"");
        return SPH2D_ERR_PARAM;
    }
    rs_state *s = malloc(sizeof *s);
    if (s == NULL) {
        host->error(host->ctx, SPH2D_ERR_NOMEM, "restitution: out of memory");
        return SPH2D_ERR_NOMEM;
    }
    *s = v;
    *state = s;
    return SPH2D_OK;
}

static void rs_destroy(void *state) { free(state); }

/* The normal answer of an approaching contact with r > 0 (above): v2.n and the body's
 * normal displacement, from the end state gap < 0, un < 0, the relative normal acceleration
 * an of the loads and the step dt. */
static void rs_bounce(double r, double gap, double un, double an, double dt, double *un2, double *move)
{
    /* the crossing: gap - un u + an u^2 / 2 = 0 for the smallest u > 0, by the form of the
     * root that does not cancel (gap < 0 and -un > 0); none, or u > dt: the step's start */
    double A = 0.5 * an, B = -un, disc = B * B - 4.0 * A * gap, u = dt;
    if (disc >= 0.0) {
        double den = -B - sqrt(disc);
        if (den < 0.0 && 2.0 * gap / den < dt)
            u = 2.0 * gap / den;
    }
    double vc = un - an * u, v2 = -r * vc + an * u, x2 = -r * vc * u + 0.5 * an * u * u;
    if (!(vc < 0.0) || (x2 <= 0.0 && v2 <= 0.0)) /* not met approaching, or still pressed */
        v2 = 0.0, x2 = 0.0;                        /* into the surface: the inelastic answer */
    else if (x2 < 0.0) /* leaving, but not yet out: from the surface */
        x2 = 0.0;
    *un2 = v2;
    *move = x2 - gap;
}

static int rs_respond(void *state, const sph2d_contact_batch *batch, sph2d_contact_response *out)
{
    const rs_state *s = state;
    for (size_t i = 0; i < batch->n; i++) {
        const sph2d_contact_pair *c = sph2d_contact_pair_at(batch, i);
        sph2d_contact_response *o = sph2d_contact_response_at(batch, out, i);
        const sph2d_contact_side *a = c->a, *b = c->b;
        const double nx = c->nx, ny = c->ny, tx = -ny, ty = nx;
        /* pressed on the other side: the relative acceleration of the loads along n <= 0 */
        double press = nx * (a->fx * a->inv_mass - b->fx * b->inv_mass) +
                       ny * (a->fy * a->inv_mass - b->fy * b->inv_mass);
        if (!(c->gap < 0.0) || press > 0.0)
            continue;
        double wx, wy; /* the other side at the contact point */
        sph2d_contact_point_velocity(b, c->px, c->py, &wx, &wy);
        double un = (a->vx - wx) * nx + (a->vy - wy) * ny;
        double ut = (a->vx - wx) * tx + (a->vy - wy) * ty;
        double un2 = un < 0.0 ? -s->r * un : un; /* eq. 16-17 */
        double ut2 = s->f * ut;                  /* eq. 18-19 */
        double move = -c->gap;                   /* out of the contact zone: gap -> 0 */
        if (s->r > 0.0 && un < 0.0)              /* reversed where it met the surface */
            rs_bounce(s->r, c->gap, un, press, batch->dt, &un2, &move);
        double w = a->inv_mass + b->inv_mass;
        double sa = w > 0.0 ? a->inv_mass / w : 1.0, sb = w > 0.0 ? b->inv_mass / w : 0.0;
        double dn = un2 - un, dtan = ut2 - ut;
        double dvx = dn * nx + dtan * tx, dvy = dn * ny + dtan * ty;
        o->active = 1;
        o->vx_a = a->vx + sa * dvx;
        o->vy_a = a->vy + sa * dvy;
        o->vx_b = b->vx - sb * dvx;
        o->vy_b = b->vy - sb * dvy;
        o->sx_a = move * sa * nx;
        o->sy_a = move * sa * ny;
        o->sx_b = -move * sb * nx;
        o->sy_b = -move * sb * ny;
        if (s->rotation == ROT_ROLL && !b->movable && a->inv_inertia > 0.0) {
            /* the sticking impulse (above): lever = (q x t)_z, (e_z x q).t = lever too */
            double qx = c->px - a->x, qy = c->py - a->y;
            double lever = qx * ty - qy * tx;
            double slip = (o->vx_a - wx) * tx + (o->vy_a - wy) * ty + a->omega * lever;
            double J = -slip / (a->inv_mass + a->inv_inertia * lever * lever);
            o->vx_a += J * a->inv_mass * tx;
            o->vy_a += J * a->inv_mass * ty;
            o->omega_a = a->omega + J * a->inv_inertia * lever;
        }
    }
    return SPH2D_OK;
}

static const sph2d_param_spec rs_r = {
    SPH2D_HEADER(sph2d_param_spec), .name = "restitution", .type = SPH2D_PARAM_DOUBLE,
    .flags = SPH2D_PARAM_HAS_MIN | SPH2D_PARAM_HAS_MAX, .default_value = 0.0, .min = 0.0,
    .max = 1.0, .unit = "1",
    .description = "r: the normal velocity after contact is -r times the one before (0: inelastic)"};
static const sph2d_param_spec rs_f = {
    SPH2D_HEADER(sph2d_param_spec), .name = "friction", .type = SPH2D_PARAM_DOUBLE,
    .flags = SPH2D_PARAM_HAS_MIN | SPH2D_PARAM_HAS_MAX, .default_value = 1.0, .min = 0.0,
    .max = 1.0, .unit = "1",
    .description = "f: the tangential velocity is kept times f at each step in contact (1: no friction)"};
static const sph2d_param_spec rs_rot = {
    SPH2D_HEADER(sph2d_param_spec), .name = "rotation", .type = SPH2D_PARAM_STRING,
    .default_string = "slide", .unit = "",
    .description = "\"slide\": omega unchanged; \"roll\": a tangential impulse at the contact point "
                   "stops its slip on a wall (velocity and spin)"};
static const sph2d_param_spec *const rs_params[] = {&rs_r, &rs_f, &rs_rot, NULL};

static const sph2d_contact_functions rs_functions = {
    SPH2D_HEADER(sph2d_contact_functions),
    .mode = SPH2D_CONTACT_IMPULSE,
    .flags = SPH2D_CONTACT_SHIFTS,
    .respond = rs_respond,
};

static const sph2d_plugin_descriptor rs_plugin = {
    SPH2D_HEADER(sph2d_plugin_descriptor), .kind = SPH2D_KIND_CONTACT,
    .kind_version = SPH2D_ABI_VERSION,
    .id = "restitution", .version = "1.0.0",
    .description = "velocity projection v2.n = -r v1.n, v2.t = f v1.t, body moved out "
                   "of the contact zone",
    .reference = "Cebron D. & Sigrist J.-F., Toward a 2D SPH multiphysic code with "
                 "solid-solid & fluid interactions, section 4.1, eqs. 16-19",
    .params = rs_params, .create = rs_create, .destroy = rs_destroy,
    .functions = &rs_functions, .get_extension = NULL,
};
SPH2D_DEFINE_SINGLE_ENTRY(rs_plugin)
