/* Conformance checks of a kernel plugin (plugin.h, "kernel"): W(r, h) = w(q)/h^2 in 2D, with
 * q = r/h, w(q) = 0 for q >= q_max, and dW/dr = (dw/dq)/h^3.  docs/plugin-verification.md. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "conform.h"

#define PI 3.14159265358979323846

/* h over dx of every validation case (validation/sphval/cases/common.py, h_over_dx): the
 * lattice sums are taken where the kernel is used. */
#define H_OVER_DX 1.414
/* Normalisation: closed-form constants are exact to rounding and the quadrature to ~1e-14, so
 * 1e-6 passes a constant written with 7 significant digits and nothing that shifts every
 * density and force by more. */
#define TOL_NORM 1e-6
/* Gradient: central differences with step 1e-5 q_max err by ~1e-10 (truncation) and ~1e-11
 * (rounding) relative to max |dw/dq|, and by O(step) next to a jump of d2w/dq2 (a C1 kernel);
 * the bugs it is for (a wrong coefficient, a missing factor) are O(1). */
#define FD_STEP 1e-5
#define TOL_GRAD 1e-4
/* Positivity: rounding only (w and dw/dq relative to w(0) and max |dw/dq|). */
#define TOL_SIGN 1e-12
/* Lattice sums at h/dx = 1.414: a kernel's own discretisation error on the lattice, which
 * its smoothness sets (there: 2e-5 to 0.016 for the stock C2 kernels, 0.042 for the quadratic,
 * whose slope does not vanish at q = 0); 0.05 admits those and fails a kernel normalised with
 * another dimension's constant (30% off or more). */
#define TOL_LATTICE 5e-2

/* The largest support taken: 100 h holds 60,000 neighbours at h/dx = 1.414, which no SPH
 * kernel has (the stock ones reach 2 and 3), and the checks' lattice would not fit. */
#define QMAX_MAX 100.0
#define N_GRAD 2000 /* points of the gradient check */
#define N_SIGN 4000 /* points of the positivity check */
#define N_DET 257   /* points of the determinism check */
#define PANEL (1.0 / 64.0) /* quadrature panel width [h]: breakpoints at multiples of h/64 */

typedef struct kern {
    conform_ctx *c;
    const sph2d_kernel_functions *k;
    void *st;
    double qmax;
    char detail[CONFORM_DETAIL];
} kern;

/* evaluate() at n points, outputs filled with NaN first (an output the plugin leaves unwritten
 * shows).  0, or 1 with k->detail saying what the plugin returned. */
static int eval(kern *k, size_t n, const double *q, double *w, double *dw)
{
    for (size_t i = 0; i < n; i++) {
        if (w)
            w[i] = NAN;
        if (dw)
            dw[i] = NAN;
    }
    int rc = k->k->evaluate(k->st, n, q, w, dw);
    if (rc != SPH2D_OK) {
        conform_call_failed(k->c, rc, "evaluate", k->detail);
        return 1;
    }
    const double *out[2] = {w, dw};
    const char *name[2] = {"w", "dw/dq"};
    for (int o = 0; o < 2; o++) {
        size_t i = out[o] ? conform_first_nonfinite(n, out[o]) : n;
        if (i < n) {
            snprintf(k->detail, sizeof k->detail, "evaluate() gave %s = %g at q = %.17g", name[o],
                     out[o][i], q[i]);
            return 1;
        }
    }
    return 0;
}

/* A failed call's row: the value NaN fails it. */
static void row_failed_call(kern *k, const char *check, double tol)
{
    conform_row(k->c, check, NAN, tol, CONFORM_FAIL, k->detail);
}

/* ------------------------------------------------------------------ quadrature */

/* The 10 Gauss-Legendre nodes and weights on [-1, 1], by Newton's method on P_10 (its
 * three-term recurrence), to rounding. */
