/* Kernel plugin "cubic": the cubic B-spline of Monaghan & Lattanzio (1985), in 2D. */
#include <stdio.h>

#include "sph2d/plugin.h"

/* Monaghan & Lattanzio (1985), A&A 149:135, cubic B-spline with the 2D normalisation
 * alpha_D = 10 / (7 pi h^2):
 *     w(q) = sigma (1 - 3/2 q^2 + 3/4 q^3)   0 <= q < 1
 *            sigma/4 (2 - q)^3                1 <= q < 2
 *            0                                q >= 2
 * It is C2 everywhere: q = 1 and q = 2 are no kinks. */
#define CUBIC_SIGMA (10.0 / (7.0 * 3.14159265358979323846))
#define CUBIC_QMAX 2.0

/* No parameters, so no state of its own: the state is the host table, which stays valid
 * until destroy() (plugin.h) and is all evaluate() needs, for its error message. */
static int cubic_create(const sph2d_host *host, void **state)
{
    *state = (void *)host;
    return SPH2D_OK;
}

static void cubic_destroy(void *state) { (void)state; }

static int cubic_support(void *state, double *q_max)
{
    (void)state;
    *q_max = CUBIC_QMAX;
    return SPH2D_OK;
}

static int cubic_evaluate(void *state, size_t n, const double *q, double *w, double *dwdq)
{
    const sph2d_host *host = state;
    for (size_t i = 0; i < n; i++) {
        double qi = q[i], wi = 0.0, di = 0.0;
        if (!(qi >= 0.0)) { /* negative or NaN: outside the kernel's domain */
            char msg[128];
            snprintf(msg, sizeof msg, "cubic: q[%zu] = %g, but q = r/h must be >= 0", i, qi);
            host->error(host->ctx, SPH2D_ERR_DOMAIN, msg);
            return SPH2D_ERR_DOMAIN;
        }
        if (qi < 1.0) {
            wi = CUBIC_SIGMA * (1.0 + qi * qi * (-1.5 + 0.75 * qi));
            di = CUBIC_SIGMA * qi * (-3.0 + 2.25 * qi);
        } else if (qi < CUBIC_QMAX) {
            double t = CUBIC_QMAX - qi;
            wi = 0.25 * CUBIC_SIGMA * t * t * t;
            di = -0.75 * CUBIC_SIGMA * t * t;
        }
        if (w)
            w[i] = wi;
        if (dwdq)
            dwdq[i] = di;
    }
    return SPH2D_OK;
}

static const sph2d_kernel_functions cubic_functions = {
    SPH2D_HEADER(sph2d_kernel_functions),
    .support = cubic_support,
    .evaluate = cubic_evaluate,
};

static const sph2d_plugin_descriptor cubic_plugin = {
    SPH2D_HEADER(sph2d_plugin_descriptor), .kind = SPH2D_KIND_KERNEL,
    .kind_version = SPH2D_ABI_VERSION,
    .id = "cubic", .version = "1.0.0",
    .description = "cubic B-spline (M4), support 2h, C2",
    .reference = "Monaghan J.J., Lattanzio J.C. (1985), A refined particle method for "
                 "astrophysical problems, A&A 149:135-143; cubic B-spline, "
                 "2D normalisation 10/(7 pi h^2)",
    .params = NULL, .create = cubic_create, .destroy = cubic_destroy,
    .functions = &cubic_functions, .get_extension = NULL,
};

SPH2D_DEFINE_SINGLE_ENTRY(cubic_plugin)
