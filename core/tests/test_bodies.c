/* Tests of rigid bodies: free fall, imposed motion (linear and cubic series), a known
 * torque, fixed degrees of freedom, the momentum of fluid plus a free body, MLS probes that
 * move with a body, the outline's pressure force, and 1 vs 2 threads. */
#include <math.h>
#include <omp.h>

#include "bodies.h"
#include "simtest.h"

/* A case in open space (no walls): an optional block of fluid of nf x nf particles with its
 * lower-left one at (fx0, fy0), and a square body of nb x nb boundary particles centred on
 * (bx, by); spacing dx, gravity g (downwards), fixed step dt. */
static void open_case(sph2d_case *c, double dx, int nf, double fx0, double fy0, int nb, double bx,
                      double by, double g, double dt)
{
    size_t n = (size_t)(nf * nf + nb * nb);
    assert_int_equal(sph2d_case_init(c), SPH2D_OK);
    assert_int_equal(sph2d_case_alloc_particles(c, n), SPH2D_OK);
    size_t k = 0;
    for (int j = 0; j < nf; j++)
        for (int i = 0; i < nf; i++, k++) {
            c->x[k] = fx0 + i * dx, c->y[k] = fy0 + j * dx;
            c->kind[k] = SPH2D_FLUID;
        }
    for (int j = 0; j < nb; j++)
        for (int i = 0; i < nb; i++, k++) {
            c->x[k] = bx + (i - 0.5 * (nb - 1)) * dx, c->y[k] = by + (j - 0.5 * (nb - 1)) * dx;
            c->kind[k] = SPH2D_BOUNDARY;
            c->body[k] = 0;
        }
    for (k = 0; k < n; k++)
        c->rho[k] = 1000.0, c->mass[k] = 1000.0 * dx * dx;
    sph2d_params *p = &c->params;
    p->h = 1.3 * dx;
    p->dx = dx;
    p->gravity_y = -g;
    p->domain_xmin = p->domain_ymin = -10.0;
    p->domain_xmax = p->domain_ymax = 10.0;
    p->t_end = 1.0;
    p->output_interval = 0.1;
    p->dt_fixed = dt;
    st_stock_plugins(c, 20.0);
    sph2d_paramset_set_double(c->rheology.params, "alpha", 0.05);
}

/* The body's centre, and its particle k's distance from it (rigidity). */
static void body_centre(const sph2d_sim *s, double *gx, double *gy)
{
    *gx = s->bodies[0].gx, *gy = s->bodies[0].gy;
}

/* A free body far from any fluid falls as G(t) = G0 + V0 t + g t^2 / 2: both integrators
 * take a constant acceleration exactly, so only round-off remains; its particles stay
 * rigidly attached. */
static void test_free_fall(void **st)
{
    (void)st;
    for (int integ = 0; integ < 2; integ++) {
        sph2d_case c;
        const double dt = 1e-3, g = 9.81;
        open_case(&c, 0.01, 0, 0, 0, 4, 0.3, 0.7, g, dt);
        st_free_body(&c, 2.0, 0.01, 0.3, 0.7);
        c.bodies[0].vx = 0.4;
        c.params.integrator = integ;
        sph2d_registry *r = NULL;
        sph2d_sim *s = st_start(&c, &r);
        double d0 = hypot(s->pa.x[0] - s->pa.x[15], s->pa.y[0] - s->pa.y[15]);
        st_run_steps(s, 300);
        double t = sph2d_sim_time(s), gx, gy;
        body_centre(s, &gx, &gy);
        assert_true(fabs(t - 0.3) < 1e-12);
        assert_true(fabs(gx - (0.3 + 0.4 * t)) < 1e-12);
        assert_true(fabs(gy - (0.7 - 0.5 * g * t * t)) < 1e-12);
        assert_true(fabs(s->bodies[0].vy + g * t) < 1e-12);
        double d1 = hypot(s->pa.x[0] - s->pa.x[15], s->pa.y[0] - s->pa.y[15]);
        assert_true(fabs(d1 - d0) < 1e-12);
        st_finish(s, &c, r);
    }
}

/* A constant external torque T on a free body: omega = T t / I and theta = T t^2 / (2 I),
 * with the fixed translations (mask X | Y) keeping G where it was despite gravity. */
