/* Tests of the wall boundary models: the Adami et al. (2012) pre-pass on a static lattice,
 * the imposed acceleration of moving walls, a resting tank and thread independence. */
#include <math.h>
#include <omp.h>

#include "bodies.h"
#include "simtest.h"

/* One imposed motion of all boundary particles, as the /motions of earlier files (held at
 * its ends): centre (cx, cy), the velocity series (t, vx, vy, omega) of n samples. */
static void set_motion(sph2d_case *c, size_t n, const double *t, const double *vx,
                       const double *vy, const double *om, double cx, double cy)
{
    st_impose(c, n, t, vx, vy, om, cx, cy, SPH2D_INTERP_LINEAR, 1);
    for (size_t k = 0; k < c->n; k++)
        c->body[k] = c->kind[k] == SPH2D_BOUNDARY ? 0 : -1;
}

/* The imposed acceleration of a rigid motion: the slope of the velocity series (taken from
 * the right at a sample, 0 outside the series) plus the tangential and centripetal terms. */
static void test_motion_acceleration(void **st)
{
    (void)st;
    sph2d_case c;
    tank_spec t = {0.1, 1.3, 1.0, 1.0, 0.5, 0.5, 10.0, 1000.0, 9.81, 1, "wendland", 0.02};
    assert_int_equal(tank_build(&c, &t), 0);
    const double ts[] = {0.0, 1.0, 3.0}, vx[] = {0.0, 2.0, 2.0}, vy[] = {1.0, 1.0, -3.0};
    const double om[] = {0.0, 0.5, 1.5};
    set_motion(&c, 3, ts, vx, vy, om, 0.5, 0.5);
    sph2d_registry *r = NULL;
    sph2d_sim *s = st_start(&c, &r);
    size_t k = 0;
    while (s->pa.kind[k] != SPH2D_BOUNDARY)
        k++;
    double ax, ay;
    const sph2d_rbody *b = &s->bodies[0];
    /* t = 0.5: a_c = (2, 0), omega = 0.25, domega/dt = 0.5 */
    sph2d_bodies_impose(s, 0.5);
    sph2d_bodies_place(s);
    assert_true(fabs(b->ax - 2.0) < 1e-15 && fabs(b->ay) < 1e-15);
    assert_true(fabs(b->omega - 0.25) < 1e-15 && fabs(b->alpha - 0.5) < 1e-15);
    assert_true(fabs(b->gx - (0.5 + 0.25)) < 1e-15 && fabs(b->gy - 1.0) < 1e-15);
    sph2d_body_point_accel(b, s->pa.x[k], s->pa.y[k], &ax, &ay);
    double qx = s->pa.x[k] - b->gx, qy = s->pa.y[k] - b->gy;
    assert_true(fabs(ax - (2.0 - 0.5 * qy - 0.0625 * qx)) < 1e-12);
    assert_true(fabs(ay - (0.5 * qx - 0.0625 * qy)) < 1e-12);
    /* cross-check against a central difference of the imposed velocity */
    const double e = 1e-6;
    sph2d_bodies_impose(s, 0.5 + e);
    sph2d_bodies_place(s);
    double vxp = s->pa.vx[k], vyp = s->pa.vy[k];
    sph2d_bodies_impose(s, 0.5 - e);
    sph2d_bodies_place(s);
    double vxm = s->pa.vx[k], vym = s->pa.vy[k];
    assert_true(fabs((vxp - vxm) / (2 * e) - ax) < 1e-6);
    assert_true(fabs((vyp - vym) / (2 * e) - ay) < 1e-6);
    /* at a sample time, the segment to the right: t = 1 -> a_c = (0, -2), alpha = 0.5 */
    sph2d_bodies_impose(s, 1.0);
    assert_true(b->ax == 0.0 && b->ay == -2.0 && b->alpha == 0.5);
    /* after the series: constant velocities, only the centripetal term (omega = 1.5) */
    sph2d_bodies_impose(s, 4.0);
    sph2d_bodies_place(s);
    assert_true(b->ax == 0.0 && b->ay == 0.0 && b->alpha == 0.0 && b->omega == 1.5);
    sph2d_body_point_accel(b, s->pa.x[k], s->pa.y[k], &ax, &ay);
    qx = s->pa.x[k] - b->gx, qy = s->pa.y[k] - b->gy;
    assert_true(fabs(ax + 2.25 * qx) < 1e-12 && fabs(ay + 2.25 * qy) < 1e-12);
    /* the position is the exact integral of the linear series: c(4) = c(0) + (3, -1 + 1.5) */
    assert_true(fabs(b->gx - (0.5 + 1.0 + 4.0 + 2.0)) < 1e-12);
    assert_true(fabs(b->gy - (0.5 + 1.0 - 2.0 - 3.0)) < 1e-12);
    st_finish(s, &c, r);
}

