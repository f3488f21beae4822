/* Tests of the rheology plugin "artificial": Monaghan's artificial viscosity Pi_ab. */
#include <math.h>

#include "testutil.h"

static const sph2d_plugin_descriptor *artificial(void)
{
    const sph2d_plugin_descriptor *r =
        tu_plugin("rheology-artificial", SPH2D_KIND_RHEOLOGY, "artificial");
    assert_non_null(r);
    return r;
}

/* A fixed-seed linear congruential generator (Knuth's MMIX constants): the same blocks on
 * every platform, unlike rand(). */
static uint64_t lcg_state = 12345u;
static double uniform(double a, double b)
{
    lcg_state = lcg_state * 6364136223846793005u + 1442695040888963407u;
    return a + (b - a) * (double)(lcg_state >> 11) / 9007199254740992.0; /* 2^53 */
}

enum { NMAX = 70 };

/* A block of up to NMAX pairs, with its arrays. */
typedef struct pairs {
    sph2d_pair_block b;
    double dx[NMAX], dy[NMAX], r2[NMAX], dvx[NMAX], dvy[NMAX];
    double rho_b[NMAX], p_b[NMAX], c_b[NMAX], mass_b[NMAX], f[NMAX];
    uint8_t kind_b[NMAX];
    int32_t material_b[NMAX]; /* 0: one material */
} pairs;

static void random_block(pairs *P, size_t n)
{
    memset(P, 0, sizeof *P);
    const double h = uniform(0.005, 0.05);
    P->b = (sph2d_pair_block){SPH2D_HEADER(sph2d_pair_block),
                              .n = n,
                              .h = h,
                              .rho_a = uniform(980.0, 1020.0),
                              .p_a = uniform(0.0, 1e4),
                              .c_a = uniform(15.0, 25.0),
                              .dx = P->dx,
                              .dy = P->dy,
                              .r2 = P->r2,
                              .dvx = P->dvx,
                              .dvy = P->dvy,
                              .rho_b = P->rho_b,
                              .p_b = P->p_b,
                              .c_b = P->c_b,
                              .mass_b = P->mass_b,
                              .f = P->f,
                              .kind_b = P->kind_b,
                              .material_b = P->material_b};
    for (size_t i = 0; i < n; i++) {
        P->dx[i] = uniform(-2.0, 2.0) * h;
        P->dy[i] = uniform(-2.0, 2.0) * h;
        P->r2[i] = P->dx[i] * P->dx[i] + P->dy[i] * P->dy[i];
        P->dvx[i] = uniform(-1.0, 1.0);
        P->dvy[i] = uniform(-1.0, 1.0);
        P->rho_b[i] = uniform(980.0, 1020.0);
        P->p_b[i] = uniform(0.0, 1e4);
        P->c_b[i] = uniform(15.0, 25.0);
        P->mass_b[i] = 1000.0 * h * h;
        P->f[i] = -uniform(0.0, 1.0) / (h * h * h * h);
    }
}

/* Monaghan (1992), written out independently of the plugin. */
static double pi_reference(const pairs *P, size_t i, double alpha, double beta, double eta2)
{
    const sph2d_pair_block *b = &P->b;
    double vx = P->dvx[i] * P->dx[i] + P->dvy[i] * P->dy[i];
    if (vx >= 0.0)
        return 0.0;
    double mu = b->h * vx / (P->r2[i] + eta2 * b->h * b->h);
    double cbar = (b->c_a + P->c_b[i]) / 2.0, rhobar = (b->rho_a + P->rho_b[i]) / 2.0;
    return (-alpha * cbar * mu + beta * mu * mu) / rhobar;
}

/* An instance with the given parameters (a NaN leaves the parameter to its default). */
typedef struct inst {
    const sph2d_plugin_descriptor *d;
    const sph2d_rheology_functions *r; /* d->functions */
    tu_host_ctx ctx;
    sph2d_host host;
    void *st;
} inst;