static void test_known_torque(void **st)
{
    (void)st;
    for (int integ = 0; integ < 2; integ++) {
        sph2d_case c;
        const double dt = 1e-3, T = 0.3, I = 0.02;
        open_case(&c, 0.01, 0, 0, 0, 5, 0.0, 0.0, 9.81, dt);
        st_free_body(&c, 1.0, I, 0.0, 0.0);
        c.bodies[0].torque_ext = T;
        c.bodies[0].fixed = SPH2D_DOF_X | SPH2D_DOF_Y;
        c.params.integrator = integ;
        sph2d_registry *r = NULL;
        sph2d_sim *s = st_start(&c, &r);
        size_t corner = 0; /* the first body particle: (-2 dx, -2 dx) from G */
        st_run_steps(s, 500);
        double t = sph2d_sim_time(s);
        const sph2d_rbody *b = &s->bodies[0];
        assert_true(fabs(b->omega - T * t / I) < 1e-10);
        assert_true(fabs(b->theta - 0.5 * T * t * t / I) < 1e-10);
        assert_true(b->gx == 0.0 && b->gy == 0.0);
        double th = 0.5 * T * t * t / I, u = -0.02, v = -0.02;
        for (size_t k = 0; k < s->pa.n; k++)
            if (s->pa.id[k] == (int32_t)corner) {
                assert_true(fabs(s->pa.x[k] - (cos(th) * u - sin(th) * v)) < 1e-10);
                assert_true(fabs(s->pa.y[k] - (sin(th) * u + cos(th) * v)) < 1e-10);
                /* its velocity is omega e_z x (x - G) */
                assert_true(fabs(s->pa.vx[k] + b->omega * s->pa.y[k]) < 1e-10);
            }
        st_finish(s, &c, r);
    }
}

/* An imposed velocity linear in time, vy = -1 + 4 t, given as a cubic series (a natural
 * spline reproduces a linear function exactly) and as a linear one: G follows
 * y0 - t + 2 t^2 exactly, and a series not covering the run is refused. */
static void test_imposed_series(void **st)
{
    (void)st;
    const double ts[] = {0.0, 0.1, 0.25, 0.4, 1.0}, vx[] = {0.5, 0.5, 0.5, 0.5, 0.5};
    double vy[5], om[5] = {0};
    for (int k = 0; k < 5; k++)
        vy[k] = -1.0 + 4.0 * ts[k];
    for (int interp = 0; interp < 2; interp++) {
        sph2d_case c;
        open_case(&c, 0.01, 0, 0, 0, 3, 0.0, 0.5, 9.81, 1e-3);
        st_impose(&c, 5, ts, vx, vy, om, 0.0, 0.5, interp, 0);
        sph2d_registry *r = NULL;
        sph2d_sim *s = st_start(&c, &r);
        st_run_steps(s, 333);
        double t = sph2d_sim_time(s);
        const sph2d_rbody *b = &s->bodies[0];
        assert_true(fabs(b->gy - (0.5 - t + 2.0 * t * t)) < 1e-12);
        assert_true(fabs(b->gx - 0.5 * t) < 1e-12);
        assert_true(fabs(b->vy - (-1.0 + 4.0 * t)) < 1e-12);
        assert_true(fabs(b->ay - 4.0) < 1e-9);
        st_finish(s, &c, r);
    }
    sph2d_case c;
    open_case(&c, 0.01, 0, 0, 0, 3, 0.0, 0.5, 9.81, 1e-3);
    st_impose(&c, 4, ts, vx, vy, om, 0.0, 0.5, SPH2D_INTERP_CUBIC, 0); /* ends at 0.4 s < t_end */
    sph2d_error err = {0};
    assert_int_equal(sph2d_case_check(&c, "mem", &err), SPH2D_ERR_INPUT);
    assert_non_null(strstr(err.message, "/bodies/0/t spans [0, 0.4] s: it must cover the run"));
    sph2d_case_free(&c);
}


/* A body's own fields too fast for a weakly compressible start are named with the values
 * the file holds (not its particles' velocities, which no file holds): a free body's vx =
 * 1e300 or omega = 1e6, an imposed one's series at t = 0; and a constant external load that
 * alone would bring the body's particles to the sound speed within the run (force_x =
 * 1e300 or torque = -1e300 ran to exit 0 with an infinite contact energy). */
