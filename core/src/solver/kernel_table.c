/* Samples a kernel plugin once into the W and F tables the inner loops interpolate. */
#include <math.h>
#include <stdlib.h>

#include "sim.h"

/* 4096 intervals over the support: linear interpolation then errs by about
 * (dq)^2/8 max|w''| ~ 1e-7 relative, far below the discretisation error of SPH. */
#define KT_INTERVALS 4096

int sph2d_kernel_table_build(sph2d_kernel_table *t, const sph2d_instance *kernel, double h,
                             sph2d_error *err)
{
    const sph2d_kernel_functions *kd = sph2d_instance_functions(kernel);
    const char *id = sph2d_instance_descriptor(kernel)->id;
    void *st = sph2d_instance_state(kernel);
    double qmax = 0.0;
    int rc = kd->support(st, &qmax);
    if (rc != SPH2D_OK)
        return sph2d_instance_fail(kernel, rc, "support", err);
    if (!(qmax > 0.0 && qmax <= 10.0))
        return sph2d_error_set(err, SPH2D_ERR_PLUGIN,
                               "kernel '%s': support radius %g h is not in (0, 10]", id, qmax);
    size_t n = KT_INTERVALS, m = n + 2;
    double *q = malloc(m * sizeof *q), *w = malloc(m * sizeof *w), *dw = malloc(m * sizeof *dw);
    t->w = malloc(m * sizeof *t->w);
    t->f = malloc(m * sizeof *t->f);
    if (!q || !w || !dw || !t->w || !t->f) {
        free(q), free(w), free(dw);
        sph2d_kernel_table_free(t);
        return sph2d_error_set(err, SPH2D_ERR_NOMEM, "kernel table: out of memory");
    }
    double dq = qmax / (double)n;
    /* the slope at q = 0: zero for a smooth kernel; the quadratic kernel's is not, and its
     * F = w'(q) / (q h^4) then grows as 1/q, which no table interpolates: that part,
     * d0 / (q h^4), is added by sph2d_kt_f and the pair loop, the table holds the rest */
    double zero = 0.0, d0 = NAN;
    rc = kd->evaluate(st, 1, &zero, NULL, &d0);
    if (rc == SPH2D_OK && !isfinite(d0)) {
        free(q), free(w), free(dw);
        sph2d_kernel_table_free(t);
        return sph2d_error_set(err, SPH2D_ERR_PLUGIN, "kernel '%s': non-finite slope at q = 0",
                               id);
    }
    for (size_t i = 0; i < m; i++)
        q[i] = (double)i * dq;
    q[0] = 1e-6 * dq; /* the rest, (w'(q) - d0)/q, has a finite limit at 0 */
    if (rc == SPH2D_OK)
        rc = kd->evaluate(st, m, q, w, dw);
    if (rc != SPH2D_OK) {
        free(q), free(w), free(dw);
        sph2d_kernel_table_free(t);
        return sph2d_instance_fail(kernel, rc, "evaluate", err);
    }
    double h2 = h * h, h4 = h2 * h2;
    for (size_t i = 0; i < m; i++) {
        int outside = i >= n; /* the last interval ends at the support: zero beyond */
        t->w[i] = outside ? 0.0 : w[i] / h2;
        /* F = 0 from the support on: the table then cancels the singular part */
        t->f[i] = (outside ? 0.0 - d0 : dw[i] - d0) / (q[i] * h4);
        if (!isfinite(t->w[i]) || !isfinite(t->f[i])) {
            double qi = q[i];
            free(q), free(w), free(dw);
            sph2d_kernel_table_free(t);
            return sph2d_error_set(err, SPH2D_ERR_PLUGIN, "kernel '%s': non-finite value at q = %g",
                                   id, qi);
        }
    }
    free(q), free(w), free(dw);
    t->h = h;
    t->sing = d0 / (h2 * h);
    t->rfloor = 1e-15 * h;
    t->qmax = qmax;
    t->support = qmax * h;
    t->support2 = t->support * t->support;
    t->inv_dq = 1.0 / dq;
    t->inv_hdq = t->inv_dq / h;
    t->n = n;
    return SPH2D_OK;
}

void sph2d_kernel_table_free(sph2d_kernel_table *t)
{
    free(t->w);
    free(t->f);
    t->w = t->f = NULL;
}

/* G(d) = integral of W over the half-plane beyond a straight line at distance d from the
 * kernel's centre, over the integral of W over the plane (so that neither the table's
 * interpolation nor the quadrature's error changes the normalisation): 1/2 at d = 0, 0 from
 * the support on.  The midpoint rule on a grid of support/400, in the strip y in [d, R]
 * against the whole disc, each half-width x in [0, sqrt(R^2 - y^2)]. */
static double kt_strip(const sph2d_kernel_table *t, double d)
{
    const int n = 400;
    const double R = t->support, step = R / n;
    double sum = 0.0;
    for (int j = 0; j < n; j++) {
        double y = (j + 0.5) * step; /* |y|, the strip above the centre line */
        if (y < d)
            continue;
        double xmax = sqrt(R * R - y * y);
        for (int i = 0; i < n; i++) {
            double x = (i + 0.5) * step;
            if (x > xmax)
                break;
            sum += sph2d_kt_w(t, sqrt(x * x + y * y));
        }
    }
    return sum;
}

double sph2d_kt_mass_beyond(const sph2d_kernel_table *t, double d)
{
    if (!(d > 0.0))
        return 0.5;
    if (d >= t->support)
        return 0.0;
    return 0.5 * kt_strip(t, d) / kt_strip(t, 0.0);
}
