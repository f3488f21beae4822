/* Tests of the kernel plugins: normalisation, lattice sums, derivative, compact support. */
#include <math.h>

#include "testutil.h"
#include "sim.h"

#define PI 3.14159265358979323846

/* What each kernel is checked against.  Lattice sums sum_j dx^2 W(|x_i - x_j|, h) on a
 * square lattice must be 1 within 1e-2, except where the kernel itself cannot (measured,
 * with a small margin above it): the quadratic kernel's slope at q = 0 makes its sums
 * converge slowly (|S - 1| = 5.0e-2 at h/dx = 1.3, 4.2e-2 at 1.414, 7.4e-3 at 2.5) and the
 * Wendland C2 kernel is at 1.05e-2 for h/dx = 1.3. */
typedef struct kcase {
    const char *so, *id;
    double q_max;      /* the support the plugin must report [1] */
    double kink;       /* a q where a derivative jumps, kept away from in finite differences (0: none) */
    double tol_lat[3]; /* lattice tolerances at h/dx = 1.3, 1.414, 2.5 */
} kcase;

static const double lattice_ratio[3] = {1.3, 1.414, 2.5};

static const kcase kcases[] = {
    {"kernel-cubic", "cubic", 2.0, 1.0, {1e-2, 1e-2, 1e-2}},
    {"kernel-quadratic", "quadratic", 2.0, 0.0, {5.5e-2, 4.6e-2, 1e-2}},
    {"kernel-wendland", "wendland", 2.0, 0.0, {1.15e-2, 1e-2, 1e-2}},
    {"kernel-gaussian", "gaussian", 3.0, 0.0, {1e-2, 1e-2, 1e-2}},
};

/* One kernel instance, made by the setup of each test. */
typedef struct kfix {
    const kcase *kc;
    const sph2d_plugin_descriptor *d;
    const sph2d_kernel_functions *k; /* d->functions */
    tu_host_ctx ctx;
    sph2d_host host;
    void *st;
    double q_max;
} kfix;

static int kfix_setup(void **state)
{
    const kcase *kc = *state;
    kfix *f = calloc(1, sizeof *f);
    if (f == NULL)
        return -1;
    f->kc = kc;
    f->d = tu_plugin(kc->so, SPH2D_KIND_KERNEL, kc->id);
    f->k = f->d ? f->d->functions : NULL;
    if (f->k == NULL) {
        fprintf(stderr, "no kernel '%s' in %s.so\n", kc->id, kc->so);
        free(f);
        return -1;
    }
    f->host = tu_host(&f->ctx);
    if (f->d->create(&f->host, &f->st) != SPH2D_OK ||
        f->k->support(f->st, &f->q_max) != SPH2D_OK) {
        free(f);
        return -1;
    }
    *state = f;
    return 0;
}

static int kfix_teardown(void **state)
{
    kfix *f = *state;
    f->d->destroy(f->st);
    free(f);
    return 0;
}

/* w and dw/dq at n points through the plugin (asserts success). */
static void eval(const kfix *f, size_t n, const double *q, double *w, double *dwdq)
{
    assert_int_equal(f->k->evaluate(f->st, n, q, w, dwdq), SPH2D_OK);
}