/* The pre-pass on a static lattice: a floor of 3 layers of wall particles (y = 0, -dx,
 * -2dx) under fluid at y = dx, 2dx, ... holding the exact hydrostatic field of the
 * effective gravity g - a_w, p = rho0 |g - a_w| (H - y); one more wall particle far from
 * any fluid.  For a wall that accelerates upwards with a, the fluid's field is that of
 * gravity g + a (an elevator), and eq. 27 extrapolates it. */
static void lattice_check(double a_up)
{
    const double dx = 0.01, H = 0.195, rho0 = 1000.0, g = 9.81, geff = g + a_up;
    const double W = 0.4;
    /* 39 x 19 fluid particles at x = dx .. W - dx, y = dx .. 19 dx; the surface H half a
     * spacing above the top row */
    tank_spec t = {dx, 1.414, W, 0.3, W - dx, 0.19, 20.0, rho0, g, 3, "wendland", 0.02};
    sph2d_case c;
    assert_int_equal(tank_build(&c, &t), 0);
    /* the lone wall particle: the top of the right wall's inner layer, far above the water */
    size_t lone = 0;
    for (size_t k = 0; k < c.n; k++)
        if (c.kind[k] == SPH2D_BOUNDARY && fabs(c.x[k] - W) < 1e-12 && c.y[k] > c.y[lone])
            lone = k;
    assert_true(fabs(c.x[lone] - W) < 1e-12 && c.y[lone] > H + 0.05);
    c.params.boundary_model = SPH2D_BOUNDARY_MODEL_ADAMI;
    if (a_up != 0.0) {
        const double ts[] = {0.0, 1.0}, z[] = {0.0, 0.0}, vy[] = {0.0, a_up};
        set_motion(&c, 2, ts, z, vy, z, 0.5 * W, 0.0);
    }
    sph2d_registry *r = NULL;
    sph2d_sim *s = st_start(&c, &r);
    sph2d_particles *pa = &s->pa;
    /* the fluid's exact field, its density through the EOS inverse */
    void *est = sph2d_instance_state(s->eos);
    for (size_t k = 0; k < pa->n; k++) {
        if (pa->kind[k] == SPH2D_FLUID) {
            pa->p[k] = rho0 * geff * (H - pa->y[k]);
            assert_int_equal(s->eos_d->density(est, &TU_EOS_BLOCK(1, &pa->p[k]), &pa->rho[k]), SPH2D_OK);
        } else {
            pa->p[k] = pa->rho[k] = pa->c[k] = -1.0; /* must all be overwritten */
        }
    }
    sph2d_grid_build(&s->grid, pa->n, pa->x, pa->y);
    sph2d_error err = {0};
    assert_int_equal(sph2d_boundary_adami(s, &err), SPH2D_OK);
    const double tol = 0.01 * rho0 * geff * H, sup = s->kt.support;
    double worst = 0.0;
    int checked = 0;
    for (size_t k = 0; k < pa->n; k++) {
        if (pa->kind[k] != SPH2D_BOUNDARY)
            continue;
        /* every wall particle gets a density from its pressure and a sound speed */
        double rho_w, c_w;
        assert_int_equal(s->eos_d->density(est, &TU_EOS_BLOCK(1, &pa->p[k]), &rho_w), SPH2D_OK);
        assert_true(pa->rho[k] == rho_w);
        assert_int_equal(s->eos_d->pressure(est, &TU_EOS_BLOCK(1, &rho_w), &(double){0}, &c_w), SPH2D_OK);
        assert_true(pa->c[k] == c_w);
        double x = pa->x[k], y = pa->y[k];
        if (y < 0.5 * dx && y > dx - sup && x >= dx + sup && x <= W - dx - sup) { /* floor particles under full fluid */
            double want = rho0 * geff * (H - y), d = fabs(pa->p[k] - want);
            worst = d > worst ? d : worst;
            if (d > tol)
                fail_msg("a = %g: wall particle at (%g, %g): p_w = %.6g Pa, want %.6g", a_up, x,
                         y, pa->p[k], want);
            checked++;
        } else if (y < dx - sup || pa->id[k] == (int32_t)lone) {
            /* the third layer (3 dx below the fluid) and the lone particle see no fluid */
            if (pa->p[k] != 0.0)
                fail_msg("wall particle at (%g, %g) without fluid: p_w = %g", x, y, pa->p[k]);
            assert_true(pa->rho[k] == rho0); /* Tait, P0 = 0: rho(0) = rho0 */
        }
    }
    print_message("adami lattice, a_w = %g m/s2: %d covered wall particles, max |p_w - p_exact| = "
                  "%.3g Pa (%.2g%% of rho0 |g - a_w| H)\n",
                  a_up, checked, worst, 100 * worst / (rho0 * geff * H));
    assert_true(checked >= 2 * 30);
    st_finish(s, &c, r);
}

