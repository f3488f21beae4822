/* Physics tests of the solver: a tank at rest, momentum and mass balance, thread independence. */
#include <math.h>
#include <omp.h>

#include "simtest.h"

/* A tank of water (5,000 particles, 2 m wide, 0.25 m deep) left alone for 1 s: it must stay
 * at rest and hold the hydrostatic pressure at the bottom.  Walls of three layers cover the
 * kernel support (2.83 dx), Wendland at h = 1.414 dx as DualSPHysics sets it; Verlet keeps
 * the cost at one force evaluation per step (the test also runs under the sanitizers). */
static void hydrostatic_tank(int delta_variant, const char *name)
{
    sph2d_case c;
    st_tank k = st_resting_tank(&c, SPH2D_BOUNDARY_MODEL_DYNAMIC);
    c.params.delta_sph_variant = delta_variant;
    sph2d_registry *r = NULL;
    double vmax, pb, vref = sqrt(k.g * k.H), pexp = k.p_bottom;
    sph2d_sim *s = st_rest(&c, &r, &vmax, &pb);
    assert_true(s->n_fluid >= 4900 && s->n_fluid <= 5100);
    print_message("hydrostatic (%s): %lld steps, max|v| = %.4g m/s (%.2f%% of sqrt(gH)), bottom p = "
                  "%.1f Pa (%.2f%% off rho0 g H)\n",
                  name, (long long)sph2d_sim_steps(s), vmax, 100 * vmax / vref, pb, 100 * (pb - pexp) / pexp);
    assert_true(vmax < 0.02 * vref);
    assert_true(fabs(pb - pexp) < 0.03 * pexp);
    st_finish(s, &c, r);
}

static void test_hydrostatic_tank(void **st)
{
    (void)st;
    hydrostatic_tank(SPH2D_DELTA_FOURTAKAS, "fourtakas");
}

/* ... and with the Antuono delta-SPH: it stays at rest as with Fourtakas's. */
static void test_hydrostatic_tank_antuono(void **st)
{
    (void)st;
    hydrostatic_tank(SPH2D_DELTA_ANTUONO, "antuono");
}

/* A still free patch (no walls, no gravity, v = 0) of 400 particles with density rho: one
 * force evaluation with delta-SPH `variant`.  Per particle of the case: drho/dt (the
 * delta-SPH term alone), rho, and when grx is given the renormalised gradient. */
enum { PATCH_N = 400 };

static void patch_delta(int variant, double (*rho)(double, double, size_t), double *drho,
                        double *rho_out, double *grx, double *gry)
{
    tank_spec t = {0.02, 1.414, 1.3, 0.6, 0.4, 0.4, 20.0, 1000.0, 0.0, 0, "wendland", 0.02};
    sph2d_case c;
    assert_int_equal(tank_build(&c, &t), 0);
    assert_int_equal(c.n, PATCH_N);
    for (size_t k = 0; k < c.n; k++)
        c.rho[k] = rho(c.x[k], c.y[k], k);
    c.params.delta_sph = 0.1;
    c.params.delta_sph_variant = variant;
    sph2d_registry *r = NULL;
    sph2d_sim *s = st_start(&c, &r);
    sph2d_error err = {0};
    assert_int_equal(sph2d_forces_compute(s, &err), SPH2D_OK);
    const sph2d_particles *pa = &s->pa;
    for (size_t k = 0; k < pa->n; k++) {
        drho[pa->id[k]] = pa->drho[k];
        rho_out[pa->id[k]] = pa->rho[k];
        if (grx) {
            grx[pa->id[k]] = s->grx[k];
            gry[pa->id[k]] = s->gry[k];
        }
    }
    st_finish(s, &c, r);
}

static double rho_linear(double x, double y, size_t k)
{
    (void)k;
    return 1000.0 * (1.0 + 0.01 * x / 0.4 + 0.02 * y / 0.4);
}

static double rho_noisy(double x, double y, size_t k)
{
    (void)x, (void)y;
    return 1000.0 * (1.0 + 1e-3 * sin(12.9898 * (double)k + 78.233)); /* a fixed pseudo-noise */
}