static void test_body_speed_named(void **st)
{
    (void)st;
    for (int q = 0; q < 5; q++) {
        sph2d_case c;
        open_case(&c, 0.01, 0, 0, 0, 3, 0.0, 0.5, 9.81, 1e-3);
        if (q >= 3) {
            st_free_body(&c, 1.0, 0.01, 0.0, 0.5);
            if (q == 3)
                c.bodies[0].fx_ext = 1e300;
            else
                c.bodies[0].torque_ext = -1e300;
            const char *want[] = {q == 3 ? "/bodies/0/force_x, force_y, torque = 1e+300, 0, 0 (unnamed"
                                         : "/bodies/0/force_x, force_y, torque = 0, 0, -1e+300 (unnamed",
                                  "the load would bring its particles"};
            st_refused_with(&c, want, 2);
        } else if (q < 2) {
            st_free_body(&c, 1.0, 0.01, 0.0, 0.5);
            if (q == 0)
                c.bodies[0].vx = 1e300;
            else
                c.bodies[0].omega = 1e6;
            const char *want[] = {"/bodies/0/vx, vy, omega = ", q == 0 ? "= 1e+300, 0, 0 (unnamed)" : "= 0, 0, 1000000 (unnamed)"};
            st_refused_with(&c, want, 2);
        } else {
            const double t[] = {0.0, 2.0}, vx[] = {50.0, 50.0}, vy[] = {0.0, 0.0};
            st_impose(&c, 2, t, vx, vy, NULL, 0.0, 0.5, SPH2D_INTERP_LINEAR, 0);
            const char *want[] = {"/bodies/0/vx, vy, omega give vx = 50, vy = 0, omega = 0 at t = 0"};
            st_refused_with(&c, want, 1);
        }
    }
}

/* An imposed series whose times reach far beyond the run (its integral would lose the
 * body's position), or are spaced below the shortest step a run may take (a cubic spline
 * through them overflows), is refused naming the sample. */
static void test_series_times_bounded(void **st)
{
    (void)st;
    const double far[] = {-1e300, 1e300}, v2[] = {0.1, 0.3}, z2[] = {0.0, 0.0};
    const double close[] = {-1e-300, 0.0, 1e-300, 2.0}, v4[] = {0.0, 0.3, 0.0, 0.0},
                 z4[] = {0.0, 0.0, 0.0, 0.0};
    for (int q = 0; q < 2; q++) {
        sph2d_case c;
        open_case(&c, 0.01, 0, 0, 0, 3, 0.0, 0.5, 9.81, 1e-3);
        if (q == 0)
            st_impose(&c, 2, far, v2, z2, NULL, 0.0, 0.5, SPH2D_INTERP_LINEAR, 0);
        else
            st_impose(&c, 4, close, v4, z4, NULL, 0.0, 0.5, SPH2D_INTERP_CUBIC, 0);
        const char *want[] = {q == 0 ? "/bodies/0/t[0] = -1e+300: the series' times must lie within 1000000 s"
                                     : "/bodies/0/t[1] = 0: 1e-300 s after t[0] = -1e-300"};
        st_refused_with(&c, want, 1);
    }
}

/* An outline vertex raised by 1e6 m (whose samples, every dx/2 along it, would keep the
 * run at step 0) is refused naming the vertex; so are an outline of too many samples (a star
 * of 300 spikes 20 m long: 1.2e6 samples of dx/2) and a body probe far outside the domain. */
