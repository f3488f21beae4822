/* EOS plugin "tait": the Tait equation of state of weakly-compressible liquids. */
#include <float.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "sph2d/plugin.h"

/* Tait (Batchelor 1967; Monaghan 1994; eq. 13 of Cebron & Sigrist):
 *     p(rho) = B ((rho/rho0)^gamma - 1) + P0,      B = rho0 c0^2 / gamma
 *     c(rho) = sqrt(dp/drho) = c0 (rho/rho0)^((gamma - 1)/2)
 *     rho(p) = rho0 ((p - P0)/B + 1)^(1/gamma)
 *     e(rho) = int_rho0^rho p/r^2 dr
 *            = B/rho0 ((rho/rho0)^(gamma-1) - 1)/(gamma - 1) + (P0 - B)(1/rho0 - 1/rho)
 *       (gamma = 1: the first term is B/rho0 ln(rho/rho0)).
 * Everything goes through L = ln(rho/rho0) = log1p((rho - rho0)/rho0) and expm1, which keeps
 * full relative precision in p - P0 near rho0 (where weakly-compressible flows live), makes
 * p(rho0) = P0 exactly and lets gamma -> 1 pass continuously into the logarithm. */

typedef struct tait_state {
    const sph2d_host *host; /* for error messages */
    double rho0;            /* reference density [kg m^-3] */
    double c0;              /* sound speed at rho0 [m s^-1] */
    double gamma;           /* polytropic exponent [1] */
    double p0;              /* background pressure P0 [Pa] */
    double b;               /* B = rho0 c0^2 / gamma [Pa] */
    double inv_rho0;        /* [m^3 kg^-1] */
    double inv_b;           /* [Pa^-1] */
    double inv_gamma;       /* [1] */
    double half_gm1;        /* (gamma - 1)/2 [1] */
    int int_gamma;          /* gamma when it is an integer in [1, 16] (7 for water), else 0 */
} tait_state;

static int tait_fail(const sph2d_host *host, int status, const char *msg)
{
    host->error(host->ctx, status, msg);
    return status;
}

/* Reads one double parameter; on a lookup failure explains and returns its status. */
static int tait_param(const sph2d_host *host, const char *name, double def, double *out)
{
    int rc = host->param_double(host->ctx, name, def, out);
    if (rc != SPH2D_OK) {
        char msg[160];
        snprintf(msg, sizeof msg, "tait: parameter %s could not be read as a number", name);
        return tait_fail(host, rc, msg);
    }
    return SPH2D_OK;
}

static int tait_create(const sph2d_host *host, void **state)
{
    double rho0, c0, gamma, p0;
    int rc;
    /* c0 is REQUIRED: NaN as the fallback tells "not given" apart from a bad value. */
    if ((rc = tait_param(host, "rho0", 1000.0, &rho0)) != SPH2D_OK ||
        (rc = tait_param(host, "c0", NAN, &c0)) != SPH2D_OK ||
        (rc = tait_param(host, "gamma", 7.0, &gamma)) != SPH2D_OK ||
        (rc = tait_param(host, "p0", 0.0, &p0)) != SPH2D_OK)
        return rc;

    char msg[192];
    if (isnan(c0))
        return tait_fail(host, SPH2D_ERR_PARAM,
                         "tait: parameter c0 (reference sound speed [m s-1]) is required");
    if (!(c0 > 0.0) || !isfinite(c0)) {
        snprintf(msg, sizeof msg, "tait: c0 = %g m s-1, but it must be finite and > 0", c0);
        return tait_fail(host, SPH2D_ERR_PARAM, msg);
    }
    if (!(rho0 > 0.0) || !isfinite(rho0)) {
        snprintf(msg, sizeof msg, "tait: rho0 = %g kg m-3, but it must be finite and > 0", rho0);
        return tait_fail(host, SPH2D_ERR_PARAM, msg);
    }
    if (!(gamma >= 1.0) || !isfinite(gamma)) {
        snprintf(msg, sizeof msg, "tait: gamma = %g, but it must be finite and >= 1", gamma);
        return tait_fail(host, SPH2D_ERR_PARAM, msg);
    }
    if (!isfinite(p0)) {
        snprintf(msg, sizeof msg, "tait: p0 = %g Pa, but it must be finite", p0);
        return tait_fail(host, SPH2D_ERR_PARAM, msg);
    }

    tait_state *s = calloc(1, sizeof *s);
    if (s == NULL)
        return tait_fail(host, SPH2D_ERR_NOMEM, "tait: out of memory for the EOS state");
    s->host = host;
    s->rho0 = rho0;
    s->c0 = c0;
    s->gamma = gamma;
    s->p0 = p0;
    s->b = rho0 * c0 * c0 / gamma;
    s->inv_rho0 = 1.0 / rho0;
    s->inv_b = 1.0 / s->b;
    s->inv_gamma = 1.0 / gamma;
    s->half_gm1 = 0.5 * (gamma - 1.0);
    s->int_gamma = gamma <= 16.0 && gamma == floor(gamma) ? (int)gamma : 0;
    *state = s;
    return SPH2D_OK;
}