/* Antuono et al. (2010): the renormalised gradient is exact for a linear density field at
 * every particle, the patch's edges and corners included, so the diffusion vanishes there
 * (up to the eta^2 guard, 2% at one spacing) where Molteni & Colagrossi's does not; and it
 * still diffuses noise: sum_a (rho_a - mean) drho_a < 0. */
static void test_antuono_delta_sph(void **st)
{
    (void)st;
    const size_t N = PATCH_N;
    double dm[PATCH_N], da[PATCH_N], rho[PATCH_N], grx[PATCH_N], gry[PATCH_N];
    patch_delta(SPH2D_DELTA_MOLTENI, rho_linear, dm, rho, NULL, NULL);
    patch_delta(SPH2D_DELTA_ANTUONO, rho_linear, da, rho, grx, gry);
    const double gx = 1000.0 * 0.01 / 0.4, gy = 1000.0 * 0.02 / 0.4;
    double gerr = 0.0, mm = 0.0, ma = 0.0;
    for (size_t k = 0; k < N; k++) {
        gerr = fmax(gerr, hypot(grx[k] - gx, gry[k] - gy) / hypot(gx, gy));
        mm = fmax(mm, fabs(dm[k])), ma = fmax(ma, fabs(da[k]));
    }
    print_message("linear rho: renormalised gradient off by %.2g at most; max |drho/dt| Molteni "
                  "%.4g, Antuono %.4g kg m^-3 s^-1\n", gerr, mm, ma);
    assert_true(gerr < 1e-9);
    assert_true(mm > 1.0);      /* Molteni's diffuses the linear field at the edges */
    assert_true(ma < 0.03 * mm); /* Antuono's leaves it (the eta^2 guard's remainder) */

    patch_delta(SPH2D_DELTA_ANTUONO, rho_noisy, da, rho, NULL, NULL);
    double mean = 0.0, dot = 0.0, norm = 0.0;
    for (size_t k = 0; k < N; k++)
        mean += rho[k] / N;
    for (size_t k = 0; k < N; k++)
        dot += (rho[k] - mean) * da[k], norm += fabs((rho[k] - mean) * da[k]);
    print_message("noisy rho: sum (rho - mean) drho/dt = %.3g of %.3g\n", dot, norm);
    assert_true(dot < -0.5 * norm); /* mostly damping */
}

/* The exact hydrostatic start equals the seed's closed form for Tait. */
static void test_hydrostatic_start_closed_form(void **st)
{
    (void)st;
    const double H = 0.3, g = 9.81, c0 = 15.0, gamma = 7.0;
    tank_spec t = {0.01, 1.3, 0.3, 0.4, 0.29, H, c0, 1000.0, g, 1, "wendland", 0.02};
    sph2d_case c;
    assert_int_equal(tank_build(&c, &t), 0);
    c.params.hydrostatic_init = 1;
    c.params.hydrostatic_surface_y = 0.305;
    sph2d_registry *r = NULL;
    sph2d_sim *s = st_start(&c, &r);
    double *rho = malloc(c.n * sizeof *rho);
    sph2d_sim_get_state(s, NULL, NULL, NULL, NULL, rho, NULL, NULL);
    for (size_t k = 0; k < c.n; k++) {
        double z = c.y[k] - 0.305; /* height above the surface, < 0 below */
        double want = z < 0 ? 1000.0 * pow(1.0 - (gamma - 1.0) * g * z / (c0 * c0), 1.0 / (gamma - 1.0))
                            : 1000.0;
        if (fabs(rho[k] - want) > 1e-9 * want)
            fail_msg("particle %zu at y = %g: rho = %.15g, closed form %.15g", k, c.y[k], rho[k], want);
    }
    free(rho);
    st_finish(s, &c, r);
}