static void test_descriptor(void **state)
{
    const kfix *f = *state;
    const sph2d_plugin_descriptor *in = f->d;
    assert_int_equal(in->struct_size, sizeof(sph2d_plugin_descriptor));
    assert_int_equal(in->abi_version, SPH2D_ABI_VERSION);
    assert_int_equal(in->kind, SPH2D_KIND_KERNEL);
    assert_int_equal(in->kind_version, SPH2D_ABI_VERSION);
    assert_int_equal(f->k->struct_size, sizeof(sph2d_kernel_functions));
    assert_int_equal(f->k->abi_version, SPH2D_ABI_VERSION);
    assert_string_equal(in->id, f->kc->id);
    assert_string_equal(in->version, "1.0.0");
    assert_true(strlen(in->description) > 0);
    assert_true(strlen(in->reference) > 10);
    assert_null(in->params);
    assert_non_null(f->k->evaluate);
    assert_true(f->q_max == f->kc->q_max);

    /* the entry refuses another major version */
    char rel[512];
    snprintf(rel, sizeof rel, "plugins/%s.so", f->kc->so);
    void *hd = dlopen(tu_path(rel), RTLD_NOW | RTLD_LOCAL);
    assert_non_null(hd);
    void *sym = dlsym(hd, SPH2D_ENTRY_SYMBOL);
    assert_non_null(sym);
    sph2d_plugin_entry_fn entry;
    memcpy(&entry, &sym, sizeof entry);
    assert_null(entry((SPH2D_ABI_MAJOR + 1) << 16));
    const sph2d_plugin_list *list = entry(SPH2D_ABI_VERSION);
    assert_non_null(list);
    assert_int_equal(list->struct_size, sizeof(sph2d_plugin_list));
    assert_int_equal(list->count, 1);
    assert_ptr_equal(list->plugins[0], in);
    dlclose(hd);
}

/* Composite Simpson over [a, b] of 2 pi q w(q); with `open_end` the last node sits just
 * below b, so a kernel cut at b (w(b) = 0 but w(b-) > 0) is integrated over [a, b). */
static double ring_integral(const kfix *f, double a, double b, int open_end)
{
    enum { N = 4000 };
    static double q[N + 1], w[N + 1];
    double dq = (b - a) / N;
    for (int i = 0; i <= N; i++)
        q[i] = a + i * dq;
    if (open_end)
        q[N] = nextafter(b, a);
    eval(f, N + 1, q, w, NULL);
    double s = 0.0;
    for (int i = 0; i <= N; i++)
        s += (i == 0 || i == N ? 1.0 : (i % 2 ? 4.0 : 2.0)) * q[i] * w[i];
    return 2.0 * PI * s * dq / 3.0;
}

static void test_normalised(void **state)
{
    const kfix *f = *state;
    double k = f->kc->kink, m;
    if (k > 0.0)
        m = ring_integral(f, 0.0, k, 0) + ring_integral(f, k, f->q_max, 1);
    else
        m = ring_integral(f, 0.0, f->q_max, 1);
    if (fabs(m - 1.0) > 1e-6)
        fail_msg("%s: 2D integral of w = %.12f, not 1", f->kc->id, m);
}

/* sum_j dx^2 W(|x_0 - x_j|, h) at the centre of a lattice wider than the support. */
static double lattice_sum(const kfix *f, double h_over_dx)
{
    const int m = (int)ceil(f->q_max * h_over_dx) + 1;
    const size_t n = (size_t)(2 * m + 1) * (size_t)(2 * m + 1);
    double *q = malloc(n * sizeof *q), *w = malloc(n * sizeof *w);
    assert_non_null(q);
    assert_non_null(w);
    size_t k = 0;
    for (int i = -m; i <= m; i++)
        for (int j = -m; j <= m; j++)
            q[k++] = sqrt((double)(i * i + j * j)) / h_over_dx; /* dx = 1 */
    eval(f, n, q, w, NULL);
    double s = 0.0;
    for (k = 0; k < n; k++)
        s += w[k] / (h_over_dx * h_over_dx); /* W = w/h^2, times dx^2 = 1 */
    free(q);
    free(w);
    return s;
}

static void test_lattice(void **state)
{
    const kfix *f = *state;
    for (int r = 0; r < 3; r++) {
        double s = lattice_sum(f, lattice_ratio[r]);
        if (!(fabs(s - 1.0) <= f->kc->tol_lat[r]))
            fail_msg("%s: lattice sum at h/dx = %g is %.6f (|S - 1| > %g)", f->kc->id,
                     lattice_ratio[r], s, f->kc->tol_lat[r]);
    }
}