static void test_outline_bounded(void **st)
{
    (void)st;
    enum { SPIKES = 300 };
    double sx[SPIKES], sy[SPIKES];
    for (int i = 0; i < SPIKES; i++) {
        double a = 2.0 * M_PI * i / SPIKES, rr = i % 2 ? 0.05 : 20.0;
        sx[i] = rr * cos(a), sy[i] = rr * sin(a);
    }
    for (int q = 0; q < 3; q++) {
        sph2d_case c;
        open_case(&c, 0.01, 0, 0, 0, 3, 0.0, 0.5, 9.81, 1e-3);
        st_free_body(&c, 1.0, 0.01, 0.0, 0.5);
        sph2d_body *bd = &c.bodies[0];
        const double ox[4] = {-0.02, 0.02, 0.02, -0.02}, oy[4] = {-0.02, -0.02, 0.02, 0.02 + 1e6};
        bd->n_outline = 4;
        bd->ox = st_copy(ox, 4), bd->oy = st_copy(oy, 4);
        if (q == 1) {
            bd->oy[3] = 0.02;
            sph2d_probes *pr = &c.probes;
            pr->n_pressure = 1;
            pr->px = st_copy((const double[]){0.0}, 1), pr->py = st_copy((const double[]){1e6}, 1);
            pr->pbody = malloc(sizeof *pr->pbody);
            pr->pbody[0] = 0;
            pr->pname = calloc(1, sizeof *pr->pname);
            pr->pname[0] = strdup("p0");
        }
        if (q == 2) {
            free(bd->ox), free(bd->oy);
            bd->n_outline = SPIKES;
            bd->ox = st_copy(sx, SPIKES), bd->oy = st_copy(sy, SPIKES);
        }
        const char *want[] = {q == 0   ? "/bodies/0/outline_x[3] = -0.02, outline_y[3] = 1000000.02"
                              : q == 1 ? "/probes/pressure/x[0] = 0, y[0] = 1000000: on body 0"
                                       : "/bodies/0/outline_x, outline_y: 1197300 pressure samples"};
        st_refused_with(&c, want, 1);
    }
}

/* A free body in a patch of fluid, no gravity, the fluid thrown at it: the momentum of fluid
 * plus body, sum m v + M V, is conserved to round-off (the body's force is exactly the
 * opposite of what its particles exert on the fluid), in both integrators, and the body
 * was pushed. */
static void test_momentum_fluid_body(void **st)
{
    (void)st;
    for (int integ = 0; integ < 2; integ++) {
        sph2d_case c;
        const double dx = 0.01, M = 0.5;
        open_case(&c, dx, 20, 0.0, 0.0, 6, 0.24, 0.1, 0.0, 2e-4);
        c.params.dt_fixed = 0.0; /* the variable step, with the body's speed in it */
        c.params.integrator = integ;
        c.params.delta_sph = 0.1;
        for (size_t k = 0; k < c.n; k++)
            if (c.kind[k] == SPH2D_FLUID)
                c.vx[k] = 1.0 + 0.3 * sin(9.0 * c.y[k]), c.vy[k] = 0.2 * cos(7.0 * c.x[k]);
        st_free_body(&c, M, 0.002, 0.24, 0.1);
        c.bodies[0].vx = -0.5;
        sph2d_registry *r = NULL;
        sph2d_sim *s = st_start(&c, &r);
        double p0[2] = {0, 0}, ref = 0;
        sph2d_diagnostics d;
        sph2d_error err = {0};
        assert_int_equal(sph2d_sim_diagnostics(s, &d, &err), 0);
        p0[0] = d.px + M * s->bodies[0].vx, p0[1] = d.py + M * s->bodies[0].vy;
        for (size_t k = 0; k < c.n; k++)
            ref += c.mass[k] * hypot(c.vx[k], c.vy[k]) * (c.kind[k] == SPH2D_FLUID);
        ref += M * 0.5;
        st_run_steps(s, 300);
        assert_int_equal(sph2d_sim_diagnostics(s, &d, &err), 0);
        const sph2d_rbody *b = &s->bodies[0];
        double drift = hypot(d.px + M * b->vx - p0[0], d.py + M * b->vy - p0[1]) / ref;
        print_message("fluid + free body (integrator %d): momentum drift %.3g relative, body "
                      "V = (%.4f, %.4f), omega = %.4f\n", integ, drift, b->vx, b->vy, b->omega);
        assert_true(drift < 1e-12);
        assert_true(fabs(b->vx + 0.5) > 1e-3); /* the fluid did push it */
        st_finish(s, &c, r);
    }
}

/* A probe on a body, moved and turned by an imposed motion: over a fluid lattice holding
 * the linear pressure p = a + b x + c y, it reads it exactly where the body took it; for a
 * quadratic field its error falls at second order with the spacing. */
