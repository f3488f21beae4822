/* Contact plugin "penalty": a spring-dashpot contact force with Coulomb friction, the
 * "natural" law that Cebron & Sigrist (section 4.1) set aside for its uncontrolled bounces. */
#include <math.h>
#include <stdlib.h>

#include "sph2d/plugin.h"

/* Where the surfaces overlap (the host's gap < 0), the normal force on the body is a linear
 * spring and dashpot on the overlap delta = -gap and its rate,
 *     F_n = max(0, k delta - c u_n)                       (never pulling the body in)
 * with u_n the normal velocity of the body's contact point relative to the other side's (the
 * Kelvin-Voigt contact of discrete-element methods, Cundall & Strack 1979, Geotechnique
 * 29:47-65, in its linear form); the tangential force is Coulomb's, regularised by the
 * same dashpot where the slip is slow,
 *     F_t = -min(mu F_n, c |u_t|) sign(u_t).
 * For a body of mass M on a fixed wall the overlap oscillates with the period
 * 2 pi / sqrt(k/M - (c/2M)^2) and the normal restitution is
 *     e = exp(-pi zeta / sqrt(1 - zeta^2)),  zeta = c / (2 sqrt(k M)),
 * which is set by k, c and M, not chosen; the time step must resolve that period (the host's
 * CFL step does not know it). */

typedef struct pn_state {
    double k, c, mu;
} pn_state;

static int pn_create(const sph2d_host *host, void **state)
{
    pn_state v;
    int rc;
    if ((rc = host->param_double(host->ctx, "stiffness", 0.0, &v.k)) != SPH2D_OK ||
        (rc = host->param_double(host->ctx, "damping", 0.0, &v.c)) != SPH2D_OK ||
        (rc = host->param_double(host->ctx, "mu", 0.0, &v.mu)) != SPH2D_OK)
        return rc;
    pn_state *s = malloc(sizeof *s);
    if (s == NULL) {
        host->error(host->ctx, SPH2D_ERR_NOMEM, "penalty: out of memory");
        return SPH2D_ERR_NOMEM;
    }
    *s = v;
    *state = s;
    return SPH2D_OK;
}

static void pn_destroy(void *state) { free(state); }

static int pn_respond(void *state, const sph2d_contact_batch *batch, sph2d_contact_response *out)
{
    const pn_state *s = state;
    for (size_t i = 0; i < batch->n; i++) {
        const sph2d_contact_pair *c = sph2d_contact_pair_at(batch, i);
        sph2d_contact_response *o = sph2d_contact_response_at(batch, out, i);
        if (!(c->gap < 0.0))
            continue;
        const double nx = c->nx, ny = c->ny, tx = -ny, ty = nx;
        double ax, ay, bx, by;
        sph2d_contact_point_velocity(c->a, c->px, c->py, &ax, &ay);
        sph2d_contact_point_velocity(c->b, c->px, c->py, &bx, &by);
        double un = (ax - bx) * nx + (ay - by) * ny, ut = (ax - bx) * tx + (ay - by) * ty;
        double fn = s->k * (-c->gap) - s->c * un;
        fn = fn > 0.0 ? fn : 0.0;
        double ft = fmin(s->mu * fn, s->c * fabs(ut));
        ft = ut > 0.0 ? -ft : ut < 0.0 ? ft : 0.0;
        o->active = 1;
        o->fx = fn * nx + ft * tx;
        o->fy = fn * ny + ft * ty;
    }
    return SPH2D_OK;
}

static const sph2d_param_spec pn_k = {
    SPH2D_HEADER(sph2d_param_spec), .name = "stiffness", .type = SPH2D_PARAM_DOUBLE,
    .flags = SPH2D_PARAM_REQUIRED | SPH2D_PARAM_HAS_MIN | SPH2D_PARAM_MIN_EXCLUSIVE, .min = 0.0,
    .unit = "N m^-2", .description = "k: normal force per metre of depth per metre of overlap"};
static const sph2d_param_spec pn_c = {
    SPH2D_HEADER(sph2d_param_spec), .name = "damping", .type = SPH2D_PARAM_DOUBLE,
    .flags = SPH2D_PARAM_HAS_MIN, .default_value = 0.0, .min = 0.0, .unit = "N s m^-2",
    .description = "c: normal (and slow-slip tangential) dashpot per metre of depth"};
static const sph2d_param_spec pn_mu = {
    SPH2D_HEADER(sph2d_param_spec), .name = "mu", .type = SPH2D_PARAM_DOUBLE,
    .flags = SPH2D_PARAM_HAS_MIN, .default_value = 0.0, .min = 0.0, .unit = "1",
    .description = "Coulomb friction coefficient, |F_t| <= mu F_n"};
static const sph2d_param_spec *const pn_params[] = {&pn_k, &pn_c, &pn_mu, NULL};

static const sph2d_contact_functions pn_functions = {
    SPH2D_HEADER(sph2d_contact_functions),
    .mode = SPH2D_CONTACT_FORCE,
    .flags = 0,
    .respond = pn_respond,
};

static const sph2d_plugin_descriptor pn_plugin = {
    SPH2D_HEADER(sph2d_plugin_descriptor), .kind = SPH2D_KIND_CONTACT,
    .kind_version = SPH2D_ABI_VERSION,
    .id = "penalty", .version = "1.0.0",
    .description = "spring-dashpot normal force with Coulomb friction where the "
                   "surfaces overlap",
    .reference = "Cundall P.A. & Strack O.D.L. (1979), A discrete numerical model for "
                 "granular assemblies, Geotechnique 29:47-65 (linear spring-dashpot); "
                 "the penalty contact Cebron & Sigrist section 4.1 set aside",
    .params = pn_params, .create = pn_create, .destroy = pn_destroy,
    .functions = &pn_functions, .get_extension = NULL,
};
SPH2D_DEFINE_SINGLE_ENTRY(pn_plugin)