static void tait_destroy(void *state) { free(state); }

static int tait_reference(void *state, double *rho0, double *c0)
{
    const tait_state *s = state;
    *rho0 = s->rho0;
    *c0 = s->c0;
    return SPH2D_OK;
}

/* True when rho is a density the law accepts: finite and > 0 (false for NaN).  Two
 * comparisons, so that the loops calling it vectorise. */
static inline int tait_rho_ok(double rho) { return (rho > 0.0) & (rho <= DBL_MAX); }

/* Explains the first density of rho[0..n) outside the domain; returns SPH2D_ERR_DOMAIN. */
static int tait_bad_density(const tait_state *s, size_t n, const double *rho)
{
    size_t i = 0;
    while (i + 1 < n && tait_rho_ok(rho[i]))
        i++;
    char msg[160];
    snprintf(msg, sizeof msg, "tait: rho[%zu] = %g kg m-3, but the density must be finite and > 0",
             i, rho[i]);
    return tait_fail(s->host, SPH2D_ERR_DOMAIN, msg);
}

/* For an integer gamma g: with d = (rho - rho0)/rho0 and r = 1 + d = rho/rho0,
 *     r^g - 1 = d (1 + r + ... + r^(g-1)),
 * a sum of positive terms, so p - P0 keeps full relative precision near rho0 (as through
 * log1p/expm1), p(rho0) = P0 exactly, and c = c0 sqrt(r^(g-1)) is the sum's last term.
 * Products instead of library calls: the loop vectorises.  g = 7 (water) unrolled. */
static inline __attribute__((always_inline)) void tait_int_terms(double d, int g, double *sum,
                                                                 double *last)
{
    double r = 1.0 + d, t = 1.0, s = 1.0;
    for (int k = 1; k < g; k++) {
        t *= r;
        s += t;
    }
    *sum = s;
    *last = t;
}

/* The integer-gamma loop; c may be NULL.  Returns nonzero when some rho is out of the
 * domain.  Inlined with g = 7 as a constant, and once for any other g. */
static inline __attribute__((always_inline)) int
tait_int_loop(const tait_state *s, int g, size_t n, const double *restrict rho,
              double *restrict p, double *restrict c)
{
    const double inv_rho0 = s->inv_rho0, rho0 = s->rho0, b = s->b, p0 = s->p0, c0 = s->c0;
    long bad = 0;
    for (size_t i = 0; i < n; i++)
        bad += !tait_rho_ok(rho[i]);
    if (c) /* one pass for both outputs; the terms once per particle */
        for (size_t i = 0; i < n; i++) {
            double sum, last;
            double d = (rho[i] - rho0) * inv_rho0;
            tait_int_terms(d, g, &sum, &last);
            p[i] = b * d * sum + p0;
            c[i] = c0 * sqrt(last);
        }
    else
        for (size_t i = 0; i < n; i++) {
            double sum, last;
            double d = (rho[i] - rho0) * inv_rho0;
            tait_int_terms(d, g, &sum, &last);
            p[i] = b * d * sum + p0;
        }
    return bad > 0;
}

/* One pass computes every output and notes whether any input was out of the domain; the
 * rare failure is then explained by a second look. */
static int tait_pressure(void *state, const sph2d_eos_block *block, double *p, double *c)
{
    const tait_state *s = state;
    const size_t n = block->n;
    const double *rho = block->in;
    int bad = 0;
    if (s->int_gamma > 0) {
        bad = s->int_gamma == 7 ? tait_int_loop(s, 7, n, rho, p, c)
                                : tait_int_loop(s, s->int_gamma, n, rho, p, c);
        return bad ? tait_bad_density(s, n, rho) : SPH2D_OK;
    }
    for (size_t i = 0; i < n; i++) {
        double l = log1p((rho[i] - s->rho0) * s->inv_rho0); /* ln(rho/rho0) */
        bad |= !tait_rho_ok(rho[i]);
        p[i] = s->b * expm1(s->gamma * l) + s->p0;
        if (c)
            c[i] = s->c0 * exp(s->half_gm1 * l);
    }
    return bad ? tait_bad_density(s, n, rho) : SPH2D_OK;
}