static double probe_error(double dx, int quadratic)
{
    sph2d_case c;
    const int nf = (int)lround(0.4 / dx);
    open_case(&c, dx, nf, 0.0, 0.0, 2, 0.05, 0.05, 0.0, 1e-3);
    const double ts[] = {0.0, 1.0}, vx[] = {0.1, 0.1}, vy[] = {0.08, 0.08}, om[] = {2.0, 2.0};
    st_impose(&c, 2, ts, vx, vy, om, 0.05, 0.05, SPH2D_INTERP_LINEAR, 0);
    c.probes.n_pressure = 1;
    c.probes.px = malloc(sizeof(double)), c.probes.py = malloc(sizeof(double));
    c.probes.pname = calloc(1, sizeof(char *));
    c.probes.pbody = malloc(sizeof(int32_t));
    c.probes.px[0] = 0.031, c.probes.py[0] = 0.017; /* body frame */
    c.probes.pname[0] = strdup("on body");
    c.probes.pbody[0] = 0;
    sph2d_registry *r = NULL;
    sph2d_sim *s = st_start(&c, &r);
    const double t = 0.6;
    sph2d_bodies_impose(s, t);
    sph2d_bodies_place(s);
    const sph2d_rbody *b = &s->bodies[0];
    double X, Y; /* where the probe is: G(t) + R(omega t) (u, v) */
    sph2d_body_to_world(b, 0.031, 0.017, &X, &Y);
    assert_true(fabs(b->gx - (0.05 + 0.1 * t)) < 1e-14 && fabs(b->theta - 2.0 * t) < 1e-14);
    sph2d_particles *pa = &s->pa;
    void *est = sph2d_instance_state(s->eos);
    for (size_t k = 0; k < pa->n; k++) {
        if (pa->kind[k] != SPH2D_FLUID)
            continue;
        double x = pa->x[k], y = pa->y[k];
        double p = 100.0 + 2000.0 * x - 500.0 * y + (quadratic ? 3e4 * (x - X) * (x - X) + 2e4 * (y - Y) * (y - Y) : 0.0);
        assert_int_equal(s->eos_d->density(est, &TU_EOS_BLOCK(1, &p), &pa->rho[k]), SPH2D_OK);
    }
    double got;
    sph2d_error err = {0};
    assert_int_equal(sph2d_sim_probes(s, &got, NULL, &err), SPH2D_OK);
    double exact = 100.0 + 2000.0 * X - 500.0 * Y;
    st_finish(s, &c, r);
    return fabs(got - exact);
}

static void test_probe_on_body(void **st)
{
    (void)st;
    double e = probe_error(0.01, 0);
    print_message("probe on a body, linear field: error %.3g Pa\n", e);
    assert_true(e < 1e-6);
    double e1 = probe_error(0.01, 1), e2 = probe_error(0.005, 1);
    print_message("quadratic field: error %.4g Pa at dx, %.4g at dx/2 (ratio %.2f)\n", e1, e2, e1 / e2);
    assert_true(e1 > 1e-3);
    assert_true(e1 / e2 > 3.0 && e1 / e2 < 5.5);
}

/* The outline's pressure force: a square body of side a in fluid holding the hydrostatic
 * field p = rho0 g (H - y) feels -integral p n dl = rho0 g a^2 upwards (Archimedes), no
 * horizontal force and no torque about its centre. */