static void gauss_legendre_10(double *x, double *wt)
{
    const int n = 10;
    for (int i = 0; i < n; i++) {
        double z = cos(PI * (i + 0.75) / (n + 0.5)), dp = 1.0;
        for (int it = 0; it < 100; it++) {
            double p0 = 1.0, p1 = z;
            for (int j = 2; j <= n; j++) {
                double p2 = ((2.0 * j - 1.0) * z * p1 - (j - 1.0) * p0) / j;
                p0 = p1, p1 = p2;
            }
            dp = n * (z * p1 - p0) / (z * z - 1.0);
            double dz = p1 / dp;
            z -= dz;
            if (fabs(dz) < 1e-16)
                break;
        }
        x[i] = z;
        wt[i] = 2.0 / ((1.0 - z * z) * dp * dp);
    }
}

double conform_integrate(conform_fn f, void *user, double a, double b, double width)
{
    double gx[10], gw[10], x[10], y[10], sum = 0.0;
    gauss_legendre_10(gx, gw);
    for (size_t k = 0; a + k * width < b; k++) {
        double lo = a + k * width, hi = lo + width < b ? lo + width : b;
        double mid = 0.5 * (lo + hi), half = 0.5 * (hi - lo);
        for (int i = 0; i < 10; i++)
            x[i] = mid + half * gx[i];
        if (f(user, 10, x, y) != 0)
            return NAN;
        for (int i = 0; i < 10; i++)
            sum += half * gw[i] * y[i];
    }
    return sum;
}

/* The integrands 2 pi q w(q) and 2 pi q^3 w(q) (the plane integral of a radial function). */
static int moment_integrand(kern *k, int power, size_t n, const double *q, double *y)
{
    if (eval(k, n, q, y, NULL) != 0)
        return 1;
    for (size_t i = 0; i < n; i++)
        y[i] *= 2.0 * PI * pow(q[i], power);
    return 0;
}
static int mass_integrand(void *user, size_t n, const double *q, double *y)
{
    return moment_integrand(user, 1, n, q, y);
}
static int second_integrand(void *user, size_t n, const double *q, double *y)
{
    return moment_integrand(user, 3, n, q, y);
}

/* ------------------------------------------------------------------ checks */

/* support(): q_max finite and > 0 (plugin.h: w(q) = 0 for q >= q_max), and <= QMAX_MAX.  0
 * when usable. */
static int check_support(kern *k)
{
    conform_begin(k->c, "support");
    double q = NAN;
    int rc = k->k->support(k->st, &q);
    if (rc != SPH2D_OK) {
        conform_call_failed(k->c, rc, "support", k->detail);
        row_failed_call(k, "support", 0.0);
        return 1;
    }
    int ok = isfinite(q) && q > 0.0 && q <= QMAX_MAX;
    snprintf(k->detail, sizeof k->detail, "support() gave q_max = %.17g%s", q,
             ok ? "" : ": it must be finite, > 0 and <= 100");
    conform_row(k->c, "support", q, 0.0, ok ? CONFORM_PASS : CONFORM_FAIL, k->detail);
    k->qmax = q;
    return !ok;
}

/* Normalisation (plugin.h: the integral of w(|x|) over the plane is 1): 2 pi int_0^qmax w q dq. */
static void check_normalisation(kern *k)
{
    conform_begin(k->c, "normalisation");
    double m = conform_integrate(mass_integrand, k, 0.0, k->qmax, PANEL);
    if (isnan(m)) {
        row_failed_call(k, "normalisation", TOL_NORM);
        return;
    }
    double e = fabs(m - 1.0);
    snprintf(k->detail, sizeof k->detail, "2 pi int_0^%g w(q) q dq = %.15g (Gauss-Legendre, "
             "panels of 1/64 h)", k->qmax, m);
    conform_row(k->c, "normalisation", e, TOL_NORM, conform_le(e, TOL_NORM), k->detail);
}

/* Compact support (plugin.h: w(q) = 0 for q >= q_max): w and dw/dq exactly 0 from q_max to
 * 1000 q_max; the value is the largest |w| or |dw/dq| found there. */