static void test_derivative(void **state)
{
    const kfix *f = *state;
    enum { N = 200 };
    const double d = 1e-5;
    double q[3 * N], w[3 * N], dw[3 * N];
    for (int i = 0; i < N; i++) {
        double qi = f->q_max * (i + 0.5) / N;
        q[3 * i] = qi;
        q[3 * i + 1] = qi - d;
        q[3 * i + 2] = qi + d;
    }
    eval(f, 3 * N, q, w, dw);
    int checked = 0;
    for (int i = 0; i < N; i++) {
        double qi = q[3 * i];
        if (f->kc->kink > 0.0 && fabs(qi - f->kc->kink) < 1e-3)
            continue;
        double fd = (w[3 * i + 2] - w[3 * i + 1]) / (2.0 * d);
        if (fabs(dw[3 * i] - fd) > 1e-6 * fmax(1.0, fabs(fd)))
            fail_msg("%s: dw/dq(%g) = %.12g but finite difference %.12g", f->kc->id, qi,
                     dw[3 * i], fd);
        checked++;
    }
    assert_true(checked >= N - 2);
}

static void test_support(void **state)
{
    const kfix *f = *state;
    const double qm = f->q_max;
    double q[6] = {qm, nextafter(qm, INFINITY), qm + 1e-12, 1.5 * qm, 10.0, 1e300};
    double w[6], dw[6];
    eval(f, 6, q, w, dw);
    for (int i = 0; i < 6; i++) {
        if (w[i] != 0.0 || dw[i] != 0.0)
            fail_msg("%s: w(%.17g) = %g, dw/dq = %g, not 0 beyond the support", f->kc->id,
                     q[i], w[i], dw[i]);
    }

    /* inside: w > 0, non-increasing, dw/dq <= 0 */
    enum { N = 10001 };
    static double qq[N], ww[N], dd[N];
    for (int i = 0; i < N; i++)
        qq[i] = qm * i / (N - 1);
    qq[N - 1] = nextafter(qm, 0.0);
    eval(f, N, qq, ww, dd);
    for (int i = 0; i < N; i++) {
        if (!(ww[i] > 0.0) || !(dd[i] <= 0.0))
            fail_msg("%s: w(%g) = %g, dw/dq = %g inside the support", f->kc->id, qq[i], ww[i],
                     dd[i]);
        if (i > 0 && ww[i] > ww[i - 1])
            fail_msg("%s: w increases from q = %g to %g", f->kc->id, qq[i - 1], qq[i]);
    }
}

/* Either output may be NULL, with the same values in the other; n = 0 is a no-op. */
static void test_null_outputs(void **state)
{
    const kfix *f = *state;
    double q[5] = {0.0, 0.3, 0.99, 1.7, 2.5}, w1[5], d1[5], w2[5], d2[5];
    eval(f, 5, q, w1, d1);
    eval(f, 5, q, w2, NULL);
    eval(f, 5, q, NULL, d2);
    eval(f, 0, q, NULL, NULL);
    assert_memory_equal(w1, w2, sizeof w1);
    assert_memory_equal(d1, d2, sizeof d1);
}

static void test_domain(void **state)
{
    kfix *f = *state;
    double bad[2][3] = {{0.5, 1.0, -0.25}, {0.5, NAN, 1.0}};
    for (int b = 0; b < 2; b++) {
        double w[3], dw[3];
        f->ctx.last_error[0] = '\0';
        assert_int_equal(f->k->evaluate(f->st, 3, bad[b], w, dw), SPH2D_ERR_DOMAIN);
        assert_int_equal(f->ctx.last_status, SPH2D_ERR_DOMAIN);
        assert_non_null(strstr(f->ctx.last_error, b == 0 ? "q[2]" : "q[1]"));
    }
}

/* The host's kernel tables (core/src/solver/kernel_table.c) against the plugin's own values
 * over the whole support, and beyond it, for W and for the gradient F(r) r = dW/dr: the
 * quadratic kernel's slope at q = 0 makes F grow as 1/r there, which the table must carry
 * (its singular part is added analytically).  Tolerance 1e-6 of the largest value (linear
 * interpolation over 4096 intervals errs by ~1e-7), plus, for the truncated Gaussian, its
 * value at the truncation, which the host takes to 0 over the last interval. */