static void test_outline_buoyancy(void **st)
{
    (void)st;
    const double dx = 0.005, a = 0.1, H = 0.5, g = 9.81;
    sph2d_case c;
    const int nf = (int)lround(0.6 / dx);
    open_case(&c, dx, nf, -0.3, 0.0, 2, 0.0, 0.25, g, 1e-4);
    st_free_body(&c, 1.0, 0.01, 0.0, 0.25);
    sph2d_body *bd = &c.bodies[0];
    const double hx = 0.5 * a, ox[4] = {-hx, hx, hx, -hx}, oy[4] = {-hx, -hx, hx, hx};
    bd->n_outline = 4;
    bd->ox = st_copy(ox, 4), bd->oy = st_copy(oy, 4);
    /* the fluid inside the outline is removed: turned into far-away boundary particles */
    for (size_t k = 0; k < c.n; k++)
        if (c.kind[k] == SPH2D_FLUID && fabs(c.x[k]) < hx && fabs(c.y[k] - 0.25) < hx)
            c.kind[k] = SPH2D_BOUNDARY, c.x[k] = 9.0, c.y[k] = 9.0;
    sph2d_registry *r = NULL;
    sph2d_sim *s = st_start(&c, &r);
    sph2d_particles *pa = &s->pa;
    void *est = sph2d_instance_state(s->eos);
    for (size_t k = 0; k < pa->n; k++)
        if (pa->kind[k] == SPH2D_FLUID) {
            double p = 1000.0 * g * (H - pa->y[k]);
            assert_int_equal(s->eos_d->density(est, &TU_EOS_BLOCK(1, &p), &pa->rho[k]), SPH2D_OK);
        }
    sph2d_body_sample out;
    sph2d_error err = {0};
    assert_int_equal(sph2d_sim_bodies(s, &out, &err), SPH2D_OK);
    double b = 1000.0 * g * a * a;
    print_message("outline buoyancy: fy_p = %.4f N/m against %.4f, fx_p = %.3g, torque_p = %.3g\n",
                  out.fy_p, b, out.fx_p, out.torque_p);
    assert_true(fabs(out.fy_p - b) < 1e-6 * b);
    assert_true(fabs(out.fx_p) < 1e-6 * b && fabs(out.torque_p) < 1e-6 * b * a);
    st_finish(s, &c, r);
}

/* The kernel's share beyond a line (the wetted share's reference): 1/2 through the centre,
 * 0 from the support on, and against an independent Cartesian sum of W dA over y > d. */
static void test_kernel_mass_beyond(void **st)
{
    (void)st;
    sph2d_case c;
    open_case(&c, 0.01, 0, 0, 0, 2, 0.0, 0.0, 0.0, 1e-4);
    st_free_body(&c, 1.0, 0.01, 0.0, 0.0);
    sph2d_registry *r = NULL;
    sph2d_sim *s = st_start(&c, &r);
    const sph2d_kernel_table *kt = &s->kt;
    const double R = kt->support, e = R / 300.0;
    assert_true(sph2d_kt_mass_beyond(kt, 0.0) == 0.5 && sph2d_kt_mass_beyond(kt, R) == 0.0);
    double prev = 0.5;
    for (int k = 1; k <= 4; k++) {
        double d = 0.2 * k * R, beyond = 0.0, all = 0.0;
        for (double y = -R + 0.5 * e; y < R; y += e)
            for (double x = -R + 0.5 * e; x < R; x += e) {
                double w = sph2d_kt_w(kt, sqrt(x * x + y * y));
                all += w;
                beyond += y > d ? w : 0.0;
            }
        double g = sph2d_kt_mass_beyond(kt, d);
        print_message("kernel share beyond %.1f R: %.6f (Cartesian sum %.6f)\n", 0.2 * k, g, beyond / all);
        assert_true(fabs(g - beyond / all) < 2e-3 * 0.5);
        assert_true(g < prev);
        prev = g;
    }
    st_finish(s, &c, r);
}

/* The outline's pressure force over a contact line: a plate 0.6 m long whose lower face
 * touches, over 0.2 m of its length only, a block of fluid at a uniform pressure p0 (no
 * gravity), the samples 2 h below the face.  Only the wetted 0.2 m carries p0, so
 * fy_p = 0.2 p0: counting every sample with fluid within reach as wetted would add up to a
 * reach (2 h) of p0 at each of the two contact lines (10 % here). */
