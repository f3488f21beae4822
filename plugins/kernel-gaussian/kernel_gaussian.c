/* Kernel plugin "gaussian": the Gaussian kernel truncated at q = 3 and renormalised, in 2D. */
#include <math.h>
#include <stdio.h>

#include "sph2d/plugin.h"

/* Gaussian kernel (Gingold & Monaghan 1977; Monaghan 1992, ARA&A 30:543) cut at q = 3, as in
 * SPHYSICS, and divided by its mass inside the cut so that it integrates to exactly 1:
 *     w(q) = exp(-q^2) / (pi (1 - e^-9))    0 <= q < 3,   0 for q >= 3
 * Truncated and renormalised only, not shifted down by e^-9: w drops by
 * e^-9 / (pi (1 - e^-9)) = 3.9e-5 (1.2e-4 of w(0)) at q = 3, and inside it stays exactly
 * proportional to exp(-q^2), with dw/dq = -2 q w. */
#define GAUSS_QMAX 3.0

/* No parameters, so no state of its own: the state is the host table, which stays valid
 * until destroy() (plugin.h) and is all evaluate() needs, for its error message. */
static int gauss_create(const sph2d_host *host, void **state)
{
    *state = (void *)host;
    return SPH2D_OK;
}

static void gauss_destroy(void *state) { (void)state; }

static int gauss_support(void *state, double *q_max)
{
    (void)state;
    *q_max = GAUSS_QMAX;
    return SPH2D_OK;
}

static int gauss_evaluate(void *state, size_t n, const double *q, double *w, double *dwdq)
{
    const sph2d_host *host = state;
    const double norm = 1.0 / (3.14159265358979323846 * -expm1(-GAUSS_QMAX * GAUSS_QMAX));
    for (size_t i = 0; i < n; i++) {
        double qi = q[i];
        if (!(qi >= 0.0)) {
            char msg[128];
            snprintf(msg, sizeof msg, "gaussian: q[%zu] = %g, but q = r/h must be >= 0", i, qi);
            host->error(host->ctx, SPH2D_ERR_DOMAIN, msg);
            return SPH2D_ERR_DOMAIN;
        }
        double wi = qi < GAUSS_QMAX ? norm * exp(-qi * qi) : 0.0;
        if (w)
            w[i] = wi;
        if (dwdq)
            dwdq[i] = -2.0 * qi * wi;
    }
    return SPH2D_OK;
}

static const sph2d_kernel_functions gauss_functions = {
    SPH2D_HEADER(sph2d_kernel_functions),
    .support = gauss_support,
    .evaluate = gauss_evaluate,
};

static const sph2d_plugin_descriptor gauss_plugin = {
    SPH2D_HEADER(sph2d_plugin_descriptor), .kind = SPH2D_KIND_KERNEL,
    .kind_version = SPH2D_ABI_VERSION,
    .id = "gaussian", .version = "1.0.0",
    .description = "Gaussian exp(-q^2) truncated at 3h, renormalised to unit mass",
    .reference = "Gingold R.A., Monaghan J.J. (1977), MNRAS 181:375; Monaghan J.J. (1992), "
                 "Smoothed particle hydrodynamics, ARA&A 30:543; 2D: exp(-q^2)/(pi h^2), "
                 "here cut at q = 3 and divided by 1 - exp(-9)",
    .params = NULL, .create = gauss_create, .destroy = gauss_destroy,
    .functions = &gauss_functions, .get_extension = NULL,
};

SPH2D_DEFINE_SINGLE_ENTRY(gauss_plugin)