/* A column against the left wall of a wider tank (a dam break at t = 0): the boundary
 * particles within the kernel support of the water get the hydrostatic density of their
 * depth, the dry ones (the floor ahead of the column, the right wall) stay at rho0, whatever
 * their depth below the surface: a dynamic boundary particle keeps any excess density it
 * starts with, which would hold the arriving water off a dry wall. */
static void test_hydrostatic_start_dry_walls(void **st)
{
    (void)st;
    const double H = 0.2, g = 9.81, c0 = 15.0, gamma = 7.0, dx = 0.01, support = 2.0 * 1.3 * dx;
    tank_spec t = {dx, 1.3, 0.6, 0.3, 0.15, H, c0, 1000.0, g, 3, "wendland", 0.02};
    sph2d_case c;
    assert_int_equal(tank_build(&c, &t), 0);
    c.params.hydrostatic_init = 1;
    c.params.hydrostatic_surface_y = H + 0.5 * dx;
    sph2d_registry *r = NULL;
    sph2d_sim *s = st_start(&c, &r);
    double *rho = malloc(c.n * sizeof *rho);
    sph2d_sim_get_state(s, NULL, NULL, NULL, NULL, rho, NULL, NULL);
    size_t wet = 0, dry = 0;
    for (size_t k = 0; k < c.n; k++) {
        double z = c.y[k] - c.params.hydrostatic_surface_y;
        int loaded = z < 0 && c.kind[k] == SPH2D_FLUID;
        for (size_t f = 0; !loaded && z < 0 && f < c.n; f++)
            loaded = c.kind[f] == SPH2D_FLUID && hypot(c.x[f] - c.x[k], c.y[f] - c.y[k]) < support;
        if (c.kind[k] == SPH2D_BOUNDARY && z < 0)
            loaded ? wet++ : dry++;
        double want = loaded ? 1000.0 * pow(1.0 - (gamma - 1.0) * g * z / (c0 * c0), 1.0 / (gamma - 1.0))
                             : 1000.0;
        if (fabs(rho[k] - want) > 1e-9 * want)
            fail_msg("%s particle %zu at (%g, %g): rho = %.15g, expected %.15g (%s)",
                     c.kind[k] == SPH2D_FLUID ? "fluid" : "boundary", k, c.x[k], c.y[k], rho[k], want,
                     loaded ? "under water" : "dry");
    }
    /* both kinds of wall are there: under the column and ahead of it */
    assert_true(wet > 50 && dry > 100);
    free(rho);
    st_finish(s, &c, r);
}

/* A closed box of water without gravity, stirred: the pair forces are antisymmetric, so the
 * total force on fluid and walls vanishes at every step, the fluid's momentum change is
 * exactly the walls' reaction, and no mass is created or lost. */
static void test_closed_box_momentum_and_mass(void **st)
{
    (void)st;
    tank_spec t = {0.02, 1.3, 0.6, 0.6, 0.58, 0.58, 20.0, 1000.0, 0.0, 1, "cubic", 0.05};
    sph2d_case c;
    assert_int_equal(tank_build(&c, &t), 0);
    double mass0 = 0.0;
    for (size_t k = 0; k < c.n; k++) {
        if (c.kind[k] != SPH2D_FLUID)
            continue;
        /* a vortex about the box centre */
        c.vx[k] = -(c.y[k] - 0.3);
        c.vy[k] = c.x[k] - 0.3;
        mass0 += c.mass[k];
    }
    c.params.delta_sph = 0.1;
    sph2d_registry *r = NULL;
    sph2d_sim *s = st_start(&c, &r);
    sph2d_error err = {0};
    for (int step = 0; step < 200; step++) {
        assert_int_equal(sph2d_sim_step(s, &err), 0);
        /* the forces at the last evaluation: sum_a m_a a_a over all particles */
        const sph2d_particles *pa = &s->pa;
        double fx = 0, fy = 0, scale = 0;
        for (size_t k = 0; k < pa->n; k++) {
            fx += pa->mass[k] * pa->ax[k];
            fy += pa->mass[k] * pa->ay[k];
            scale += pa->mass[k] * hypot(pa->ax[k], pa->ay[k]);
        }
        if (!(hypot(fx, fy) <= 1e-10 * scale))
            fail_msg("step %d: net force %g of %g", step, hypot(fx, fy), scale);
    }
    sph2d_diagnostics d;
    assert_int_equal(sph2d_sim_diagnostics(s, &d, &err), 0);
    assert_true(d.mass == mass0); /* exactly */
    assert_true(d.ekin > 0.0);
    st_finish(s, &c, r);
}