static inst *make(double alpha, double beta, double eta2)
{
    inst *in = calloc(1, sizeof *in);
    assert_non_null(in);
    in->d = artificial();
    in->r = in->d->functions;
    if (!isnan(alpha))
        tu_set(&in->ctx, "alpha", alpha);
    if (!isnan(beta))
        tu_set(&in->ctx, "beta", beta);
    if (!isnan(eta2))
        tu_set(&in->ctx, "eta2", eta2);
    in->host = tu_host(&in->ctx);
    int rc = in->d->create(&in->host, &in->st);
    if (rc != SPH2D_OK)
        fail_msg("create: %d %s", rc, in->ctx.last_error);
    return in;
}

static void drop(inst *in)
{
    in->d->destroy(in->st);
    free(in);
}

/* pi for a block through the plugin; visc (and pi past n) must stay as the host set them. */
static void run(const inst *in, const pairs *P, double *pi)
{
    const size_t n = P->b.n;
    double visc[NMAX + 1];
    for (size_t i = 0; i <= NMAX; i++) {
        pi[i] = i < n ? 0.0 : -7.0;
        visc[i] = 0.0;
    }
    sph2d_pair_terms out = {SPH2D_HEADER(sph2d_pair_terms), pi, visc};
    assert_int_equal(in->r->pair_terms(in->st, &P->b, &out), SPH2D_OK);
    for (size_t i = 0; i <= NMAX; i++) {
        assert_true(visc[i] == 0.0);
        if (i >= n)
            assert_true(pi[i] == -7.0);
    }
}

static void test_descriptor(void **state)
{
    (void)state;
    const sph2d_plugin_descriptor *r = artificial();
    assert_int_equal(r->struct_size, sizeof(sph2d_plugin_descriptor));
    assert_int_equal(r->abi_version, SPH2D_ABI_VERSION);
    assert_int_equal(r->kind, SPH2D_KIND_RHEOLOGY);
    assert_int_equal(r->kind_version, SPH2D_ABI_VERSION);
    assert_string_equal(r->version, "1.0.0");
    assert_non_null(strstr(r->reference, "Monaghan"));
    const sph2d_rheology_functions *fn = r->functions;
    assert_int_equal(fn->struct_size, sizeof(sph2d_rheology_functions));
    assert_non_null(fn->pair_terms);
    assert_null(r->get_extension); /* no stress extension: pair terms only */
    const char *names[] = {"alpha", "beta", "eta2"};
    const double defaults[] = {0.01, 0.0, 0.01};
    size_t k = 0;
    for (; r->params[k]; k++) {
        const sph2d_param_spec *s = r->params[k];
        assert_int_equal(s->struct_size, sizeof(sph2d_param_spec));
        assert_string_equal(s->name, names[k]);
        assert_true(s->default_value == defaults[k]);
        assert_true((s->flags & SPH2D_PARAM_HAS_MIN) && s->min == 0.0);
        assert_string_equal(s->unit, "1");
    }
    assert_int_equal(k, 3);
    assert_true(r->params[2]->flags & SPH2D_PARAM_MIN_EXCLUSIVE);
    r->destroy(NULL);
}

static void test_query(void **state)
{
    (void)state;
    inst *in = make(NAN, NAN, NAN);
    sph2d_rheology_caps caps = {SPH2D_HEADER(sph2d_rheology_caps), 0xffu, 7u, 3.0};
    assert_int_equal(in->r->query(in->st, &caps), SPH2D_OK);
    assert_int_equal(caps.flags, SPH2D_RHEO_PAIR_TERMS);
    assert_true(caps.max_kinematic_viscosity == 0.0);
    drop(in);
}