static void test_adami_static_lattice(void **st)
{
    (void)st;
    lattice_check(0.0);
}

static void test_adami_accelerating_floor(void **st)
{
    (void)st;
    lattice_check(4.0);
}

/* The wall normals of a tank_build tank (wall faces half a spacing inside the first layer of
 * wall particles: y = dx/2, x = dx/2, x = W - dx/2): straight to the nearest face, to the
 * corner point for a corner particle. */
static void tank_normals(sph2d_case *c, double dx, double W)
{
    assert_int_equal(sph2d_case_alloc_normals(c), SPH2D_OK);
    const double lo = 0.5 * dx, hi = W - 0.5 * dx;
    for (size_t k = 0; k < c->n; k++) {
        if (c->kind[k] != SPH2D_BOUNDARY)
            continue;
        c->nx[k] = c->x[k] < lo ? lo - c->x[k] : c->x[k] > hi ? hi - c->x[k] : 0.0;
        c->ny[k] = c->y[k] < lo ? lo - c->y[k] : 0.0;
    }
}

/* The resting tank of test_physics.c (5,000 particles, 0.25 m deep, 3 wall layers) under
 * boundary_model = adami: after 1 s at rest and hydrostatic at the bottom, probed the same
 * way (the fluid's floor, half a spacing above the first wall layer, is where the Adami wall
 * puts the wall face). */
