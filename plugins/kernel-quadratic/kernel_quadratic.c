/* Kernel plugin "quadratic": the quadratic kernel of Johnson, Stryk & Beissel (1996), in 2D. */
#include <stdio.h>

#include "sph2d/plugin.h"

/* Johnson, Stryk & Beissel (1996), CMAME 139:347, quadratic kernel with
 * alpha_D = 2 / (pi h^2):
 *     w(q) = 2/pi (3/16 q^2 - 3/4 q + 3/4) = 3/(8 pi) (2 - q)^2    0 <= q <= 2
 * 2 pi int_0^2 w q dq = 1.  Its slope stays -3/(2 pi) at q = 0 (a kink there, and the reason
 * its lattice sums converge slowly with h/dx), and vanishes at q = 2 with w. */
#define QUAD_C (3.0 / (8.0 * 3.14159265358979323846))
#define QUAD_QMAX 2.0

/* No parameters, so no state of its own: the state is the host table, which stays valid
 * until destroy() (plugin.h) and is all evaluate() needs, for its error message. */
static int quad_create(const sph2d_host *host, void **state)
{
    *state = (void *)host;
    return SPH2D_OK;
}

static void quad_destroy(void *state) { (void)state; }

static int quad_support(void *state, double *q_max)
{
    (void)state;
    *q_max = QUAD_QMAX;
    return SPH2D_OK;
}

/* Branch-free over q (t = 2 - q clamped at 0); a negative or NaN q is reported after. */
static int quad_evaluate(void *state, size_t n, const double *q, double *w, double *dwdq)
{
    const sph2d_host *host = state;
    int bad = 0;
    for (size_t i = 0; i < n; i++) {
        double t = q[i] < QUAD_QMAX ? QUAD_QMAX - q[i] : 0.0;
        bad |= !(q[i] >= 0.0);
        if (w)
            w[i] = QUAD_C * t * t;
        if (dwdq)
            dwdq[i] = -2.0 * QUAD_C * t;
    }
    if (!bad)
        return SPH2D_OK;
    size_t i = 0;
    while (q[i] >= 0.0)
        i++;
    char msg[128];
    snprintf(msg, sizeof msg, "quadratic: q[%zu] = %g, but q = r/h must be >= 0", i, q[i]);
    host->error(host->ctx, SPH2D_ERR_DOMAIN, msg);
    return SPH2D_ERR_DOMAIN;
}

static const sph2d_kernel_functions quad_functions = {
    SPH2D_HEADER(sph2d_kernel_functions),
    .support = quad_support,
    .evaluate = quad_evaluate,
};

static const sph2d_plugin_descriptor quad_plugin = {
    SPH2D_HEADER(sph2d_plugin_descriptor), .kind = SPH2D_KIND_KERNEL,
    .kind_version = SPH2D_ABI_VERSION,
    .id = "quadratic", .version = "1.0.0",
    .description = "quadratic kernel 3/(8 pi) (2 - q)^2, support 2h",
    .reference = "Johnson G.R., Stryk R.A., Beissel S.R. (1996), SPH for high velocity "
                 "impact computations, Comput. Methods Appl. Mech. Engrg. 139:347-373; "
                 "W = 2/(pi h^2) (3/16 q^2 - 3/4 q + 3/4)",
    .params = NULL, .create = quad_create, .destroy = quad_destroy,
    .functions = &quad_functions, .get_extension = NULL,
};

SPH2D_DEFINE_SINGLE_ENTRY(quad_plugin)