static int tait_density(void *state, const sph2d_eos_block *block, double *rho)
{
    const tait_state *s = state;
    const size_t n = block->n;
    const double *p = block->in;
    for (size_t i = 0; i < n; i++) {
        double u = (p[i] - s->p0) * s->inv_b; /* (rho/rho0)^gamma - 1 */
        if (!(u > -1.0) || !isfinite(u)) {
            char msg[224];
            snprintf(msg, sizeof msg,
                     "tait: p[%zu] = %g Pa has no density: (p - p0)/B + 1 = %g must be > 0 "
                     "(p0 = %g Pa, B = %g Pa)",
                     i, p[i], u + 1.0, s->p0, s->b);
            return tait_fail(s->host, SPH2D_ERR_DOMAIN, msg);
        }
        rho[i] = s->rho0 * exp(log1p(u) * s->inv_gamma);
    }
    return SPH2D_OK;
}

static int tait_internal_energy(void *state, const sph2d_eos_block *block, double *e)
{
    const tait_state *s = state;
    const size_t n = block->n;
    const double *rho = block->in;
    const double t = s->gamma - 1.0;
    for (size_t i = 0; i < n; i++) {
        if (!tait_rho_ok(rho[i]))
            return tait_bad_density(s, i + 1, rho);
        double d = rho[i] - s->rho0;
        double l = log1p(d * s->inv_rho0);
        double g = t == 0.0 ? l : expm1(t * l) / t; /* int_1^x y^(gamma-2) dy, x = rho/rho0 */
        e[i] = s->b * s->inv_rho0 * g + (s->p0 - s->b) * d / (s->rho0 * rho[i]);
    }
    return SPH2D_OK;
}

/* The internal energy, as the extension SPH2D_EXT_EOS_INTERNAL_ENERGY. */
static const sph2d_eos_internal_energy_ext tait_internal_energy_ext = {
    SPH2D_HEADER(sph2d_eos_internal_energy_ext),
    .internal_energy = tait_internal_energy,
};

static const void *tait_extension(void *state, const char *id)
{
    (void)state;
    return strcmp(id, SPH2D_EXT_EOS_INTERNAL_ENERGY) == 0 ? &tait_internal_energy_ext : NULL;
}

static const sph2d_param_spec tait_rho0 = {
    SPH2D_HEADER(sph2d_param_spec), .name = "rho0", .type = SPH2D_PARAM_DOUBLE,
    .flags = SPH2D_PARAM_HAS_MIN | SPH2D_PARAM_MIN_EXCLUSIVE, .default_value = 1000.0,
    .min = 0.0, .unit = "kg m-3", .description = "reference density rho0, where p = p0"};
static const sph2d_param_spec tait_c0 = {
    SPH2D_HEADER(sph2d_param_spec), .name = "c0", .type = SPH2D_PARAM_DOUBLE,
    .flags = SPH2D_PARAM_REQUIRED | SPH2D_PARAM_HAS_MIN | SPH2D_PARAM_MIN_EXCLUSIVE,
    .min = 0.0, .unit = "m s-1",
    .description = "sound speed at rho0 (numerical: about 10x the largest flow speed)"};
static const sph2d_param_spec tait_gamma = {
    SPH2D_HEADER(sph2d_param_spec), .name = "gamma", .type = SPH2D_PARAM_DOUBLE,
    .flags = SPH2D_PARAM_HAS_MIN, .default_value = 7.0, .min = 1.0, .unit = "1",
    .description = "polytropic exponent (7 for water; 1 gives a linear, isothermal law)"};
static const sph2d_param_spec tait_p0 = {
    SPH2D_HEADER(sph2d_param_spec), .name = "p0", .type = SPH2D_PARAM_DOUBLE, .flags = 0,
    .default_value = 0.0, .unit = "Pa", .description = "background pressure P0 added to p"};
static const sph2d_param_spec *const tait_params[] = {&tait_rho0, &tait_c0, &tait_gamma,
                                                      &tait_p0, NULL};

static const sph2d_eos_functions tait_functions = {
    SPH2D_HEADER(sph2d_eos_functions),
    .reference = tait_reference,
    .pressure = tait_pressure,
    .density = tait_density,
};

static const sph2d_plugin_descriptor tait_plugin = {
    SPH2D_HEADER(sph2d_plugin_descriptor), .kind = SPH2D_KIND_EOS,
    .kind_version = SPH2D_ABI_VERSION,
    .id = "tait", .version = "1.1.0",
    .description = "Tait EOS p = B((rho/rho0)^gamma - 1) + p0, B = rho0 c0^2/gamma",
    .reference = "Cebron D., Sigrist J.-F., Toward a 2D SPH multiphysic code with "
                 "solid-solid & fluid interactions, eq. 13 (after Monaghan 1994, "
                 "J. Comput. Phys. 110:399; Batchelor 1967)",
    .params = tait_params, .create = tait_create, .destroy = tait_destroy,
    .functions = &tait_functions, .get_extension = tait_extension,
};

SPH2D_DEFINE_SINGLE_ENTRY(tait_plugin)