static void check_compact(kern *k)
{
    conform_begin(k->c, "compact_support");
    const double f[] = {1.0, 1.0 + 1e-12, 1.0 + 1e-9, 1.0 + 1e-6, 1.001, 1.01, 1.1,
                        1.25, 1.5, 2.0, 3.0, 10.0, 1000.0};
    enum { N = sizeof f / sizeof f[0] };
    double q[N], w[N], dw[N];
    for (size_t i = 0; i < N; i++)
        q[i] = k->qmax * f[i];
    q[1] = nextafter(k->qmax, INFINITY);
    if (eval(k, N, q, w, dw) != 0) {
        row_failed_call(k, "compact_support", 0.0);
        return;
    }
    double worst = 0.0;
    size_t at = 0;
    for (size_t i = 0; i < N; i++) {
        double v = fmax(fabs(w[i]), fabs(dw[i]));
        if (v > worst)
            worst = v, at = i;
    }
    if (worst > 0.0)
        snprintf(k->detail, sizeof k->detail, "w(%.17g) = %g, dw/dq = %g: not 0 at or beyond "
                 "q_max = %g", q[at], w[at], dw[at], k->qmax);
    else
        snprintf(k->detail, sizeof k->detail, "w = dw/dq = 0 at %d points from q_max to 1000 q_max",
                 (int)N);
    conform_row(k->c, "compact_support", worst, 0.0, conform_le(worst, 0.0), k->detail);
}

/* Within the finite-difference step of a breakpoint: 0, q_max, or a multiple of h/2 (where the
 * piecewise kernels change pieces). */
static int near_breakpoint(double q, double qmax, double step)
{
    double half = 0.5 * round(2.0 * q);
    return q <= step || q >= qmax - step || fabs(q - half) <= step;
}

/* Across each breakpoint b inside (0, q_max): (w(b + d) - w(b - d)) / 2d lies between the
 * one-sided slopes at a kink, and grows as 1/d at a jump of w (whose derivative no dw/dq can
 * give).  The largest excess of its size over `scale` = max |dw/dq|, relative to scale, in
 * *excess (at q = *at).  0, or 1 on a failed call. */
static int jump_excess(kern *k, double d, double scale, double *excess, double *at)
{
    double qp[64], qm[64], wp[64], wm[64], b[64];
    size_t n = 0;
    for (double x = 0.5; x < k->qmax - 2.0 * d && n < 64; x += 0.5)
        b[n] = x, qp[n] = x + d, qm[n++] = x - d;
    *excess = 0.0, *at = NAN;
    if (n == 0)
        return 0;
    if (eval(k, n, qp, wp, NULL) != 0 || eval(k, n, qm, wm, NULL) != 0)
        return 1;
    for (size_t i = 0; i < n; i++) {
        double e = (fabs(wp[i] - wm[i]) / (2.0 * d) - scale) / (scale > 0.0 ? scale : 1.0);
        if (e > *excess)
            *excess = e, *at = b[i];
    }
    return 0;
}

/* Gradient: dw/dq against (w(q + d) - w(q - d)) / 2d, d = 1e-5 q_max, relative to
 * max |dw/dq| over (0, q_max), at points off the breakpoints and 2d either side of them; and
 * no jump of w at a breakpoint (jump_excess). */
