/* check-plugin fixture: a kernel that segfaults in evaluate() beyond 1.2 q_max (as a table
 * lookup without a bounds check would): the run dies in the compact-support check. */
#define LF_ID "kernel_crash"
#define LF_KIND LF_KERNEL
#define LF_EVALUATE crash_evaluate
#include "law_fixture.h"

static int crash_evaluate(void *state, size_t n, const double *q, double *w, double *dw)
{
    static double *volatile table = NULL; /* the table past its end */
    for (size_t i = 0; i < n; i++) {
        double x = q[i] > 2.4 ? table[(size_t)q[i]] : lf_wendland_w(q[i]);
        if (w)
            w[i] = x;
        if (dw)
            dw[i] = lf_wendland_dw(q[i]);
    }
    (void)state;
    return SPH2D_OK;
}
