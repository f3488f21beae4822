/* check-plugin fixture: a kernel that hangs in evaluate() at q = 0 (it scales q into [1, 2) by
 * doubling, which never ends for 0): the run hangs in the positivity check, the first to ask
 * for q = 0. */
#define LF_ID "kernel_hang"
#define LF_KIND LF_KERNEL
#define LF_EVALUATE hang_evaluate
#include "law_fixture.h"

static int hang_evaluate(void *state, size_t n, const double *q, double *w, double *dw)
{
    for (size_t i = 0; i < n; i++) {
        volatile double m = q[i];
        while (m < 1.0) /* 0 * 2 = 0: forever */
            m *= 2.0;
        if (w)
            w[i] = lf_wendland_w(q[i]);
        if (dw)
            dw[i] = lf_wendland_dw(q[i]);
    }
    (void)state;
    return SPH2D_OK;
}