static void resting_tank(int model, const char *name, double p_tol)
{
    sph2d_case c;
    st_tank tk = st_resting_tank(&c, model);
    if (model == SPH2D_BOUNDARY_MODEL_MDBC)
        tank_normals(&c, tk.dx, tk.W);
    const double g = tk.g, H = tk.H, dx = tk.dx, W = tk.W;
    sph2d_registry *r = NULL;
    double vmax, pb, vref = sqrt(g * H), pexp = tk.p_bottom;
    sph2d_sim *s = st_rest(&c, &r, &vmax, &pb);
    /* the lowest fluid row: how far it sits above the first wall layer (dx at the start) */
    const sph2d_particles *pa = &s->pa;
    double ymin = INFINITY, ysum = 0.0;
    int nrow = 0;
    for (size_t k = 0; k < pa->n; k++)
        if (pa->kind[k] == SPH2D_FLUID && pa->y[k] < 1.5 * dx && pa->x[k] > 0.2 && pa->x[k] < W - 0.2) {
            ymin = fmin(ymin, pa->y[k]);
            ysum += pa->y[k];
            nrow++;
        }
    print_message("hydrostatic (%s): %lld steps, max|v| = %.4g m/s (%.2f%% of sqrt(gH)), bottom p "
                  "= %.1f Pa (%.2f%% off rho0 g H); lowest fluid row at %.3f dx (min %.3f dx)\n",
                  name, (long long)sph2d_sim_steps(s), vmax, 100 * vmax / vref, pb,
                  100 * (pb - pexp) / pexp, ysum / nrow / dx, ymin / dx);
    assert_true(vmax < 0.02 * vref);
    /* Measured before the probes were bounded by their neighbours' pressures: +3.0% for
     * adami (2526 Pa at t = 1 s, oscillating by +-1.5% with a period of about 0.2 s), against
     * +2.1% for the dynamic boundary; the offset is the fluid's own discrete balance (the
     * kernel-gradient normalisation on the lattice, 0.992 for Wendland at h = 1.414 dx, and the
     * truncated kernel at the free surface), not the wall's: the lattice tests reproduce the
     * field to 0.05% (adami) and 1e-12 (mdbc).  The probe, half a spacing below the lowest
     * row, now reads at most that row's pressure, rho0 g dx / 2 (2%) below the extrapolated
     * value: +0.9% (adami), +1.2% (mdbc), 0.04% (dynamic) on 2026-12-14.  The bound stays 3.5%. */
    assert_true(fabs(pb - pexp) < p_tol * pexp);
    assert_true(ymin > 0.9 * dx); /* no penetration: the fluid stays off the wall */
    st_finish(s, &c, r);
}

static void test_hydrostatic_tank_adami(void **st)
{
    (void)st;
    resting_tank(SPH2D_BOUNDARY_MODEL_ADAMI, "adami", 0.035);
}

/* The same tank with mDBC walls: the same bounds. */
static void test_hydrostatic_tank_mdbc(void **st)
{
    (void)st;
    resting_tank(SPH2D_BOUNDARY_MODEL_MDBC, "mdbc", 0.035);
}

/* mDBC on a static lattice: fluid holding a density linear in x and y (the hydrostatic one
 * plus a horizontal gradient) is extrapolated exactly to every wall particle whose ghost node
 * lies in the water, though the fluid around a ghost is one-sided (a least-squares fit of
 * linear data is exact: first-order consistency, at floor, walls and corners alike), and a
 * wall particle far from the water gets rho0. */
static void test_mdbc_static_lattice(void **st)
{
    (void)st;
    const double dx = 0.01, W = 0.4, rho0 = 1000.0;
    tank_spec t = {dx, 1.414, W, 0.4, W - dx, 0.19, 20.0, rho0, 9.81, 3, "wendland", 0.02};
    sph2d_case c;
    assert_int_equal(tank_build(&c, &t), 0);
    tank_normals(&c, dx, W);
    c.params.boundary_model = SPH2D_BOUNDARY_MODEL_MDBC;
    sph2d_registry *r = NULL;
    sph2d_sim *s = st_start(&c, &r);
    sph2d_particles *pa = &s->pa;
    const double gx = 0.3, gy = -0.9; /* kg m^-3 per m: rho = rho0 + 10 + gx x + gy y */
    for (size_t k = 0; k < pa->n; k++)
        pa->rho[k] = pa->kind[k] == SPH2D_FLUID ? rho0 + 10.0 + gx * pa->x[k] + gy * pa->y[k] : -1.0;
    sph2d_grid_build(&s->grid, pa->n, pa->x, pa->y);
    sph2d_error err = {0};
    assert_int_equal(sph2d_boundary_mdbc(s, &err), SPH2D_OK);
    const double sup = s->kt.support;
    double worst = 0.0;
    int checked = 0, dry = 0;
    for (size_t k = 0; k < pa->n; k++) {
        if (pa->kind[k] != SPH2D_BOUNDARY)
            continue;
        double xg = pa->x[k] + 2.0 * pa->nx[k], yg = pa->y[k] + 2.0 * pa->ny[k];
        if (xg > 0.5 * dx && xg < W - 0.5 * dx && yg > 0.5 * dx && yg < 0.19) {
            double want = rho0 + 10.0 + gx * pa->x[k] + gy * pa->y[k];
            worst = fmax(worst, fabs(pa->rho[k] - want));
            checked++;
        } else if (yg > 0.19 + sup) {
            assert_true(pa->rho[k] == rho0); /* no fluid near the ghost */
            dry++;
        }
        /* p and c from the EOS of that density */
        double pw, cw;
        assert_int_equal(s->eos_d->pressure(sph2d_instance_state(s->eos), &TU_EOS_BLOCK(1, &pa->rho[k]), &pw, &cw), 0);
        assert_true(pa->p[k] == pw && pa->c[k] == cw);
    }
    print_message("mdbc lattice: %d wall particles checked, worst |rho - exact| = %.3g kg/m^3; %d dry\n",
                  checked, worst, dry);
    assert_true(checked > 20 && dry > 20);
    assert_true(worst < 1e-9 * rho0);
    st_finish(s, &c, r);
}