/* Random blocks of every size 1..70: the formula where v.x < 0, exactly 0 elsewhere. */
static void test_random_blocks(void **state)
{
    (void)state;
    const double prm[][3] = {{0.1, 0.2, 0.01}, {0.01, 0.0, 0.01}, {1.0, 2.0, 0.1}};
    static pairs P;
    double pi[NMAX + 1];
    for (size_t c = 0; c < 3; c++) {
        inst *in = make(prm[c][0], prm[c][1], prm[c][2]);
        size_t approaching = 0, receding = 0;
        for (size_t n = 1; n <= NMAX; n++) {
            random_block(&P, n);
            run(in, &P, pi);
            for (size_t i = 0; i < n; i++) {
                double ref = pi_reference(&P, i, prm[c][0], prm[c][1], prm[c][2]);
                if (P.dvx[i] * P.dx[i] + P.dvy[i] * P.dy[i] < 0.0) {
                    approaching++;
                    assert_true(pi[i] > 0.0);
                    if (!(fabs(pi[i] - ref) <= 1e-13 * ref))
                        fail_msg("n %zu pair %zu: pi = %.17g, expected %.17g", n, i, pi[i], ref);
                } else {
                    receding++;
                    assert_true(pi[i] == 0.0);
                }
            }
        }
        assert_true(approaching > 500 && receding > 500);
        drop(in);
    }
}

/* Defaults (alpha 0.01, beta 0, eta2 0.01); alpha = beta = 0 gives 0. */
static void test_defaults_and_zero(void **state)
{
    (void)state;
    static pairs P;
    double pi[NMAX + 1];
    inst *in = make(NAN, NAN, NAN);
    random_block(&P, NMAX);
    run(in, &P, pi);
    for (size_t i = 0; i < NMAX; i++) {
        double ref = pi_reference(&P, i, 0.01, 0.0, 0.01);
        if (!(fabs(pi[i] - ref) <= 1e-13 * ref))
            fail_msg("pair %zu: pi = %.17g, expected %.17g", i, pi[i], ref);
    }
    drop(in);
    in = make(0.0, 0.0, 0.01);
    random_block(&P, NMAX);
    run(in, &P, pi);
    for (size_t i = 0; i < NMAX; i++)
        assert_true(pi[i] == 0.0);
    drop(in);
}

/* Pairs at r = 0 or with v_ab perpendicular to x_ab, and an empty block. */
static void test_edge_pairs(void **state)
{
    (void)state;
    static pairs P;
    double pi[NMAX + 1];
    inst *in = make(1.0, 1.0, 0.01);
    random_block(&P, 3);
    P.dx[0] = P.dy[0] = P.r2[0] = 0.0; /* coincident: v.x = 0 */
    P.dx[1] = 1e-3, P.dy[1] = 0.0, P.r2[1] = 1e-6, P.dvx[1] = 0.0, P.dvy[1] = 5.0;
    P.dx[2] = 1e-3, P.dy[2] = 0.0, P.r2[2] = 1e-6, P.dvx[2] = -1e-300, P.dvy[2] = 0.0;
    run(in, &P, pi);
    assert_true(pi[0] == 0.0 && pi[1] == 0.0);
    assert_true(pi[2] >= 0.0 && isfinite(pi[2]));
    P.b.n = 0;
    run(in, &P, pi);
    drop(in);
}

static void test_bad_parameters(void **state)
{
    (void)state;
    const sph2d_plugin_descriptor *r = artificial();
    const char *names[] = {"alpha", "beta", "eta2", "eta2", "alpha"};
    const double values[] = {-0.1, -1.0, 0.0, -0.01, INFINITY};
    for (size_t k = 0; k < 5; k++) {
        tu_host_ctx ctx = {0};
        tu_set(&ctx, names[k], values[k]);
        sph2d_host host = tu_host(&ctx);
        void *st = NULL;
        int rc = r->create(&host, &st);
        if (rc == SPH2D_OK)
            fail_msg("create accepted %s = %g", names[k], values[k]);
        assert_int_equal(rc, SPH2D_ERR_PARAM);
        assert_int_equal(ctx.last_status, SPH2D_ERR_PARAM);
        if (strstr(ctx.last_error, names[k]) == NULL)
            fail_msg("message '%s' does not name %s", ctx.last_error, names[k]);
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_descriptor),      cmocka_unit_test(test_query),
        cmocka_unit_test(test_random_blocks),   cmocka_unit_test(test_defaults_and_zero),
        cmocka_unit_test(test_edge_pairs),      cmocka_unit_test(test_bad_parameters),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
