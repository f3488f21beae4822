/* Tests of the EOS plugin "tait": p(rho), c(rho), its inverse, internal energy, domain. */
#include <math.h>

#include "testutil.h"

/* |a - b| <= tol, or the test fails showing both values. */
#define assert_close(a, b, tol)                                                               \
    do {                                                                                      \
        double a_ = (a), b_ = (b), t_ = (tol);                                                \
        if (!(fabs(a_ - b_) <= t_))                                                           \
            fail_msg("line %d: %s = %.17g, expected %.17g (tol %g)", __LINE__, #a, a_, b_, t_); \
    } while (0)

static const sph2d_plugin_descriptor *tait(void)
{
    const sph2d_plugin_descriptor *e = tu_plugin("eos-tait", SPH2D_KIND_EOS, "tait");
    assert_non_null(e);
    return e;
}

/* One instance with its mock host (which must outlive it). */
typedef struct inst {
    const sph2d_plugin_descriptor *d;
    const sph2d_eos_functions *e;
    const sph2d_eos_internal_energy_ext *ie; /* its internal energy extension */
    tu_host_ctx ctx;
    sph2d_host host;
    void *st;
} inst;

/* Creates tait with c0 = 20, rho0 = 1000 and the given gamma and p0; asserts success. */
static inst *make(double gamma, double p0)
{
    inst *in = calloc(1, sizeof *in);
    assert_non_null(in);
    in->d = tait();
    in->e = in->d->functions;
    tu_set(&in->ctx, "c0", 20.0);
    tu_set(&in->ctx, "rho0", 1000.0);
    tu_set(&in->ctx, "gamma", gamma);
    tu_set(&in->ctx, "p0", p0);
    in->host = tu_host(&in->ctx);
    int rc = in->d->create(&in->host, &in->st);
    if (rc != SPH2D_OK)
        fail_msg("create: %d %s", rc, in->ctx.last_error);
    in->ie = in->d->get_extension(in->st, SPH2D_EXT_EOS_INTERNAL_ENERGY);
    assert_non_null(in->ie);
    return in;
}

static void drop(inst *in)
{
    in->d->destroy(in->st);
    free(in);
}

static double p_of(const inst *in, double rho)
{
    double p;
    assert_int_equal(in->e->pressure(in->st, &TU_EOS_BLOCK(1, &rho), &p, NULL), SPH2D_OK);
    return p;
}

/* The cases every property is checked on: gamma, p0. */
static const double cases[][2] = {{7.0, 0.0}, {7.0, 1e3}, {1.0, 0.0}, {1.0, 1e3}, {1.4, -50.0}};
#define NCASES (sizeof cases / sizeof cases[0])

static void test_descriptor(void **state)
{
    (void)state;
    const sph2d_plugin_descriptor *e = tait();
    assert_int_equal(e->struct_size, sizeof(sph2d_plugin_descriptor));
    assert_int_equal(e->abi_version, SPH2D_ABI_VERSION);
    assert_int_equal(e->kind, SPH2D_KIND_EOS);
    assert_int_equal(e->kind_version, SPH2D_ABI_VERSION);
    assert_string_equal(e->version, "1.1.0");
    assert_non_null(strstr(e->reference, "13"));
    const sph2d_eos_functions *f = e->functions;
    assert_int_equal(f->struct_size, sizeof(sph2d_eos_functions));
    assert_int_equal(f->abi_version, SPH2D_ABI_VERSION);
    assert_non_null(e->get_extension); /* the internal energy: make() asks for it */
    const char *names[] = {"rho0", "c0", "gamma", "p0"};
    size_t k = 0;
    for (; e->params[k]; k++) {
        const sph2d_param_spec *s = e->params[k];
        assert_int_equal(s->struct_size, sizeof(sph2d_param_spec));
        assert_string_equal(s->name, names[k]);
        assert_int_equal(s->type, SPH2D_PARAM_DOUBLE);
        assert_true(strlen(s->unit) > 0 && strlen(s->description) > 0);
        assert_int_equal(!!(s->flags & SPH2D_PARAM_REQUIRED), k == 1);
    }
    assert_int_equal(k, 4);
    assert_true(e->params[0]->default_value == 1000.0);
    assert_true(e->params[2]->default_value == 7.0 && e->params[2]->min == 1.0);
    assert_true(e->params[3]->default_value == 0.0);
}

static void test_reference_point(void **state)
{
    (void)state;
    for (size_t k = 0; k < NCASES; k++) {
        inst *in = make(cases[k][0], cases[k][1]);
        double rho0, c0, rho = 1000.0, p, c;
        assert_int_equal(in->e->reference(in->st, &rho0, &c0), SPH2D_OK);
        assert_true(rho0 == 1000.0 && c0 == 20.0);
        assert_int_equal(in->e->pressure(in->st, &TU_EOS_BLOCK(1, &rho), &p, &c), SPH2D_OK);
        assert_true(p == cases[k][1]); /* exactly P0 */
        assert_true(c == 20.0);
        drop(in);
    }
}

/* Strictly increasing on [900, 1100], and c^2 is the slope dp/drho. */
static void test_monotonic_and_sound_speed(void **state)
{
    (void)state;
    enum { N = 2001 };
    static double rho[N], p[N], c[N];
    for (int i = 0; i < N; i++)
        rho[i] = 900.0 + 200.0 * i / (N - 1);
    for (size_t k = 0; k < NCASES; k++) {
        inst *in = make(cases[k][0], cases[k][1]);
        assert_int_equal(in->e->pressure(in->st, &TU_EOS_BLOCK(N, rho), p, c), SPH2D_OK);
        for (int i = 1; i < N; i++)
            if (!(p[i] > p[i - 1]))
                fail_msg("gamma %g: p(%g) = %g <= p(%g) = %g", cases[k][0], rho[i], p[i],
                         rho[i - 1], p[i - 1]);
        for (int i = 0; i < N; i += 50) {
            const double d = 1e-3;
            double fd = (p_of(in, rho[i] + d) - p_of(in, rho[i] - d)) / (2.0 * d);
            if (fabs(c[i] - sqrt(fd)) > 1e-7 * c[i])
                fail_msg("gamma %g: c(%g) = %.12g, sqrt(dp/drho) = %.12g", cases[k][0], rho[i],
                         c[i], sqrt(fd));
        }
        /* c MAY be NULL: the same p */
        static double p2[N];
        assert_int_equal(in->e->pressure(in->st, &TU_EOS_BLOCK(N, rho), p2, NULL), SPH2D_OK);
        assert_memory_equal(p, p2, sizeof p);
        drop(in);
    }
}

static void test_closed_form(void **state)
{
    (void)state;
    inst *in = make(7.0, 1e3);
    double rho = 1050.0, p, c;
    assert_int_equal(in->e->pressure(in->st, &TU_EOS_BLOCK(1, &rho), &p, &c), SPH2D_OK);
    const double b = 1000.0 * 400.0 / 7.0;
    assert_close(p, b * (pow(1.05, 7.0) - 1.0) + 1e3, 1e-9 * p);
    assert_close(c, 20.0 * pow(1.05, 3.0), 1e-12 * c);
    drop(in);
    /* gamma = 1: p linear in rho with slope c0^2, c = c0 */
    in = make(1.0, 0.0);
    assert_int_equal(in->e->pressure(in->st, &TU_EOS_BLOCK(1, &rho), &p, &c), SPH2D_OK);
    assert_close(p, 400.0 * 50.0, 1e-9);
    assert_true(c == 20.0);
    drop(in);
}

/* An integer gamma takes the product path (p - P0 = B d (1 + r + ... + r^(g-1))), any other
 * the log1p/expm1 one: on either side of gamma = 7, and for densities a hair off rho0 where
 * p - P0 is tiny, the two agree in p - P0 to 1e-6 relative (the gap is 1e-7 in gamma) and
 * the product path keeps p - P0 to 1e-12 of the exact value. */
static void test_integer_gamma_path(void **state)
{
    (void)state;
    double rho[] = {1000.0 * (1.0 - 1e-9), 1000.0 * (1.0 + 1e-9), 999.0, 1001.0, 700.0, 1400.0};
    const size_t n = sizeof rho / sizeof rho[0];
    double p7[6], c7[6], pa[6], ca[6], pb[6], cb[6];
    inst *in7 = make(7.0, 0.0), *lo = make(7.0 - 1e-7, 0.0), *hi = make(7.0 + 1e-7, 0.0);
    assert_int_equal(in7->e->pressure(in7->st, &TU_EOS_BLOCK(n, rho), p7, c7), SPH2D_OK);
    assert_int_equal(lo->e->pressure(lo->st, &TU_EOS_BLOCK(n, rho), pa, ca), SPH2D_OK);
    assert_int_equal(hi->e->pressure(hi->st, &TU_EOS_BLOCK(n, rho), pb, cb), SPH2D_OK);
    const double b = 1000.0 * 400.0 / 7.0;
    for (size_t i = 0; i < n; i++) {
        double d7 = p7[i], mid = 0.5 * (pa[i] + pb[i]); /* P0 = 0: p is p - P0 */
        assert_close(d7, mid, 1e-6 * fabs(d7));
        assert_close(c7[i], 0.5 * (ca[i] + cb[i]), 1e-6 * c7[i]);
        /* exact: B ((rho/rho0)^7 - 1), through expm1/log1p in long double */
        long double d = ((long double)rho[i] - 1000.0L) / 1000.0L;
        double exact = (double)(b * expm1l(7.0L * log1pl(d)));
        assert_close(d7, exact, 1e-12 * fabs(exact));
    }
    drop(in7);
    drop(lo);
    drop(hi);
}

static void test_inverse(void **state)
{
    (void)state;
    enum { N = 401 };
    double rho[N], p[N], back[N];
    for (int i = 0; i < N; i++)
        rho[i] = 900.0 + 200.0 * i / (N - 1);
    for (size_t k = 0; k < NCASES; k++) {
        inst *in = make(cases[k][0], cases[k][1]);
        assert_int_equal(in->e->pressure(in->st, &TU_EOS_BLOCK(N, rho), p, NULL), SPH2D_OK);
        assert_int_equal(in->e->density(in->st, &TU_EOS_BLOCK(N, p), back), SPH2D_OK);
        for (int i = 0; i < N; i++)
            if (fabs(back[i] - rho[i]) > 1e-12 * rho[i])
                fail_msg("gamma %g p0 %g: density(pressure(%.15g)) = %.15g", cases[k][0],
                         cases[k][1], rho[i], back[i]);
        drop(in);
    }
}

/* e(rho) against composite Simpson of p/r^2 from rho0 to rho (through pressure()). */
static double e_numeric(const inst *in, double rho)
{
    enum { N = 2000 };
    static double r[N + 1], p[N + 1];
    double h = (rho - 1000.0) / N;
    for (int i = 0; i <= N; i++)
        r[i] = 1000.0 + i * h;
    assert_int_equal(in->e->pressure(in->st, &TU_EOS_BLOCK(N + 1, r), p, NULL), SPH2D_OK);
    double s = 0.0;
    for (int i = 0; i <= N; i++)
        s += (i == 0 || i == N ? 1.0 : (i % 2 ? 4.0 : 2.0)) * p[i] / (r[i] * r[i]);
    return s * h / 3.0;
}

static void test_internal_energy(void **state)
{
    (void)state;
    double rho[] = {900.0, 950.0, 999.0, 1000.0, 1000.5, 1020.0, 1100.0, 500.0, 1500.0};
    const size_t n = sizeof rho / sizeof rho[0];
    double e[sizeof rho / sizeof rho[0]];
    for (size_t k = 0; k < NCASES; k++) {
        inst *in = make(cases[k][0], cases[k][1]);
        assert_int_equal(in->ie->internal_energy(in->st, &TU_EOS_BLOCK(n, rho), e), SPH2D_OK);
        for (size_t i = 0; i < n; i++) {
            double ref = e_numeric(in, rho[i]);
            if (!isfinite(e[i]) || fabs(e[i] - ref) > 1e-9 * fabs(ref) + 1e-12)
                fail_msg("gamma %g p0 %g: e(%g) = %.15g, numerically %.15g", cases[k][0],
                         cases[k][1], rho[i], e[i], ref);
        }
        assert_true(e[3] == 0.0); /* e(rho0) */
        drop(in);
    }
}

/* gamma -> 1 passes continuously into the logarithmic law. */
static void test_gamma_one_limit(void **state)
{
    (void)state;
    double rho[] = {800.0, 990.0, 1010.0, 1300.0}, e1[4], e2[4], p1[4], p2[4];
    inst *a = make(1.0, 1e3), *b = make(1.0 + 1e-9, 1e3);
    assert_int_equal(a->ie->internal_energy(a->st, &TU_EOS_BLOCK(4, rho), e1), SPH2D_OK);
    assert_int_equal(b->ie->internal_energy(b->st, &TU_EOS_BLOCK(4, rho), e2), SPH2D_OK);
    assert_int_equal(a->e->pressure(a->st, &TU_EOS_BLOCK(4, rho), p1, NULL), SPH2D_OK);
    assert_int_equal(b->e->pressure(b->st, &TU_EOS_BLOCK(4, rho), p2, NULL), SPH2D_OK);
    for (int i = 0; i < 4; i++) {
        assert_true(isfinite(e1[i]));
        assert_close(e1[i], e2[i], 1e-6 * fabs(e1[i]));
        assert_close(p1[i], p2[i], 1e-6 * fabs(p1[i]));
        /* closed form at gamma = 1: B = rho0 c0^2 */
        double x = rho[i] / 1000.0, B = 1000.0 * 400.0;
        double ref = B / 1000.0 * log(x) + (1e3 - B) * (1.0 / 1000.0 - 1.0 / rho[i]);
        assert_close(e1[i], ref, 1e-9 * fabs(ref));
    }
    drop(a);
    drop(b);
}

static void test_bad_parameters(void **state)
{
    (void)state;
    const sph2d_plugin_descriptor *e = tait();
    struct {
        const char *name;
        double value;
    } bad[] = {{"c0", -1.0},  {"c0", 0.0},    {"c0", INFINITY}, {"rho0", 0.0},
               {"rho0", -3.0}, {"gamma", 0.5}, {"gamma", NAN},   {"p0", INFINITY}};
    for (size_t k = 0; k < sizeof bad / sizeof bad[0]; k++) {
        tu_host_ctx ctx = {0};
        if (strcmp(bad[k].name, "c0") != 0)
            tu_set(&ctx, "c0", 20.0);
        tu_set(&ctx, bad[k].name, bad[k].value);
        sph2d_host host = tu_host(&ctx);
        void *st = NULL;
        int rc = e->create(&host, &st);
        if (rc == SPH2D_OK)
            fail_msg("create accepted %s = %g", bad[k].name, bad[k].value);
        assert_int_equal(rc, SPH2D_ERR_PARAM);
        assert_int_equal(ctx.last_status, rc);
        if (strstr(ctx.last_error, bad[k].name) == NULL)
            fail_msg("message '%s' does not name %s", ctx.last_error, bad[k].name);
    }
    /* the value itself is in the message */
    tu_host_ctx ctx = {0};
    tu_set(&ctx, "c0", -1.0);
    sph2d_host host = tu_host(&ctx);
    void *st = NULL;
    assert_int_not_equal(e->create(&host, &st), SPH2D_OK);
    assert_non_null(strstr(ctx.last_error, "c0 = -1"));
    /* a parameter of the wrong type: the host's status comes back */
    tu_host_ctx sctx = {0};
    tu_set(&sctx, "c0", 20.0);
    sctx.names[sctx.n] = "gamma";
    sctx.strings[sctx.n++] = "seven";
    host = tu_host(&sctx);
    assert_int_equal(e->create(&host, &st), SPH2D_ERR_PARAM);
    assert_non_null(strstr(sctx.last_error, "gamma"));
    /* c0 not given at all: said to be required */
    tu_host_ctx nctx = {0};
    host = tu_host(&nctx);
    assert_int_equal(e->create(&host, &st), SPH2D_ERR_PARAM);
    assert_non_null(strstr(nctx.last_error, "c0"));
    assert_non_null(strstr(nctx.last_error, "required"));
    e->destroy(NULL);
}

static void test_defaults(void **state)
{
    (void)state;
    const sph2d_plugin_descriptor *e = tait();
    tu_host_ctx ctx = {0};
    tu_set(&ctx, "c0", 30.0);
    sph2d_host host = tu_host(&ctx);
    void *st = NULL;
    assert_int_equal(e->create(&host, &st), SPH2D_OK);
    double rho0, c0, rho = 1010.0, p;
    const sph2d_eos_functions *f = e->functions;
    assert_int_equal(f->reference(st, &rho0, &c0), SPH2D_OK);
    assert_true(rho0 == 1000.0 && c0 == 30.0);
    assert_int_equal(f->pressure(st, &TU_EOS_BLOCK(1, &rho), &p, NULL), SPH2D_OK);
    assert_close(p, 1000.0 * 900.0 / 7.0 * (pow(1.01, 7.0) - 1.0), 1e-9 * p);
    e->destroy(st);
}

static void test_domain(void **state)
{
    (void)state;
    inst *in = make(7.0, 1e3);
    double bad[][3] = {{1000.0, 0.0, 1000.0}, {1000.0, -1.0, 1000.0}, {1000.0, NAN, 1000.0},
                       {1000.0, INFINITY, 1000.0}};
    for (size_t k = 0; k < sizeof bad / sizeof bad[0]; k++) {
        double p[3], c[3], e[3];
        in->ctx.last_error[0] = '\0';
        assert_int_equal(in->e->pressure(in->st, &TU_EOS_BLOCK(3, bad[k]), p, c), SPH2D_ERR_DOMAIN);
        assert_int_equal(in->ctx.last_status, SPH2D_ERR_DOMAIN);
        assert_non_null(strstr(in->ctx.last_error, "rho[1]"));
        assert_int_equal(in->e->pressure(in->st, &TU_EOS_BLOCK(3, bad[k]), p, NULL), SPH2D_ERR_DOMAIN);
        in->ctx.last_error[0] = '\0';
        assert_int_equal(in->ie->internal_energy(in->st, &TU_EOS_BLOCK(3, bad[k]), e), SPH2D_ERR_DOMAIN);
        assert_non_null(strstr(in->ctx.last_error, "rho[1]"));
    }
    /* no density gives p <= p0 - B: (p - p0)/B + 1 <= 0 */
    const double B = 1000.0 * 400.0 / 7.0;
    double pb[][2] = {{1e3, 1e3 - B}, {1e3, 1e3 - 2.0 * B}, {1e3, NAN}, {1e3, INFINITY}};
    for (size_t k = 0; k < sizeof pb / sizeof pb[0]; k++) {
        double rho[2];
        in->ctx.last_error[0] = '\0';
        assert_int_equal(in->e->density(in->st, &TU_EOS_BLOCK(2, pb[k]), rho), SPH2D_ERR_DOMAIN);
        assert_non_null(strstr(in->ctx.last_error, "p[1]"));
    }
    /* just above the bound there is a (small) density */
    double p = 1e3 - 0.999 * B, rho;
    assert_int_equal(in->e->density(in->st, &TU_EOS_BLOCK(1, &p), &rho), SPH2D_OK);
    assert_true(rho > 0.0 && rho < 1000.0);
    drop(in);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_descriptor),
        cmocka_unit_test(test_reference_point),
        cmocka_unit_test(test_monotonic_and_sound_speed),
        cmocka_unit_test(test_closed_form),
        cmocka_unit_test(test_integer_gamma_path),
        cmocka_unit_test(test_inverse),
        cmocka_unit_test(test_internal_energy),
        cmocka_unit_test(test_gamma_one_limit),
        cmocka_unit_test(test_bad_parameters),
        cmocka_unit_test(test_defaults),
        cmocka_unit_test(test_domain),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
