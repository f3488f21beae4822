/* Kernel plugin "wendland": Wendland's (1995) C2 kernel in 2D, support 2h. */
#include <stdio.h>

#include "sph2d/plugin.h"

/* Wendland (1995), Adv. Comput. Math. 4:389, the C2 function phi_{3,1}(r) = (1 - r)^4 (4r + 1)
 * for d <= 3, with r = q/2 and the 2D normalisation 7 / (4 pi h^2):
 *     w(q)    = 7/(4 pi) (1 - q/2)^4 (2q + 1)       0 <= q < 2
 *     dw/dq   = -35/(4 pi) q (1 - q/2)^3
 * Both vanish for q >= 2. */
#define WENDLAND_C (7.0 / (4.0 * 3.14159265358979323846))
#define WENDLAND_QMAX 2.0

/* No parameters, so no state of its own: the state is the host table, which stays valid
 * until destroy() (plugin.h) and is all evaluate() needs, for its error message. */
static int wendland_create(const sph2d_host *host, void **state)
{
    *state = (void *)host;
    return SPH2D_OK;
}

static void wendland_destroy(void *state) { (void)state; }

static int wendland_support(void *state, double *q_max)
{
    (void)state;
    *q_max = WENDLAND_QMAX;
    return SPH2D_OK;
}

static int wendland_evaluate(void *state, size_t n, const double *q, double *w, double *dwdq)
{
    for (size_t i = 0; i < n; i++)
        if (!(q[i] >= 0.0)) { /* negative or NaN */
            const sph2d_host *host = state;
            char msg[128];
            snprintf(msg, sizeof msg, "wendland: q[%zu] = %g, but q = r/h must be >= 0", i, q[i]);
            host->error(host->ctx, SPH2D_ERR_DOMAIN, msg);
            return SPH2D_ERR_DOMAIN;
        }
    for (size_t i = 0; i < n; i++) {
        double t = q[i] < WENDLAND_QMAX ? 1.0 - 0.5 * q[i] : 0.0; /* 1 - q/2, clamped */
        double t3 = t * t * t;
        if (w)
            w[i] = WENDLAND_C * t3 * t * (2.0 * q[i] + 1.0);
        if (dwdq)
            dwdq[i] = -5.0 * WENDLAND_C * q[i] * t3;
    }
    return SPH2D_OK;
}

static const sph2d_kernel_functions wendland_functions = {
    SPH2D_HEADER(sph2d_kernel_functions),
    .support = wendland_support,
    .evaluate = wendland_evaluate,
};

static const sph2d_plugin_descriptor wendland_plugin = {
    SPH2D_HEADER(sph2d_plugin_descriptor), .kind = SPH2D_KIND_KERNEL,
    .kind_version = SPH2D_ABI_VERSION,
    .id = "wendland", .version = "1.0.0",
    .description = "Wendland C2 kernel (quintic), support 2h",
    .reference = "Wendland H. (1995), Piecewise polynomial, positive definite and "
                 "compactly supported radial functions of minimal degree, Adv. Comput. "
                 "Math. 4:389-396; phi_{3,1}, 2D normalisation 7/(4 pi h^2)",
    .params = NULL, .create = wendland_create, .destroy = wendland_destroy,
    .functions = &wendland_functions, .get_extension = NULL,
};

SPH2D_DEFINE_SINGLE_ENTRY(wendland_plugin)