static void test_outline_contact_line(void **st)
{
    (void)st;
    const double dx = 0.005, p0 = 5000.0, L = 0.2;
    sph2d_case c;
    const int nf = (int)lround(L / dx);
    open_case(&c, dx, nf, -L + 0.5 * dx, -L + 0.5 * dx, 2, 0.0, 0.025, 0.0, 1e-4);
    st_free_body(&c, 1.0, 0.01, 0.0, 0.025);
    sph2d_body *bd = &c.bodies[0];
    const double ox[4] = {-0.3, 0.3, 0.3, -0.3}, oy[4] = {-0.025, -0.025, 0.025, 0.025};
    bd->n_outline = 4;
    bd->ox = st_copy(ox, 4), bd->oy = st_copy(oy, 4);
    bd->outline_inset = 2.0 * c.params.h;
    sph2d_registry *r = NULL;
    sph2d_sim *s = st_start(&c, &r);
    sph2d_particles *pa = &s->pa;
    void *est = sph2d_instance_state(s->eos);
    for (size_t k = 0; k < pa->n; k++)
        if (pa->kind[k] == SPH2D_FLUID) { /* compressed to p0 on the lattice: its volume stays dx^2 */
            assert_int_equal(s->eos_d->density(est, &TU_EOS_BLOCK(1, &p0), &pa->rho[k]), SPH2D_OK);
            pa->mass[k] = pa->rho[k] * dx * dx;
        }
    sph2d_body_sample out;
    sph2d_error err = {0};
    assert_int_equal(sph2d_sim_bodies(s, &out, &err), SPH2D_OK);
    print_message("contact lines: fy_p = %.3f N/m against p0 L = %.3f (%.2g), fx_p = %.3g\n", out.fy_p,
                  p0 * L, out.fy_p / (p0 * L) - 1.0, out.fx_p);
    assert_true(fabs(out.fy_p - p0 * L) < 1e-3 * p0 * L);
    assert_true(fabs(out.fx_p) < 1e-9 * p0 * L);
    st_finish(s, &c, r);
}

/* A free body that falls out of the domain stops the run as an instability naming the body,
 * the step and the time. */
static void test_body_leaving_the_domain(void **st)
{
    (void)st;
    sph2d_case c;
    open_case(&c, 0.01, 0, 0, 0, 3, 0.0, 0.0, 9.81, 2e-3);
    c.params.domain_ymin = -0.5; /* reached after about 0.32 s */
    st_free_body(&c, 1.0, 0.01, 0.0, 0.0);
    c.bodies[0].name = strdup("dropped");
    sph2d_registry *r = NULL;
    sph2d_sim *s = st_start(&c, &r);
    sph2d_error err = {0};
    int rc = SPH2D_OK;
    for (int k = 0; k < 1000 && rc == SPH2D_OK; k++)
        rc = sph2d_sim_step(s, &err);
    assert_int_equal(rc, SPH2D_ERR_UNSTABLE);
    print_message("%s\n", err.message);
    assert_non_null(strstr(err.message, "body 0 (dropped) left the domain"));
    assert_non_null(strstr(err.message, "instability at step"));
    assert_true(sph2d_sim_time(s) > 0.3 && sph2d_sim_time(s) < 0.34);
    st_finish(s, &c, r);
}

/* A free body dropped into a small tank: 1 and 2 threads give the same state bitwise. */
static const tank_spec drop_spec = {0.02, 1.3, 1.0, 0.6, 0.98, 0.3, 30.0, 1000.0, 9.81, 2,
                                    "wendland", 0.02};

static void run_drop(int threads, double *out, size_t n, int integrator)
{
    sph2d_case c;
    assert_int_equal(tank_build(&c, &drop_spec), 0);
    /* the body: the fluid particles of a 5 x 5 block above the water become its particles */
    size_t used = 0;
    for (size_t k = 0; k < c.n && used < 25; k++)
        if (c.kind[k] == SPH2D_FLUID && c.y[k] > 0.2 && c.x[k] > 0.4 && c.x[k] < 0.5) {
            c.kind[k] = SPH2D_BOUNDARY, c.body[k] = 0, c.y[k] += 0.15;
            used++;
        }
    st_free_body(&c, 20.0, 0.05, 0.45, 0.42);
    c.bodies[0].vy = -1.0;
    c.params.integrator = integrator;
    c.params.reorder_every = 3;
    st_run_state(&c, threads, 150, n, out);
}

static void test_thread_count_bitwise_body(void **st)
{
    (void)st;
    st_thread_count_bitwise(run_drop, st_count(&drop_spec), NULL);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_free_fall),
        cmocka_unit_test(test_known_torque),
        cmocka_unit_test(test_imposed_series),
        cmocka_unit_test(test_body_speed_named),
        cmocka_unit_test(test_series_times_bounded),
        cmocka_unit_test(test_outline_bounded),
        cmocka_unit_test(test_momentum_fluid_body),
        cmocka_unit_test(test_probe_on_body),
        cmocka_unit_test(test_outline_buoyancy),
        cmocka_unit_test(test_kernel_mass_beyond),
        cmocka_unit_test(test_outline_contact_line),
        cmocka_unit_test(test_thread_count_bitwise_body),
        cmocka_unit_test(test_body_leaving_the_domain),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