/* A small dam break with adami walls (3 layers), one of them moving (the left wall, behind
 * the water column, pushed in and turning slightly: the imposed acceleration enters eq. 27),
 * with 1 and with 2 threads:
 * bitwise the same state after 150 steps, for both integrators. */
static const tank_spec dam_spec = {0.02, 1.414, 1.6, 0.8, 0.4, 0.6, 40.0, 1000.0, 9.81, 3,
                                   "wendland", 0.02};

static int dam_model = SPH2D_BOUNDARY_MODEL_ADAMI; /* the wall model of run_dam_break */

static void run_dam_break(int threads, double *out, size_t n, int integrator)
{
    sph2d_case c;
    assert_int_equal(tank_build(&c, &dam_spec), 0);
    if (dam_model == SPH2D_BOUNDARY_MODEL_MDBC)
        tank_normals(&c, dam_spec.dx, dam_spec.tank_w);
    assert_int_equal(c.n, n);
    c.params.delta_sph = 0.1;
    c.params.delta_sph_variant = SPH2D_DELTA_FOURTAKAS;
    c.params.integrator = integrator;
    c.params.shepard_every = integrator == SPH2D_INTEGRATOR_VERLET ? 30 : 0;
    c.params.reorder_every = 7;
    c.params.hydrostatic_init = 1;
    c.params.hydrostatic_surface_y = 0.61;
    c.params.boundary_model = dam_model;
    const double ts[] = {0.0, 0.05, 1.0}, vx[] = {0.0, 0.5, 0.5}, z[] = {0.0, 0.0, 0.0};
    const double om[] = {0.0, -0.02, 0.0};
    set_motion(&c, 3, ts, vx, z, om, 0.0, 0.0);
    for (size_t k = 0; k < c.n; k++) /* only the left wall moves */
        if (c.kind[k] == SPH2D_BOUNDARY && !(c.x[k] < 1e-9 && c.y[k] > 0.01))
            c.body[k] = -1;
    st_run_state(&c, threads, 150, n, out);
}

/* ... and the walls carry pressure: above rho0 g times 0.3 m somewhere. */
static void check_wall_pressure(const double *state, size_t n)
{
    double pwmax = 0;
    for (size_t k = 0; k < n; k++)
        pwmax = fmax(pwmax, state[5 * n + k]); /* pressures: the walls' too */
    assert_true(pwmax > 1000.0 * 9.81 * 0.3);
}

/* wall_viscosity: water gliding at 1 m/s along the floor of a tank, without gravity and at
 * rest density (no pressure anywhere).  With the walls' artificial viscosity on (the
 * SPHYSICS default) the floor brakes the row above it; with it off (free-slip walls) no
 * fluid particle feels any force, and no wall particle a reaction, while the viscosity
 * between fluid particles still acts (one particle sent downwards is braked by its
 * neighbours). */