/* A free patch of water (no walls, no gravity) with a shear flow: its total momentum is
 * conserved to round-off. */
static void test_free_patch_momentum(void **st)
{
    (void)st;
    tank_spec t = {0.02, 1.3, 0.6, 0.6, 0.4, 0.4, 20.0, 1000.0, 0.0, 0, "wendland", 0.05};
    sph2d_case c;
    assert_int_equal(tank_build(&c, &t), 0);
    double px0 = 0, py0 = 0, ref = 0;
    for (size_t k = 0; k < c.n; k++) {
        c.vx[k] = 0.3 + sin(7.0 * c.y[k]);
        c.vy[k] = -0.1 + 0.5 * cos(5.0 * c.x[k]);
        px0 += c.mass[k] * c.vx[k];
        py0 += c.mass[k] * c.vy[k];
        ref += c.mass[k] * hypot(c.vx[k], c.vy[k]);
    }
    c.params.delta_sph = 0.1;
    sph2d_registry *r = NULL;
    sph2d_sim *s = st_start(&c, &r);
    st_run_steps(s, 200);
    double *vx = malloc(c.n * sizeof *vx), *vy = malloc(c.n * sizeof *vy);
    sph2d_sim_get_state(s, NULL, NULL, vx, vy, NULL, NULL, NULL);
    double px = 0, py = 0;
    for (size_t k = 0; k < c.n; k++) {
        px += c.mass[k] * vx[k];
        py += c.mass[k] * vy[k];
    }
    double drift = hypot(px - px0, py - py0) / ref;
    print_message("free patch: momentum drift %.3g relative after 200 steps\n", drift);
    assert_true(drift < 1e-10);
    free(vx), free(vy);
    st_finish(s, &c, r);
}

/* Energy bookkeeping: a free patch of water (no walls, no gravity, no delta-SPH, whose
 * density diffusion has no work term) in a shear flow loses kinetic energy to the artificial
 * viscosity; the pressure's work goes to the internal energy (the sigma = 2 form conserves
 * kinetic plus internal energy between particles), the rest is the output's edis, so that
 * ekin + eint + edis holds while ekin falls. */
static void test_viscous_work_closes_the_energy(void **st)
{
    (void)st;
    tank_spec t = {0.02, 1.3, 0.6, 0.6, 0.4, 0.4, 20.0, 1000.0, 0.0, 0, "wendland", 0.05};
    sph2d_case c;
    assert_int_equal(tank_build(&c, &t), 0);
    for (size_t k = 0; k < c.n; k++) {
        c.vx[k] = 0.5 * sin(7.0 * c.y[k]);
        c.vy[k] = 0.5 * cos(5.0 * c.x[k]);
    }
    c.params.delta_sph = 0.0;
    c.params.energy_work = 1;
    sph2d_registry *r = NULL;
    sph2d_sim *s = st_start(&c, &r);
    sph2d_error err = {0};
    sph2d_diagnostics d0, d;
    assert_int_equal(sph2d_sim_diagnostics(s, &d0, &err), SPH2D_OK);
    st_run_steps(s, 400);
    assert_int_equal(sph2d_sim_diagnostics(s, &d, &err), SPH2D_OK);
    double e0 = d0.ekin + d0.eint + d0.edis, e = d.ekin + d.eint + d.edis;
    print_message("viscous work: ekin %.6g -> %.6g, eint %+.3g, edis %.6g, total drift %.3g\n", d0.ekin,
                  d.ekin, d.eint - d0.eint, d.edis, e - e0);
    assert_true(d0.edis == 0.0 && d.edis > 0.0 && d.econtact == 0.0);
    assert_true(d0.ekin - d.ekin > 0.005 * d0.ekin); /* the viscosity did act */
    assert_true(fabs(e - e0) < 1e-3 * (d0.ekin - d.ekin));
    st_finish(s, &c, r);
}