static void check_gradient(kern *k)
{
    conform_begin(k->c, "gradient");
    const double d = FD_STEP * k->qmax;
    static double q[N_GRAD + 64], qp[N_GRAD + 64], qm[N_GRAD + 64];
    static double dw[N_GRAD + 64], wp[N_GRAD + 64], wm[N_GRAD + 64];
    size_t n = 0;
    for (size_t i = 0; i < N_GRAD; i++) {
        double x = (i + 0.5) * k->qmax / N_GRAD;
        if (!near_breakpoint(x, k->qmax, d))
            q[n++] = x;
    }
    for (double b = 0.5; b < k->qmax && n + 2 <= N_GRAD + 64; b += 0.5)
        for (int s = -1; s <= 1; s += 2)
            if (!near_breakpoint(b + 2.0 * s * d, k->qmax, d))
                q[n++] = b + 2.0 * s * d;
    for (size_t i = 0; i < n; i++)
        qp[i] = q[i] + d, qm[i] = q[i] - d;
    if (eval(k, n, q, NULL, dw) != 0 || eval(k, n, qp, wp, NULL) != 0 || eval(k, n, qm, wm, NULL) != 0) {
        row_failed_call(k, "gradient", TOL_GRAD);
        return;
    }
    double scale = 0.0, worst = 0.0, fd_at = 0.0, jump, jump_at;
    size_t at = 0;
    for (size_t i = 0; i < n; i++)
        scale = fmax(scale, fabs(dw[i]));
    for (size_t i = 0; i < n; i++) {
        double fd = (wp[i] - wm[i]) / (2.0 * d), e = fabs(dw[i] - fd) / (scale > 0.0 ? scale : 1.0);
        if (e > worst)
            worst = e, at = i, fd_at = fd;
    }
    if (jump_excess(k, d, scale, &jump, &jump_at) != 0) {
        row_failed_call(k, "gradient", TOL_GRAD);
        return;
    }
    if (jump > worst && jump > TOL_GRAD)
        snprintf(k->detail, sizeof k->detail, "w jumps at q = %g: |w(q + d) - w(q - d)| / 2d exceeds "
                 "max|dw/dq| = %.9g by %.6g of it (step d = %g)", jump_at, scale, jump, d);
    else
        snprintf(k->detail, sizeof k->detail, "largest |dw/dq - central difference| / max|dw/dq| at "
                 "q = %.9g: dw/dq = %.9g, difference %.9g (step %g, %zu points; no jump of w at the "
                 "multiples of h/2)", q[at], dw[at], fd_at, d, n);
    worst = fmax(worst, jump);
    conform_row(k->c, "gradient", worst, TOL_GRAD, conform_le(worst, TOL_GRAD), k->detail);
}

/* Positivity: w >= 0 and dw/dq <= 0 on [0, q_max), the sign plugin.h's F_ab = (dW/dr)/r <= 0
 * takes; the value is the largest -w / w(0) or dw/dq / max|dw/dq|. */
static void check_positivity(kern *k)
{
    conform_begin(k->c, "positivity");
    static double q[N_SIGN + 1], w[N_SIGN + 1], dw[N_SIGN + 1];
    for (size_t i = 0; i < N_SIGN; i++)
        q[i] = i * k->qmax / N_SIGN;
    q[N_SIGN] = nextafter(k->qmax, 0.0);
    if (eval(k, N_SIGN + 1, q, w, dw) != 0) {
        row_failed_call(k, "positivity", TOL_SIGN);
        return;
    }
    double wscale = fabs(w[0]) > 0.0 ? fabs(w[0]) : 1.0, dscale = 0.0, worst = 0.0;
    size_t at = 0;
    for (size_t i = 0; i <= N_SIGN; i++)
        dscale = fmax(dscale, fabs(dw[i]));
    for (size_t i = 0; i <= N_SIGN; i++) {
        double e = fmax(-w[i] / wscale, dscale > 0.0 ? dw[i] / dscale : 0.0);
        if (e > worst)
            worst = e, at = i;
    }
    if (worst > 0.0)
        snprintf(k->detail, sizeof k->detail, "at q = %.9g: w = %.9g, dw/dq = %.9g (want w >= 0, "
                 "dw/dq <= 0)", q[at], w[at], dw[at]);
    else
        snprintf(k->detail, sizeof k->detail, "w >= 0 and dw/dq <= 0 at %d points of [0, q_max)",
                 N_SIGN + 1);
    conform_row(k->c, "positivity", worst, TOL_SIGN, conform_le(worst, TOL_SIGN), k->detail);
}

/* The square lattice of spacing s = dx/h (h = 1) around a particle at the origin: the q of
 * every site within q_max, and its w and dw/dq.  The site count, or 0 on a failed call. */
