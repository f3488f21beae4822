/* Rheology plugin "artificial": Monaghan's (1992) artificial viscosity Pi_ab as a pair term. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include "sph2d/plugin.h"

/* Monaghan (1992), ARA&A 30:543, the artificial viscosity of the momentum equation (the Pi_ab
 * of eq. 12 in Cebron & Sigrist):
 *     Pi_ab = (-alpha cbar_ab mu_ab + beta mu_ab^2) / rhobar_ab    when v_ab . x_ab < 0
 *           = 0                                                     otherwise
 *     mu_ab = h v_ab . x_ab / (r_ab^2 + eta2 h^2)
 * with cbar, rhobar the means of a's and b's sound speed and density.  The stress is zero
 * (an Euler fluid): all the dissipation is in Pi_ab. */

typedef struct av_state {
    const sph2d_host *host; /* for error messages */
    double alpha; /* linear (bulk) coefficient [1] */
    double beta;  /* quadratic (von Neumann-Richtmyer) coefficient [1] */
    double eta2;  /* r^2 regularisation, in units of h^2 [1] */
} av_state;

static int av_fail(const sph2d_host *host, int status, const char *msg)
{
    host->error(host->ctx, status, msg);
    return status;
}

/* Reads a coefficient and checks it against its lower bound (strict when `strict`). */
static int av_param(const sph2d_host *host, const char *name, double def, int strict,
                    double *out)
{
    char msg[160];
    int rc = host->param_double(host->ctx, name, def, out);
    if (rc != SPH2D_OK) {
        snprintf(msg, sizeof msg, "artificial: parameter %s could not be read as a number", name);
        return av_fail(host, rc, msg);
    }
    if (!isfinite(*out) || *out < 0.0 || (strict && *out == 0.0)) {
        snprintf(msg, sizeof msg, "artificial: %s = %g, but it must be finite and %s 0", name,
                 *out, strict ? ">" : ">=");
        return av_fail(host, SPH2D_ERR_PARAM, msg);
    }
    return SPH2D_OK;
}

static int av_create(const sph2d_host *host, void **state)
{
    av_state v = {.host = host};
    int rc;
    if ((rc = av_param(host, "alpha", 0.01, 0, &v.alpha)) != SPH2D_OK ||
        (rc = av_param(host, "beta", 0.0, 0, &v.beta)) != SPH2D_OK ||
        (rc = av_param(host, "eta2", 0.01, 1, &v.eta2)) != SPH2D_OK)
        return rc;
    av_state *s = malloc(sizeof *s);
    if (s == NULL)
        return av_fail(host, SPH2D_ERR_NOMEM, "artificial: out of memory for the rheology state");
    *s = v;
    *state = s;
    return SPH2D_OK;
}

static void av_destroy(void *state) { free(state); }

static int av_query(void *state, sph2d_rheology_caps *caps)
{
    const av_state *s = state;
    if (!SPH2D_HAS_FIELD(sph2d_rheology_caps, caps->struct_size, max_kinematic_viscosity))
        return av_fail(s->host, SPH2D_ERR_ABI, "artificial: the host's rheology caps are too small");
    caps->flags = SPH2D_RHEO_PAIR_TERMS;
    caps->max_kinematic_viscosity = 0.0;
    return SPH2D_OK;
}

/* On x86-64 with GCC the pair terms are also built for x86-64-v3 (AVX2), the version picked
 * when the plugin loads: one machine always runs the same code. */
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__) && !defined(__SANITIZE_ADDRESS__)
#define AV_CLONES __attribute__((target_clones("arch=x86-64-v3", "default")))
#else
#define AV_CLONES
#endif

/* Branch-free so that GCC vectorises it: v.x is clamped to <= 0 with a select, which makes
 * mu, hence Pi, exactly 0 for receding pairs. */
AV_CLONES static int av_pair_terms(void *state, const sph2d_pair_block *block, sph2d_pair_terms *out)
{
    const av_state *s = state;
    if (!SPH2D_HAS_FIELD(sph2d_pair_block, block->struct_size, c_b) ||
        !SPH2D_HAS_FIELD(sph2d_pair_terms, out->struct_size, pi))
        return av_fail(s->host, SPH2D_ERR_ABI,
                       "artificial: the host's pair block or pair terms are too small");
    const size_t n = block->n;
    const double h = block->h, rho_a = block->rho_a, c_a = block->c_a;
    const double alpha = s->alpha, beta = s->beta, eps = s->eta2 * h * h;
    const double *restrict dx = block->dx, *restrict dy = block->dy, *restrict r2 = block->r2;
    const double *restrict dvx = block->dvx, *restrict dvy = block->dvy;
    const double *restrict rho_b = block->rho_b, *restrict c_b = block->c_b;
    double *restrict pi = out->pi;
    for (size_t i = 0; i < n; i++) {
        double vr = dvx[i] * dx[i] + dvy[i] * dy[i];
        vr = vr < 0.0 ? vr : 0.0;
        double mu = h * vr / (r2[i] + eps);
        double cbar = 0.5 * (c_a + c_b[i]), rhobar = 0.5 * (rho_a + rho_b[i]);
        pi[i] = (-alpha * cbar * mu + beta * mu * mu) / rhobar;
    }
    return SPH2D_OK;
}

static const sph2d_param_spec av_alpha = {
    SPH2D_HEADER(sph2d_param_spec), .name = "alpha", .type = SPH2D_PARAM_DOUBLE,
    .flags = SPH2D_PARAM_HAS_MIN, .default_value = 0.01, .min = 0.0, .unit = "1",
    .description = "linear coefficient (bulk viscosity); 0.01-0.1 is usual for water"};
static const sph2d_param_spec av_beta = {
    SPH2D_HEADER(sph2d_param_spec), .name = "beta", .type = SPH2D_PARAM_DOUBLE,
    .flags = SPH2D_PARAM_HAS_MIN, .default_value = 0.0, .min = 0.0, .unit = "1",
    .description = "quadratic coefficient (von Neumann-Richtmyer, for shocks); 0 for water"};
static const sph2d_param_spec av_eta2 = {
    SPH2D_HEADER(sph2d_param_spec), .name = "eta2", .type = SPH2D_PARAM_DOUBLE,
    .flags = SPH2D_PARAM_HAS_MIN | SPH2D_PARAM_MIN_EXCLUSIVE, .default_value = 0.01, .min = 0.0,
    .unit = "1", .description = "eta^2/h^2, keeps mu finite as r -> 0 (the 0.01 h^2 term)"};
static const sph2d_param_spec *const av_params[] = {&av_alpha, &av_beta, &av_eta2, NULL};

static const sph2d_rheology_functions av_functions = {
    SPH2D_HEADER(sph2d_rheology_functions),
    .query = av_query,
    .pair_terms = av_pair_terms,
};

static const sph2d_plugin_descriptor av_plugin = {
    SPH2D_HEADER(sph2d_plugin_descriptor), .kind = SPH2D_KIND_RHEOLOGY,
    .kind_version = SPH2D_ABI_VERSION,
    .id = "artificial", .version = "1.0.0",
    .description = "Monaghan artificial viscosity Pi_ab (alpha, beta), inviscid stress",
    .reference = "Monaghan J.J. (1992), Smoothed particle hydrodynamics, ARA&A "
                 "30:543-574, artificial viscosity Pi_ab; the Pi_ab of eq. 12 in Cebron "
                 "& Sigrist",
    .params = av_params, .create = av_create, .destroy = av_destroy,
    .functions = &av_functions, .get_extension = NULL,
};

SPH2D_DEFINE_SINGLE_ENTRY(av_plugin)