/* A start a weakly compressible run cannot take is refused (exit 2) naming the dataset,
 * index and value: a speed above c0 (a run that would step forever at t = 0), a density whose
 * sound speed is off c0 by more than 2, a mass far from rho0 dx^2, h far from dx. */
static void test_implausible_start_refused(void **st)
{
    (void)st;
    const tank_spec t = {0.02, 1.3, 0.6, 0.6, 0.4, 0.4, 20.0, 1000.0, 9.81, 1, "wendland", 0.02};
    const char *want[] = {"/particles/vx[7] = 1e+96", "/particles/rho[7] = 1300", "/particles/mass[7] = 4",
                          "/parameters/h, dx = 0.1, 0.02 m: h is 5 dx"};
    for (int q = 0; q < 4; q++) {
        sph2d_case c;
        assert_int_equal(tank_build(&c, &t), 0);
        c.params.hydrostatic_init = 0;
        if (q == 0)
            c.vx[7] = 1e96;
        else if (q == 1)
            c.rho[7] = 1300.0; /* Tait, gamma 7: c = c0 1.3^3 = 2.2 c0 */
        else if (q == 2)
            c.mass[7] = 10.0 * 1000.0 * 0.02 * 0.02;
        else
            c.params.h = 5.0 * 0.02;
        sph2d_registry *r = st_stock();
        sph2d_sim *s = NULL;
        sph2d_error err = {0};
        assert_int_equal(sph2d_sim_create(&c, r, &s, &err), SPH2D_ERR_INPUT);
        print_message("%s\n", err.message);
        assert_null(s);
        assert_non_null(strstr(err.message, want[q]));
        assert_int_equal(sph2d_exit_code(err.code), 2);
        sph2d_case_free(&c);
        sph2d_registry_free(r);
    }
}

/* A rheology that offers the per-particle stress extension (good_stress.so) is refused when the
 * simulation is made, naming the extension this host does not run yet (SPH2D_ERR_UNSUPPORTED). */
static void test_stress_rheology_refused(void **st)
{
    (void)st;
    const tank_spec t = {0.02, 1.3, 0.6, 0.6, 0.4, 0.4, 20.0, 1000.0, 9.81, 1, "wendland", 0.02};
    sph2d_case c;
    assert_int_equal(tank_build(&c, &t), 0);
    snprintf(c.rheology.id, sizeof c.rheology.id, "newtonian");
    sph2d_paramset_free(c.rheology.params); /* the tank's alpha is artificial's, not newtonian's */
    c.rheology.params = sph2d_paramset_create();
    c.rheology.file = strdup(tu_path("tests/plugins/good_stress.so"));
    sph2d_registry *r = st_stock();
    sph2d_sim *s = NULL;
    sph2d_error err = {0};
    assert_int_equal(sph2d_sim_create(&c, r, &s, &err), SPH2D_ERR_UNSUPPORTED);
    print_message("%s\n", err.message);
    assert_null(s);
    if (!strstr(err.message, "/plugins/rheology 'newtonian' offers sph2d.rheology.stress/1") ||
        !strstr(err.message, "which this host"))
        fail_msg("message: %s", err.message);
    sph2d_case_free(&c);
    sph2d_registry_free(r);
}

/* Parameters with which a run would never end are refused at set-up naming them: a Courant
 * number of 1e-300, a fixed step of 1e-300 s or 1e-12 s (below a millionth of the acoustic
 * step), steps beyond the budget (dt_fixed = 1e-9 s over 10 s, cfl = 0.001 over 1e4 s, c0 =
 * 1e300), and h = 1e-300 m (before the kernel sees it) or 1e-9 m in a 1.2 m domain. */