typedef struct lattice {
    size_t n;
    double *q, *x, *y, *w, *dw; /* x, y: x_b [h] */
} lattice;

static size_t lattice_build(kern *k, lattice *L)
{
    const double s = 1.0 / H_OVER_DX;
    const int m = (int)ceil(k->qmax / s);
    size_t cap = (size_t)(2 * m + 1) * (size_t)(2 * m + 1);
    L->n = 0;
    L->q = malloc(5 * cap * sizeof(double));
    if (L->q == NULL) {
        snprintf(k->detail, sizeof k->detail, "out of memory for a lattice of %zu sites", cap);
        return 0;
    }
    L->x = L->q + cap, L->y = L->x + cap, L->w = L->y + cap, L->dw = L->w + cap;
    for (int i = -m; i <= m; i++)
        for (int j = -m; j <= m; j++) {
            double q = hypot(i * s, j * s);
            if (q < k->qmax)
                L->x[L->n] = i * s, L->y[L->n] = j * s, L->q[L->n++] = q;
        }
    if (eval(k, L->n, L->q, L->w, L->dw) != 0)
        return 0;
    return L->n;
}

/* Partition of unity and the gradient moment at a lattice particle (the zeroth and first
 * consistency of the SPH sums, Liu & Liu 2003 section 3.2):
 *     sum_b W_ab dx^2 = 1,     -sum_b x_ab (x) grad_a W_ab dx^2 = I,
 * grad_a W_ab = x_ab F_ab, F_ab = (dw/dq) / (q h^4) (plugin.h), here with h = 1. */
static void check_lattice(kern *k)
{
    lattice L;
    conform_begin(k->c, "partition_of_unity");
    size_t n = lattice_build(k, &L);
    const double s2 = 1.0 / (H_OVER_DX * H_OVER_DX);
    if (n == 0) {
        row_failed_call(k, "partition_of_unity", TOL_LATTICE);
        conform_begin(k->c, "gradient_moment");
        row_failed_call(k, "gradient_moment", TOL_LATTICE);
        free(L.q);
        return;
    }
    double sum = 0.0, mxx = 0.0, mxy = 0.0, myy = 0.0;
    for (size_t b = 0; b < n; b++) {
        sum += L.w[b] * s2;
        if (L.q[b] > 0.0) { /* x_ab = -x_b, so x_ab (x) x_ab F = x_b (x) x_b F */
            double f = L.dw[b] / L.q[b];
            mxx -= L.x[b] * L.x[b] * f * s2;
            mxy -= L.x[b] * L.y[b] * f * s2;
            myy -= L.y[b] * L.y[b] * f * s2;
        }
    }
    double e = fabs(sum - 1.0);
    snprintf(k->detail, sizeof k->detail, "sum_b W_ab dx^2 = %.12g at a particle of a square "
             "lattice, h/dx = %g, %zu neighbours", sum, H_OVER_DX, n);
    conform_row(k->c, "partition_of_unity", e, TOL_LATTICE, conform_le(e, TOL_LATTICE), k->detail);
    conform_begin(k->c, "gradient_moment");
    double g = fmax(fmax(fabs(mxx - 1.0), fabs(myy - 1.0)), fabs(mxy));
    snprintf(k->detail, sizeof k->detail, "-sum_b x_ab (x) grad W_ab dx^2 = [[%.12g, %.3g], "
             "[%.3g, %.12g]] (want I), h/dx = %g", mxx, mxy, mxy, myy, H_OVER_DX);
    conform_row(k->c, "gradient_moment", g, TOL_LATTICE, conform_le(g, TOL_LATTICE), k->detail);
    free(L.q);
}

/* The second moment int q^2 w d^2q = 2 pi int_0^qmax q^3 w dq [h^2]: reported (the kernel's
 * smoothing error is of order its second moment times the field's second derivative); it
 * must be finite and > 0. */