static void test_host_table(void **state)
{
    kfix *f = *state;
    sph2d_registry *r = sph2d_registry_create();
    assert_non_null(r);
    sph2d_registry_load_dir(r, tu_path("plugins"));
    sph2d_plugin_choice c = {{0}, NULL, sph2d_paramset_create()};
    snprintf(c.id, sizeof c.id, "%s", f->kc->id);
    sph2d_instance *in = NULL;
    sph2d_error e = {0};
    assert_int_equal(sph2d_instance_create(r, SPH2D_KIND_KERNEL, &c, "test", &in, &e), SPH2D_OK);
    const double h = 0.013, qmax = f->q_max;
    sph2d_kernel_table t = {0};
    assert_int_equal(sph2d_kernel_table_build(&t, in, h, &e), SPH2D_OK);
    enum { NQ = 4000 };
    double q[NQ + 8], w[NQ + 8], dw[NQ + 8];
    const double dq = qmax / (double)t.n, close[8] = {1e-9, 1e-6 * dq, 1e-3 * dq, 0.1 * dq, dq / 3, dq / 2,
                                                     0.9 * dq, 1.5 * dq};
    for (int k = 0; k < 8; k++)
        q[k] = close[k];
    for (int k = 0; k < NQ; k++)
        q[8 + k] = qmax * (k + 0.5) / NQ;
    eval(f, NQ + 8, q, w, dw);
    double wmax = 0, dmax = 0, edge[2];
    for (int k = 0; k < NQ + 8; k++) {
        wmax = fmax(wmax, fabs(w[k]));
        dmax = fmax(dmax, fabs(dw[k]));
    }
    const double inside = qmax * (1.0 - 1e-12); /* the plugin's values at the truncation */
    eval(f, 1, &inside, &edge[0], &edge[1]);
    const double tol_w = 1e-6 + fabs(edge[0]) / wmax, tol_d = 1e-6 + fabs(edge[1]) / dmax;
    double ew = 0, ed = 0, qw = 0, qd = 0;
    for (int k = 0; k < NQ + 8; k++) {
        double rr = q[k] * h;
        double a = fabs(sph2d_kt_w(&t, rr) - w[k] / (h * h)) / (wmax / (h * h));
        double b = fabs(sph2d_kt_f(&t, rr) * rr - dw[k] / (h * h * h)) / (dmax / (h * h * h));
        if (a > ew)
            ew = a, qw = q[k];
        if (b > ed)
            ed = b, qd = q[k];
    }
    print_message("%s: table against plugin, W %.2e (at q = %.3g), dW/dr %.2e (at q = %.3g) of the "
                  "largest value\n", f->kc->id, ew, qw, ed, qd);
    assert_true(ew <= tol_w);
    assert_true(ed <= tol_d);
    /* from the support on: nothing */
    for (double qq = qmax * (1.0 + 1e-9); qq < qmax + 0.01; qq += 0.002) {
        assert_true(sph2d_kt_w(&t, qq * h) == 0.0);
        assert_true(fabs(sph2d_kt_f(&t, qq * h) * qq * h) <= 1e-12 * dmax / (h * h * h));
    }
    /* coincident particles: finite */
    assert_true(isfinite(sph2d_kt_f(&t, 0.0)));
    sph2d_kernel_table_free(&t);
    sph2d_instance_free(in);
    sph2d_paramset_free(c.params);
    sph2d_registry_free(r);
}

/* The tests of kernel k, named "<id>/<test>". */
#define KT(k, id, fn) {id "/" #fn, fn, kfix_setup, kfix_teardown, (void *)&kcases[k]}
#define KERNEL_TESTS(k, id)                                                                  \
    KT(k, id, test_descriptor), KT(k, id, test_normalised), KT(k, id, test_lattice),         \
        KT(k, id, test_derivative), KT(k, id, test_support), KT(k, id, test_null_outputs),   \
        KT(k, id, test_domain), KT(k, id, test_host_table)

int main(void)
{
    const struct CMUnitTest tests[] = {KERNEL_TESTS(0, "cubic"), KERNEL_TESTS(1, "quadratic"),
                                       KERNEL_TESTS(2, "wendland"), KERNEL_TESTS(3, "gaussian")};
    return cmocka_run_group_tests(tests, NULL, NULL);
}