static void test_endless_run_refused(void **st)
{
    (void)st;
    const tank_spec t = {0.02, 1.3, 0.6, 0.6, 0.4, 0.4, 20.0, 1000.0, 9.81, 1, "wendland", 0.02};
    struct {
        const char *want[2];
    } cases[] = {
        {{"/parameters/cfl = 1e-300", "must be >= 0.001"}},
        {{"/parameters/dt_fixed = 1e-300 s: below 1e-06 of the acoustic step", "c0 = 20 m/s"}},
        {{"/parameters/dt_fixed = 1e-12 s: below", "cfl = 0.2, h = 0.026"}},
        {{"/parameters/dt_fixed = 1e-09 s: t_end = 10 s would take 1e+10 steps", "1e+09"}},
        {{"/parameters/cfl = 0.001, h = 0.026", "more than the 1e+09"}},
        {{"/parameters/cfl = 0.2", "c0 = 1e+300 m/s of /plugins/eos/rho0, c0, gamma, p0 = 1000, 1e+300, 7, 0 (tait)"}},
        {{"/parameters/h, dx = 1e-300, ", "h is 5e-299 dx; the smoothing length must be 0.5 to 4"}},
        {{"/parameters/h = 1e-09 m against the domain /parameters/domain_xmin, domain_xmax, domain_ymin, domain_ymax = ", "(1.2 x 1.2 m): h must be at most its larger side and the domain at most 1e+10 h^2"}},
    };
    for (size_t q = 0; q < sizeof cases / sizeof cases[0]; q++) {
        sph2d_case c;
        assert_int_equal(tank_build(&c, &t), 0);
        sph2d_params *p = &c.params;
        switch (q) {
        case 0: p->cfl = 1e-300; break;
        case 1: p->dt_fixed = 1e-300; break;
        case 2: p->dt_fixed = 1e-12; break;
        case 3: p->dt_fixed = 1e-9, p->t_end = 10.0; break;
        case 4: p->cfl = 0.001, p->t_end = 1e4; break;
        case 5: sph2d_paramset_set_double(c.eos.params, "c0", 1e300); break;
        case 6: p->h = 1e-300; break;
        default: p->h = p->dx = 1e-9; break;
        }
        st_refused_with(&c, cases[q].want, 2);
    }
}

/* An EOS whose parameters overflow (Tait with c0 = 1e300: B = rho0 c0^2 / 7 is infinite, p
 * = B 0 is NaN at rho0) is refused after the start (exit 2) naming its parameters, on walls
 * without fluid (whose NaN pressure would reach no force and stay to the end of the run) and
 * through a hydrostatic start, which the EOS cannot make: that is the case's fault (exit 2,
 * naming the surface height and the EOS), not an instability.  A surface outside the domain
 * is refused by the case check. */
static void test_eos_state_checked_at_start(void **st)
{
    (void)st;
    const tank_spec dry = {0.02, 1.3, 0.6, 0.6, 0.0, 0.0, 20.0, 1000.0, 9.81, 1, "wendland", 0.02};
    const tank_spec wet = {0.02, 1.3, 0.6, 0.6, 0.4, 0.4, 20.0, 1000.0, 9.81, 1, "wendland", 0.02};
    for (int q = 0; q < 3; q++) {
        sph2d_case c;
        assert_int_equal(tank_build(&c, q == 0 ? &dry : &wet), 0);
        c.params.dt_fixed = 1e-4;
        if (q < 2)
            sph2d_paramset_set_double(c.eos.params, "c0", 1e300);
        c.params.hydrostatic_init = q > 0;
        c.params.hydrostatic_surface_y = q == 2 ? 1e6 : 0.41;
        const char *w0[] = {"/plugins/eos/rho0, c0, gamma, p0 = 1000, 1e+300, 7, 0 (tait)", "nan Pa, c = 1e+300 m/s",
                            "at particle 0 (rho = 1000 kg/m3)"};
        const char *w1[] = {"/parameters/hydrostatic_surface_y = 0.41 m, gravity_y = -9.81 m s-2 "
                            "with /plugins/eos/rho0, c0, gamma, p0 = 1000, 1e+300, 7, 0 (tait)",
                            "the hydrostatic start failed (", "nan Pa has no density"};
        const char *w2[] = {"/parameters/hydrostatic_surface_y = 1000000: outside the domain"};
        st_refused_with(&c, q == 0 ? w0 : q == 1 ? w1 : w2, q == 2 ? 1 : 3);
    }
}

