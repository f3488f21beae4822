/* Shared pieces of the tests that run simulations: the stock plugins, start and finish,
 * stepping, the resting tank, end states and the 1-vs-2-threads comparison. */
#ifndef SPH2D_SIMTEST_H
#define SPH2D_SIMTEST_H

#include <math.h>
#include <omp.h>
#include <stdlib.h>
#include <string.h>

#include "sim.h"
#include "tank.h"
#include "testutil.h"

static inline double *st_copy(const double *v, size_t n)
{
    if (v == NULL)
        return NULL;
    double *d = malloc(n * sizeof *d);
    memcpy(d, v, n * sizeof *d);
    return d;
}

/* Appends a body to case c (no particles yet: set c->body) and returns its index. */
static inline size_t st_add_body(sph2d_case *c, const sph2d_body *b)
{
    c->bodies = realloc(c->bodies, (c->n_bodies + 1) * sizeof *c->bodies);
    c->bodies[c->n_bodies] = *b;
    return c->n_bodies++;
}

/* An imposed body: G at (cx, cy), the velocity series (t, vx, vy, omega) of n samples
 * (copied), interpolated as `interp`; `hold` makes it a /motions entry of earlier files. */
static inline size_t st_impose(sph2d_case *c, size_t n, const double *t, const double *vx,
                               const double *vy, const double *om, double cx, double cy,
                               int interp, int hold)
{
    sph2d_body b = {0};
    b.motion = SPH2D_BODY_IMPOSED;
    b.n = n;
    b.t = st_copy(t, n), b.svx = st_copy(vx, n), b.svy = st_copy(vy, n), b.somega = st_copy(om, n);
    b.cx = cx, b.cy = cy;
    b.interpolation = interp;
    b.hold = hold;
    b.outline_support = 1.0;
    c->legacy_motions = hold;
    return st_add_body(c, &b);
}

/* A free body of mass M and inertia I about G = (cx, cy), at rest. */
static inline size_t st_free_body(sph2d_case *c, double M, double I, double cx, double cy)
{
    sph2d_body b = {0};
    b.motion = SPH2D_BODY_FREE;
    b.mass = M, b.inertia = I;
    b.cx = cx, b.cy = cy;
    b.outline_support = 1.0;
    return st_add_body(c, &b);
}

/* The stock plugins of the simple test cases: Wendland, Tait (rho0 = 1000, c0), Monaghan's
 * artificial viscosity with its defaults. */
static inline void st_stock_plugins(sph2d_case *c, double c0)
{
    snprintf(c->kernel.id, sizeof c->kernel.id, "wendland");
    snprintf(c->eos.id, sizeof c->eos.id, "tait");
    sph2d_paramset_set_double(c->eos.params, "c0", c0);
    sph2d_paramset_set_double(c->eos.params, "rho0", 1000.0);
    snprintf(c->rheology.id, sizeof c->rheology.id, "artificial");
}

/* A registry with the eight stock plugins of the build. */
static inline sph2d_registry *st_stock(void)
{
    sph2d_registry *r = sph2d_registry_create();
    sph2d_registry_load_dir(r, tu_path("plugins"));
    assert_int_equal(sph2d_registry_count(r), 8);
    return r;
}

/* sph2d_sim_create on c must refuse it as bad input (exit 2) with every `want` in the
 * message; c is freed. */
static inline void st_refused_with(sph2d_case *c, const char *const *want, size_t n_want)
{
    sph2d_registry *r = st_stock();
    sph2d_sim *s = NULL;
    sph2d_error err = {0};
    assert_int_equal(sph2d_sim_create(c, r, &s, &err), SPH2D_ERR_INPUT);
    print_message("%s\n", err.message);
    assert_null(s);
    for (size_t q = 0; q < n_want; q++)
        if (strstr(err.message, want[q]) == NULL)
            fail_msg("'%s' not in: %s", want[q], err.message);
    assert_int_equal(sph2d_exit_code(err.code), 2);
    sph2d_case_free(c);
    sph2d_registry_free(r);
}

/* A simulation of case c with the stock plugins; st_finish() releases all three. */
static inline sph2d_sim *st_start(const sph2d_case *c, sph2d_registry **r)
{
    *r = st_stock();
    sph2d_sim *s = NULL;
    sph2d_error err = {0};
    if (sph2d_sim_create(c, *r, &s, &err) != SPH2D_OK)
        fail_msg("sim_create: %s", err.message);
    return s;
}

static inline void st_finish(sph2d_sim *s, sph2d_case *c, sph2d_registry *r)
{
    sph2d_sim_free(s);
    sph2d_case_free(c);
    sph2d_registry_free(r);
}

static inline void st_run_steps(sph2d_sim *s, int steps)
{
    sph2d_error err = {0};
    for (int k = 0; k < steps; k++)
        if (sph2d_sim_step(s, &err) != SPH2D_OK)
            fail_msg("step %d: %s", k, err.message);
}

static inline void st_run_until(sph2d_sim *s, double t)
{
    sph2d_error err = {0};
    while (sph2d_sim_time(s) < t)
        if (sph2d_sim_step(s, &err) != SPH2D_OK)
            fail_msg("t = %g: %s", sph2d_sim_time(s), err.message);
}