static void check_second_moment(kern *k)
{
    conform_begin(k->c, "second_moment");
    double m2 = conform_integrate(second_integrand, k, 0.0, k->qmax, PANEL);
    if (isnan(m2)) {
        row_failed_call(k, "second_moment", 0.0);
        return;
    }
    int ok = isfinite(m2) && m2 > 0.0;
    snprintf(k->detail, sizeof k->detail, "int q^2 w(q) d^2q = %.12g h^2 (reported; must be finite "
             "and > 0)", m2);
    conform_row(k->c, "second_moment", m2, 0.0, ok ? CONFORM_PASS : CONFORM_FAIL, k->detail);
}

/* Bits of a and b differ (NaN-safe, -0 differs from +0). */
static int bits_differ(double a, double b) { return memcmp(&a, &b, sizeof a) != 0; }

/* Determinism and batch independence (plugin.h: the same inputs give the same outputs, bit for
 * bit): the same q in one batch, in reverse order in batches of 7, one at a time, and with
 * either output NULL; the value is the number of values that differ from the first batch. */
static void check_determinism(kern *k)
{
    conform_begin(k->c, "determinism");
    static double q[N_DET], w[N_DET], dw[N_DET], rq[N_DET], rw[N_DET], rdw[N_DET], sw[N_DET], sdw[N_DET];
    for (size_t i = 0; i < N_DET; i++)
        q[i] = 1.2 * k->qmax * i / (N_DET - 1);
    for (size_t i = 0; i < N_DET; i++)
        rq[i] = q[N_DET - 1 - i];
    int bad = eval(k, N_DET, q, w, dw);
    for (size_t i = 0; !bad && i < N_DET; i += 7)
        bad = eval(k, i + 7 <= N_DET ? 7 : N_DET - i, rq + i, rw + i, rdw + i);
    for (size_t i = 0; !bad && i < N_DET; i++)
        bad = eval(k, 1, q + i, sw + i, sdw + i);
    if (bad) {
        row_failed_call(k, "determinism", 0.0);
        return;
    }
    size_t diff = 0;
    for (size_t i = 0; i < N_DET; i++)
        diff += bits_differ(w[i], rw[N_DET - 1 - i]) + bits_differ(dw[i], rdw[N_DET - 1 - i]) +
                bits_differ(w[i], sw[i]) + bits_differ(dw[i], sdw[i]);
    if (eval(k, N_DET, q, sw, NULL) != 0 || eval(k, N_DET, q, NULL, sdw) != 0) {
        row_failed_call(k, "determinism", 0.0);
        return;
    }
    for (size_t i = 0; i < N_DET; i++)
        diff += bits_differ(w[i], sw[i]) + bits_differ(dw[i], sdw[i]);
    snprintf(k->detail, sizeof k->detail, "%zu of %d values differ between batches (one of %d, "
             "reversed in 7s, one by one, w or dw/dq alone); a radial kernel sees the same q for "
             "x_ab and x_ba, so W_ab = W_ba bit for bit follows", diff, 6 * N_DET, N_DET);
    conform_row(k->c, "determinism", (double)diff, 0.0, diff == 0 ? CONFORM_PASS : CONFORM_FAIL,
                k->detail);
}

/* The checks that need q_max, marked not run when support() gave none. */
static const char *const AFTER_SUPPORT[] = {"normalisation", "compact_support", "gradient",
                                            "positivity", "partition_of_unity", "gradient_moment",
                                            "second_moment", "determinism"};

void conform_kernel(conform_ctx *c)
{
    kern k = {c, sph2d_instance_functions(c->inst),
              sph2d_instance_state(c->inst), NAN, ""};
    if (check_support(&k) != 0) {
        for (size_t i = 0; i < sizeof AFTER_SUPPORT / sizeof AFTER_SUPPORT[0]; i++)
            conform_row(c, AFTER_SUPPORT[i], NAN, NAN, CONFORM_NA, "not run: support() gave no q_max");
        return;
    }
    check_normalisation(&k);
    check_compact(&k);
    check_gradient(&k);
    check_positivity(&k);
    check_lattice(&k);
    check_second_moment(&k);
    check_determinism(&k);
}