/* A non-finite pressure during the run (a wall's density set to 1e300 under the solver:
 * Tait's p overflows) stops the step as an instability (exit 3) naming the particle, the
 * step and the time; on walls without fluid nothing else would notice it. */
static void test_non_finite_pressure_stops_the_run(void **st)
{
    (void)st;
    const tank_spec dry = {0.02, 1.3, 0.6, 0.6, 0.0, 0.0, 20.0, 1000.0, 9.81, 1, "wendland", 0.02};
    sph2d_case c;
    assert_int_equal(tank_build(&c, &dry), 0);
    c.params.dt_fixed = 1e-4;
    sph2d_registry *r = NULL;
    sph2d_sim *s = st_start(&c, &r);
    st_run_steps(s, 2);
    s->pa.rho[5] = 1e300;
    sph2d_error err = {0};
    assert_int_equal(sph2d_sim_step(s, &err), SPH2D_ERR_UNSTABLE);
    print_message("%s\n", err.message);
    char want[96];
    snprintf(want, sizeof want, "at step 2, t = 0.0002 s: particle %d (boundary) has a non-finite",
             s->pa.id[5]);
    assert_non_null(strstr(err.message, want));
    assert_non_null(strstr(err.message, "/plugins/eos (tait): rho = 1e+300, p = inf"));
    assert_int_equal(sph2d_exit_code(err.code), 3);
    st_finish(s, &c, r);
}

/* A state whose time step collapses (a particle's speed changed to 1e96 under the solver,
 * as a corrupted file would have done before the start checks) stops the run (exit 3)
 * naming that particle, the step and the time, instead of stepping forever at t = 0. */
static void test_time_step_collapse_stops_the_run(void **st)
{
    (void)st;
    const tank_spec t = {0.02, 1.3, 0.6, 0.6, 0.4, 0.4, 20.0, 1000.0, 9.81, 1, "wendland", 0.02};
    sph2d_case c;
    assert_int_equal(tank_build(&c, &t), 0);
    sph2d_registry *r = NULL;
    sph2d_sim *s = st_start(&c, &r);
    st_run_steps(s, 3);
    size_t k = 0;
    while (s->pa.kind[k] != SPH2D_FLUID)
        k++;
    s->pa.vx[k] = 1e96;
    sph2d_error err = {0};
    assert_int_equal(sph2d_sim_step(s, &err), SPH2D_ERR_UNSTABLE);
    print_message("%s\n", err.message);
    char want[64];
    snprintf(want, sizeof want, "set by particle %d (fluid)", s->pa.id[k]);
    assert_non_null(strstr(err.message, "the time step collapsed"));
    assert_non_null(strstr(err.message, want));
    assert_non_null(strstr(err.message, "at step 3"));
    assert_int_equal(sph2d_exit_code(err.code), 3);
    st_finish(s, &c, r);
}

/* A small dam break (one wall layer), run for 200 steps. */
static const tank_spec dam_spec = {0.02, 1.414, 1.6, 0.8, 0.4, 0.6, 40.0, 1000.0, 9.81, 1,
                                   "wendland", 0.02};

static int dam_delta = SPH2D_DELTA_MOLTENI; /* the delta-SPH form of run_dam_break */

static void run_dam_break(int threads, double *out, size_t n, int integrator)
{
    sph2d_case c;
    assert_int_equal(tank_build(&c, &dam_spec), 0);
    assert_int_equal(c.n, n);
    c.params.delta_sph = 0.1;
    c.params.delta_sph_variant = dam_delta;
    c.params.integrator = integrator;
    c.params.shepard_every = integrator == SPH2D_INTEGRATOR_VERLET ? 30 : 0;
    c.params.reorder_every = 7;
    st_run_state(&c, threads, 200, n, out);
}