/* The resting tank of the hydrostatic tests: water H = 0.25 m deep filling a tank W = 2 m
 * wide (about 5,000 particles at dx = 0.01), three wall layers covering the kernel support
 * (2.83 dx), Wendland at h = 1.414 dx as DualSPHysics sets it, the exact hydrostatic start,
 * Fourtakas delta-SPH 0.1 and Verlet (one force evaluation per step: the tests also run
 * under the sanitizers).  One pressure probe "bottom" mid-tank at the fluid's floor (its
 * lowest row's volume starts there), where the exact pressure is st_tank.p_bottom. */
typedef struct st_tank {
    double H, g, dx, W, surface, p_bottom;
} st_tank;

static inline st_tank st_resting_tank(sph2d_case *c, int boundary_model)
{
    st_tank k = {0.25, 9.81, 0.01, 2.0, 0.0, 0.0};
    tank_spec t = {k.dx, 1.414, k.W, 0.35, k.W - k.dx, k.H, 10.0 * sqrt(k.g * k.H), 1000.0, k.g, 3,
                   "wendland", 0.02};
    assert_int_equal(tank_build(c, &t), 0);
    k.surface = (floor(k.H / k.dx + 1e-9) + 0.5) * k.dx; /* top row + half a spacing */
    k.p_bottom = 1000.0 * k.g * (k.surface - 0.5 * k.dx);
    c->params.hydrostatic_init = 1;
    c->params.hydrostatic_surface_y = k.surface;
    c->params.delta_sph = 0.1;
    c->params.delta_sph_variant = SPH2D_DELTA_FOURTAKAS;
    c->params.integrator = SPH2D_INTEGRATOR_VERLET;
    c->params.boundary_model = boundary_model;
    c->probes.n_pressure = 1;
    c->probes.px = malloc(sizeof(double));
    c->probes.py = malloc(sizeof(double));
    c->probes.pname = calloc(1, sizeof(char *));
    c->probes.px[0] = 0.5 * k.W, c->probes.py[0] = 0.5 * k.dx;
    c->probes.pname[0] = strdup("bottom");
    return k;
}

/* Runs a resting tank's case c for 1 s: its largest speed and the bottom probe's pressure.
 * The simulation is returned for further checks (st_finish releases it). */
static inline sph2d_sim *st_rest(const sph2d_case *c, sph2d_registry **r, double *vmax, double *pb)
{
    sph2d_sim *s = st_start(c, r);
    st_run_until(s, 1.0);
    sph2d_error err = {0};
    sph2d_diagnostics d;
    assert_int_equal(sph2d_sim_diagnostics(s, &d, &err), 0);
    assert_int_equal(sph2d_sim_probes(s, pb, NULL, &err), 0);
    *vmax = d.vmax;
    return s;
}

/* The particles a tank spec builds. */
static inline size_t st_count(const tank_spec *t)
{
    sph2d_case c;
    assert_int_equal(tank_build(&c, t), 0);
    size_t n = c.n;
    sph2d_case_free(&c);
    return n;
}

/* A run's state as the comparisons below take it: x, y, vx, vy, rho, p (n each, case
 * order), then the time: ST_STATE(n) doubles. */
#define ST_STATE(n) (6 * (n) + 1)
static inline void st_state(const sph2d_sim *s, size_t n, double *out)
{
    sph2d_sim_get_state(s, out, out + n, out + 2 * n, out + 3 * n, out + 4 * n, out + 5 * n, NULL);
    out[6 * n] = sph2d_sim_time(s);
}

/* Runs case c (then released) for `steps` steps on `threads` threads; its end state (n
 * particles) into out, as st_state. */
static inline void st_run_state(sph2d_case *c, int threads, int steps, size_t n, double *out)
{
    omp_set_num_threads(threads);
    sph2d_registry *r = NULL;
    sph2d_sim *s = st_start(c, &r);
    st_run_steps(s, steps);
    st_state(s, n, out);
    st_finish(s, c, r);
}

/* Two states of `count` doubles are bitwise equal, or the test fails naming the first
 * difference. */
static inline void st_assert_bitwise(const double *a, const double *b, size_t count, int integrator)
{
    if (memcmp(a, b, count * sizeof *a) == 0)
        return;
    size_t k = 0;
    while (a[k] == b[k])
        k++;
    fail_msg("integrator %d: 1 and 2 threads differ at value %zu: %.17g vs %.17g", integrator, k, a[k],
             b[k]);
}

/* A run of n particles with the given thread count and integrator, ending in st_state(). */
typedef void (*st_run_fn)(int threads, double *out, size_t n, int integrator);

/* For both integrators: run with 1 and with 2 threads, the states bitwise equal, and the run
 * did something (time advanced, max |v| > 0.05 m/s); then check(state, n), when given, on
 * the state.  Leaves 2 threads set. */
static inline void st_thread_count_bitwise(st_run_fn run, size_t n,
                                           void (*check)(const double *state, size_t n))
{
    for (int integ = 0; integ < 2; integ++) {
        double *a = calloc(ST_STATE(n), sizeof *a), *b = calloc(ST_STATE(n), sizeof *b);
        run(1, a, n, integ);
        run(2, b, n, integ);
        assert_true(a[6 * n] > 0.0);
        st_assert_bitwise(a, b, ST_STATE(n), integ);
        double vmax = 0;
        for (size_t k = 0; k < n; k++)
            vmax = fmax(vmax, hypot(a[2 * n + k], a[3 * n + k]));
        assert_true(vmax > 0.05);
        if (check)
            check(a, n);
        free(a), free(b);
    }
    omp_set_num_threads(2);
}

#endif