static void glide(int wall_viscosity, double *brake, double *max_other, double *interior)
{
    const double dx = 0.01, W = 0.4;
    tank_spec t = {dx, 1.414, W, 0.2, W - dx, 0.1, 20.0, 1000.0, 0.0, 3, "wendland", 0.05};
    sph2d_case c;
    assert_int_equal(tank_build(&c, &t), 0);
    c.params.gravity_y = 0.0;
    c.params.wall_viscosity = wall_viscosity;
    size_t probe = c.n; /* an interior particle near the middle of the block */
    for (size_t k = 0; k < c.n; k++)
        if (c.kind[k] == SPH2D_FLUID) {
            c.vx[k] = 1.0;
            if (probe == c.n && fabs(c.x[k] - 0.2) < 0.5 * dx && fabs(c.y[k] - 0.05) < 0.5 * dx)
                probe = k;
        }
    assert_true(probe < c.n);
    c.vx[probe] = 0.0;
    c.vy[probe] = -1.0;
    sph2d_registry *r = NULL;
    sph2d_sim *s = st_start(&c, &r);
    sph2d_error err = {0};
    assert_int_equal(sph2d_forces_compute(s, &err), SPH2D_OK);
    const sph2d_particles *pa = &s->pa;
    *brake = 0.0, *max_other = 0.0, *interior = NAN;
    for (size_t k = 0; k < pa->n; k++) {
        double a = hypot(pa->ax[k], pa->ay[k]);
        int row = pa->kind[k] == SPH2D_FLUID && pa->y[k] < 1.5 * dx && pa->x[k] > 0.1 && pa->x[k] < 0.3;
        if (pa->id[k] == (int32_t)probe)
            *interior = pa->ay[k];
        else if (row)
            *brake = pa->ax[k] < *brake ? pa->ax[k] : *brake; /* the most negative */
        else if (hypot(pa->x[k] - 0.2, pa->y[k] - 0.05) > 3.0 * s->kt.support)
            *max_other = a > *max_other ? a : *max_other;
    }
    st_finish(s, &c, r);
}

static void test_wall_viscosity_free_slip(void **st)
{
    (void)st;
    double brake, other, interior;
    glide(1, &brake, &other, &interior);
    print_message("wall_viscosity 1: floor row braked at %.3g m/s2\n", brake);
    assert_true(brake < -1.0); /* friction along the floor */
    assert_true(interior > 0.0);
    glide(0, &brake, &other, &interior);
    print_message("wall_viscosity 0: floor row %.3g m/s2, elsewhere at most %.3g m/s2, the "
                  "particle sent down %.3g m/s2\n", brake, other, interior);
    assert_true(brake == 0.0 && other == 0.0); /* no force from a free-slip wall, none in return */
    assert_true(interior > 0.0);                /* the fluid's own viscosity still acts */
}

static void test_adami_thread_count_bitwise(void **st)
{
    (void)st;
    dam_model = SPH2D_BOUNDARY_MODEL_ADAMI;
    st_thread_count_bitwise(run_dam_break, st_count(&dam_spec), check_wall_pressure);
}

/* The same with mdbc walls, whose normals turn with the moving wall. */
static void test_mdbc_thread_count_bitwise(void **st)
{
    (void)st;
    dam_model = SPH2D_BOUNDARY_MODEL_MDBC;
    st_thread_count_bitwise(run_dam_break, st_count(&dam_spec), check_wall_pressure);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_motion_acceleration),
        cmocka_unit_test(test_adami_static_lattice),
        cmocka_unit_test(test_adami_accelerating_floor),
        cmocka_unit_test(test_adami_thread_count_bitwise),
        cmocka_unit_test(test_hydrostatic_tank_adami),
        cmocka_unit_test(test_mdbc_static_lattice),
        cmocka_unit_test(test_hydrostatic_tank_mdbc),
        cmocka_unit_test(test_mdbc_thread_count_bitwise),
        cmocka_unit_test(test_wall_viscosity_free_slip),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