/* 1 and 2 threads: bitwise the same state after 200 steps. */
static void test_thread_count_bitwise(void **st)
{
    (void)st;
    st_thread_count_bitwise(run_dam_break, st_count(&dam_spec), NULL);
}

/* ... with the Antuono delta-SPH too: its gradient pass sums in a fixed order per particle. */
static void test_thread_count_bitwise_antuono(void **st)
{
    (void)st;
    dam_delta = SPH2D_DELTA_ANTUONO;
    st_thread_count_bitwise(run_dam_break, st_count(&dam_spec), NULL);
    dam_delta = SPH2D_DELTA_MOLTENI;
}

/* The pair loop is built for two instruction sets (pair_loop.h) whose SIMD sums group terms
 * differently: the baseline build and the one this CPU picks (the same one on a CPU without
 * AVX2) must give the same dam break after 200 steps to rounding (1e-9 of the scales; a
 * wrong neighbour or term shows at 1e-3 or more). */
static void test_pair_loop_builds_agree(void **st)
{
    (void)st;
    const size_t n = st_count(&dam_spec);
    for (int integ = 0; integ < 2; integ++) {
        double *ref = calloc(ST_STATE(n), sizeof *ref), *b = calloc(ST_STATE(n), sizeof *b);
        assert_int_equal(setenv("SPH2D_PAIR_LOOP", "base", 1), 0);
        run_dam_break(2, ref, n, integ);
        assert_int_equal(unsetenv("SPH2D_PAIR_LOOP"), 0);
        run_dam_break(2, b, n, integ);
        double dpos = 0, dvel = 0, drho = 0;
        for (size_t k = 0; k < n; k++) {
            dpos = fmax(dpos, fmax(fabs(ref[k] - b[k]), fabs(ref[n + k] - b[n + k])));
            dvel = fmax(dvel, fmax(fabs(ref[2 * n + k] - b[2 * n + k]),
                                   fabs(ref[3 * n + k] - b[3 * n + k])));
            drho = fmax(drho, fabs(ref[4 * n + k] - b[4 * n + k]));
        }
        printf("pair loop, default vs base build (%s): max |dx| %.2e m, |dv| %.2e m/s, "
               "|drho| %.2e kg/m3\n",
               integ ? "Verlet" : "symplectic", dpos, dvel, drho);
        assert_true(dpos < 1e-9 * 0.02);   /* of dx */
        assert_true(dvel < 1e-9 * 4.0);    /* of sqrt(g H) */
        assert_true(drho < 1e-9 * 1000.0); /* of rho0 */
        assert_true(fabs(ref[6 * n] - b[6 * n]) < 1e-9 * ref[6 * n]);
        free(ref), free(b);
    }
    omp_set_num_threads(2);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_hydrostatic_start_closed_form),
        cmocka_unit_test(test_hydrostatic_start_dry_walls),
        cmocka_unit_test(test_closed_box_momentum_and_mass),
        cmocka_unit_test(test_free_patch_momentum),
        cmocka_unit_test(test_viscous_work_closes_the_energy),
        cmocka_unit_test(test_implausible_start_refused),
        cmocka_unit_test(test_stress_rheology_refused),
        cmocka_unit_test(test_endless_run_refused),
        cmocka_unit_test(test_eos_state_checked_at_start),
        cmocka_unit_test(test_non_finite_pressure_stops_the_run),
        cmocka_unit_test(test_time_step_collapse_stops_the_run),
        cmocka_unit_test(test_thread_count_bitwise),
        cmocka_unit_test(test_thread_count_bitwise_antuono),
        cmocka_unit_test(test_pair_loop_builds_agree),
        cmocka_unit_test(test_hydrostatic_tank),
        cmocka_unit_test(test_hydrostatic_tank_antuono),
        cmocka_unit_test(test_antuono_delta_sph),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
