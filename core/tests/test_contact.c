/* Tests of solid-solid contact: the search (gap, normal) on flat and circular walls and
 * between bodies, the restitution law (normal impacts with r = 0 and 1, an oblique impact
 * with friction, the energy lost, a body at rest, sliding with friction, sliding on a
 * circular wall), the penalty
 * law's bounce against its own equation, and a law that fails or answers NaN. */
#include <math.h>

#include "bodies.h"
#include "contact.h"
#include "simtest.h"

#define DX 0.005
#define R_DISC 0.05
#define N_OUTLINE 128




/* A dry case: a floor of 3 rows of wall particles (face y = 0, from x = -xw to xw) when
 * `floor`, or a circular tank of radius Rt about (0, Rt) (face at Rt, 3 rings) when
 * Rt > 0; and n_discs discs of radius R_DISC (2 shells; outline of N_OUTLINE vertices, one
 * at the bottom), free, of mass M, centred on (cx[k], cy[k]).  Gravity -g, fixed step dt,
 * symplectic; the contact law `law` (a stock plugin id). */
static void dry_case(sph2d_case *c, int floor, double xw, double Rt, int n_discs, const double *cx,
                     const double *cy, double M, double g, double dt, const char *law)
{
    size_t nf = floor ? 3 * (size_t)(2 * xw / DX + 1) : 0, nt = 0, nd = 0;
    for (int l = 0; Rt > 0 && l < 3; l++)
        nt += (size_t)(2 * M_PI * (Rt + (l + 0.5) * DX) / DX);
    size_t per_disc = 0;
    for (int l = 0; l < 2; l++)
        per_disc += (size_t)(2 * M_PI * (R_DISC - (l + 0.5) * DX) / DX);
    nd = per_disc * (size_t)n_discs;
    assert_int_equal(sph2d_case_init(c), SPH2D_OK);
    assert_int_equal(sph2d_case_alloc_particles(c, nf + nt + nd), SPH2D_OK);
    size_t k = 0;
    for (int l = 0; floor && l < 3; l++)
        for (size_t i = 0; i < nf / 3; i++, k++)
            c->x[k] = -xw + (double)i * DX, c->y[k] = -(l + 0.5) * DX, c->body[k] = -1;
    for (int l = 0; Rt > 0 && l < 3; l++) {
        double rr = Rt + (l + 0.5) * DX;
        size_t m = (size_t)(2 * M_PI * rr / DX);
        for (size_t i = 0; i < m; i++, k++) {
            double a = 2 * M_PI * (double)i / (double)m;
            c->x[k] = rr * cos(a), c->y[k] = Rt + rr * sin(a), c->body[k] = -1;
        }
    }
    for (int d = 0; d < n_discs; d++) {
        for (int l = 0; l < 2; l++) {
            double rr = R_DISC - (l + 0.5) * DX;
            size_t m = (size_t)(2 * M_PI * rr / DX);
            for (size_t i = 0; i < m; i++, k++) {
                double a = 2 * M_PI * (double)i / (double)m;
                c->x[k] = cx[d] + rr * cos(a), c->y[k] = cy[d] + rr * sin(a), c->body[k] = d;
            }
        }
        size_t b = st_free_body(c, M, 0.5 * M * R_DISC * R_DISC, cx[d], cy[d]);
        c->bodies[b].n_outline = N_OUTLINE;
        c->bodies[b].ox = malloc(N_OUTLINE * sizeof(double));
        c->bodies[b].oy = malloc(N_OUTLINE * sizeof(double));
        for (int v = 0; v < N_OUTLINE; v++) {
            double a = -0.5 * M_PI + 2 * M_PI * v / N_OUTLINE;
            c->bodies[b].ox[v] = R_DISC * cos(a), c->bodies[b].oy[v] = R_DISC * sin(a);
        }
        char name[16];
        snprintf(name, sizeof name, "disc%d", d);
        c->bodies[b].name = strdup(name);
    }
    assert_int_equal(k, c->n);
    for (k = 0; k < c->n; k++) {
        c->kind[k] = SPH2D_BOUNDARY;
        c->rho[k] = 1000.0, c->mass[k] = 1000.0 * DX * DX;
    }
    sph2d_params *p = &c->params;
    p->h = 1.3 * DX;
    p->dx = DX;
    p->gravity_y = -g;
    p->domain_xmin = -0.5, p->domain_ymin = -0.1; /* small: the cells are swept every step */
    p->domain_xmax = 0.5, p->domain_ymax = 0.8;
    p->t_end = 10.0;
    p->output_interval = 1.0;
    p->dt_fixed = dt;
    st_stock_plugins(c, 20.0);
    snprintf(c->contact.id, sizeof c->contact.id, "%s", law);
}

/* The disc's gap to the floor (face y = 0): its lowest outline point is R below G as long
 * as it does not turn. */
static double floor_gap(const sph2d_sim *s) { return s->bodies[0].gy - R_DISC; }

static sph2d_sim *start(const sph2d_case *c, sph2d_registry **r)
{
    return st_start(c, r);
}

/* The search: a disc above the floor is reported with the gap to its face, the normal up
 * and the contact point below G; out of range (gap >= dx) it is not. */
static void test_detect_floor(void **st)
{
    (void)st;
    const double cx = 0.0012, cy[] = {R_DISC + 0.3 * DX};
    sph2d_case c;
    dry_case(&c, 1, 0.2, 0, 1, &cx, cy, 1.0, 9.81, 1e-4, "restitution");
    sph2d_registry *r = NULL;
    sph2d_sim *s = start(&c, &r);
    sph2d_error err = {0};
    assert_int_equal(sph2d_contacts_detect(s, &err), SPH2D_OK);
    assert_int_equal(s->ct.n, 1);
    const sph2d_contact_pair *p = &s->ct.pairs[0];
    /* the polygon's bottom vertex is at G - R; the nearest wall particle is within dx/2 in x,
     * so the gap is 0.3 dx up to the polygon's flatness (R (1 - cos(pi/N_OUTLINE)) = 0.015 mm) */
    assert_true(fabs(p->gap - 0.3 * DX) < 0.2 * DX);
    assert_true(p->ny > 0.95 && fabs(p->nx) < 0.3);
    assert_true(fabs(p->py - 0.0) < 0.4 * DX);
    assert_int_equal(p->a->body, 0);
    assert_int_equal(p->b->body, SPH2D_CONTACT_WALL);
    assert_true(p->a->movable && !p->b->movable && p->b->inv_mass == 0.0);
    assert_true(fabs(p->a->inv_mass - 1.0) < 1e-15);
    /* 2.0: every element opens with its size and version, and the sides carry material 0 */
    assert_int_equal(p->struct_size, sizeof(sph2d_contact_pair));
    assert_int_equal(p->a->struct_size, sizeof(sph2d_contact_side));
    assert_int_equal(p->b->abi_version, SPH2D_ABI_VERSION);
    assert_int_equal(p->a->material, 0);
    assert_int_equal(p->b->material, 0);
    s->bodies[0].gy += 1.2 * DX; /* gap 1.5 dx: out of range */
    assert_int_equal(sph2d_contacts_detect(s, &err), SPH2D_OK);
    assert_int_equal(s->ct.n, 0);
    st_finish(s, &c, r);
}

/* r = 0: the disc dropped on the floor stops there; it never ends a step inside the floor
 * and then stays at rest, within g dt^2, over 10^4 steps, where the contact's mean force
 * (the body samples' fy_contact, impulses over dt) carries its weight. */
static void test_normal_impact_inelastic(void **st)
{
    (void)st;
    const double cx = 0.0, cy[] = {R_DISC + 0.02}, dt = 1e-4, g = 9.81;
    sph2d_case c;
    dry_case(&c, 1, 0.2, 0, 1, &cx, cy, 1.0, g, dt, "restitution");
    c.bodies[0].vy = -1.0;
    sph2d_registry *r = NULL;
    sph2d_sim *s = start(&c, &r);
    sph2d_error err = {0};
    double worst = 0.0, impulse = 0.0;
    for (int k = 0; k < 10200; k++) {
        assert_int_equal(sph2d_sim_step(s, &err), SPH2D_OK);
        worst = fmin(worst, floor_gap(s));
        sph2d_body_sample smp;
        assert_int_equal(sph2d_sim_bodies(s, &smp, &err), SPH2D_OK);
        if (k >= 200)
            impulse += smp.fy_c * dt;
        assert_true(smp.contacts == 0.0 || smp.contacts == 1.0);
        if (k >= 200) { /* at rest: within g dt^2 of the face, speed within 2 g dt */
            assert_true(fabs(floor_gap(s)) < 2 * g * dt * dt);
            assert_true(fabs(s->bodies[0].vy) < 2.01 * g * dt);
        }
    }
    assert_true(worst > -1e-12);
    assert_true(fabs(s->bodies[0].gx) < 1e-12 && fabs(s->bodies[0].vx) < 1e-12);
    assert_true(fabs(impulse / (10000 * dt) - 1.0 * g) < 0.01 * g); /* M = 1 kg/m */
    /* the contact took the kinetic energy of the arrival, 1/2 M v^2 with v^2 = 1 + 2 g 0.02,
     * and at rest it puts back each step's sinking, M g (g dt^2/2), so it takes no more */
    sph2d_diagnostics d;
    assert_int_equal(sph2d_sim_diagnostics(s, &d, &err), SPH2D_OK);
    double arrival = 0.5 * (1.0 + 2.0 * g * 0.02);
    print_message("contact work %.6f J/m, arrival energy %.6f\n", d.econtact, arrival);
    assert_true(fabs(d.econtact - arrival) < 1e-3 * arrival);
    st_finish(s, &c, r);
}

/* r = 1 without gravity: the disc comes back with the speed it arrived with. */
static void test_normal_impact_elastic(void **st)
{
    (void)st;
    const double cx = 0.0, cy[] = {R_DISC + 0.01};
    sph2d_case c;
    dry_case(&c, 1, 0.2, 0, 1, &cx, cy, 1.0, 0.0, 1e-4, "restitution");
    sph2d_paramset_set_double(c.contact.params, "restitution", 1.0);
    c.bodies[0].vy = -1.0;
    sph2d_registry *r = NULL;
    sph2d_sim *s = start(&c, &r);
    st_run_steps(s, 200);
    assert_true(fabs(s->bodies[0].vy - 1.0) < 1e-12);
    assert_true(s->bodies[0].gy > cy[0] - 1e-3 && floor_gap(s) > 0.0);
    st_finish(s, &c, r);
}

/* r = 1 under gravity: a disc dropped from 20 mm above the floor bounces back to where it
 * started, bounce after bounce (about 8 in 1 s): the law reverses the velocity where the
 * disc met the floor, and the step is exact for the constant load between contacts, so
 * its energy g y + v^2/2 stays that of the drop to 1e-6.  (Reversed at the end of the
 * step, the disc gains about g |gap| at each bounce: 0.8% of the drop in 1 s.)  Put on the
 * floor at rest, it stays there. */
static void test_elastic_bounces(void **st)
{
    (void)st;
    const double g = 9.81, drop = 0.02;
    for (int rest = 0; rest < 2; rest++) {
        const double cx = 0.0, cy[] = {R_DISC + (rest ? 0.0 : drop)};
        sph2d_case c;
        dry_case(&c, 1, 0.2, 0, 1, &cx, cy, 1.0, g, 1e-4, "restitution");
        sph2d_paramset_set_double(c.contact.params, "restitution", 1.0);
        sph2d_registry *r = NULL;
        sph2d_sim *s = start(&c, &r);
        const sph2d_rbody *b = &s->bodies[0];
        const double e0 = g * floor_gap(s);
        double worst = 0.0, vmax = 0.0;
        for (int k = 0; k < 10000; k++) {
            st_run_steps(s, 1);
            double e = g * floor_gap(s) + 0.5 * (b->vx * b->vx + b->vy * b->vy);
            worst = fmax(worst, fabs(e - e0));
            vmax = fmax(vmax, fabs(b->vy));
            assert_true(floor_gap(s) >= -1e-12);
        }
        if (rest) {
            print_message("elastic, at rest: |vy| up to %.3g m/s in 1 s\n", vmax);
            assert_true(vmax <= 1.0001 * g * 1e-4);
        } else {
            print_message("elastic bounces: energy within %.3g of g drop over 1 s\n", worst / e0);
            assert_true(worst < 1e-6 * e0);
        }
        st_finish(s, &c, r);
    }
}

/* Oblique impacts at 45 and 30 degrees without gravity: at the step of the impact, with
 * friction f = 0.5 the tangential velocity is halved and the normal one removed (r = 0);
 * with f = 1 the kinetic energy lost is the fraction sin^2(theta) of it, theta the angle
 * between the velocity and the wall (the seed's eq. 20). */
static void test_oblique_impact(void **st)
{
    (void)st;
    const double cx = 0.0, cy[] = {R_DISC + 0.004};
    const double th[] = {M_PI / 4, M_PI / 6}, f[] = {0.5, 1.0};
    for (int q = 0; q < 2; q++) {
        sph2d_case c;
        dry_case(&c, 1, 0.3, 0, 1, &cx, cy, 1.0, 0.0, 1e-4, "restitution");
        sph2d_paramset_set_double(c.contact.params, "friction", f[q]);
        c.bodies[0].vx = cos(th[q]), c.bodies[0].vy = -sin(th[q]);
        sph2d_registry *r = NULL;
        sph2d_sim *s = start(&c, &r);
        const sph2d_rbody *b = &s->bodies[0];
        int steps = 0;
        for (; steps < 200 && b->n_contacts == 0; steps++)
            st_run_steps(s, 1);
        assert_true(steps > 10 && steps < 200); /* 1 mm of flight at 0.5-0.7 m/s */
        assert_true(fabs(b->vx - f[q] * cos(th[q])) < 1e-12);
        assert_true(fabs(b->vy) < 1e-12);
        if (f[q] == 1.0) {
            double lost = 1.0 - (b->vx * b->vx + b->vy * b->vy);
            assert_true(fabs(lost - sin(th[q]) * sin(th[q])) < 1e-12);
        }
        st_finish(s, &c, r);
    }
}

/* A disc sliding on the floor under gravity is in contact at every step (it sinks g dt^2/2
 * and is put back), so the friction factor f acts once a step: vx = v0 f^steps, the rate
 * -ln(f)/dt the cylinder case's theory uses. */
static void test_sliding_friction(void **st)
{
    (void)st;
    const double cx = 0.0, cy[] = {R_DISC}, f = 0.999;
    sph2d_case c;
    dry_case(&c, 1, 0.3, 0, 1, &cx, cy, 1.0, 9.81, 1e-4, "restitution");
    sph2d_paramset_set_double(c.contact.params, "friction", f);
    c.bodies[0].vx = 1.0;
    sph2d_registry *r = NULL;
    sph2d_sim *s = start(&c, &r);
    st_run_steps(s, 1000);
    print_message("sliding: vx %.12f, f^1000 %.12f\n", s->bodies[0].vx, pow(f, 1000));
    assert_true(fabs(s->bodies[0].vx - pow(f, 1000)) < 1e-9);
    assert_true(fabs(floor_gap(s)) < 1e-12 && s->bodies[0].vy == 0.0);
    st_finish(s, &c, r);
}

/* rotation = roll: a disc sliding on the floor at V0 without spin gets, at its first contact,
 * the sticking impulse J = -V0 / (1/M + R^2/I) = -M V0 / 3 (I = M R^2 / 2): it rolls on at
 * V0 (1 - 1/3) = 2/3 V0 with omega = -V/R, a third of its kinetic energy taken, as a disc
 * thrown onto a rough floor ends rolling; afterwards the contact point does not slip and
 * nothing changes (the outline's 128 vertices make the contact point wander by R (1 -
 * cos(pi/128)) as it turns). */
static void test_rolling(void **st)
{
    (void)st;
    const double cx = 0.0, cy[] = {R_DISC}, V0 = 1.0;
    sph2d_case c;
    dry_case(&c, 1, 0.3, 0, 1, &cx, cy, 1.0, 9.81, 1e-4, "restitution");
    sph2d_paramset_set_string(c.contact.params, "rotation", "roll");
    c.bodies[0].vx = V0;
    sph2d_registry *r = NULL;
    sph2d_sim *s = start(&c, &r);
    const sph2d_rbody *b = &s->bodies[0];
    const double I = 0.5 * R_DISC * R_DISC, e0 = 0.5 * V0 * V0;
    st_run_steps(s, 1);
    print_message("rolling: after the first contact vx %.12f (2/3), omega R %.12f\n", b->vx, b->omega * R_DISC);
    assert_true(fabs(b->vx - 2.0 / 3.0 * V0) < 1e-9 && fabs(b->omega * R_DISC + b->vx) < 1e-9);
    for (int k = 0; k < 20; k++) {
        st_run_steps(s, 50);
        double e = 0.5 * (b->vx * b->vx + b->vy * b->vy) + 0.5 * I * b->omega * b->omega;
        assert_true(e <= e0 * (2.0 / 3.0) * (1.0 + 1e-3));
    }
    print_message("rolling: after 1000 steps vx %.9f, slip %.3g m/s\n", b->vx, b->vx + b->omega * R_DISC);
    assert_true(fabs(b->vx - 2.0 / 3.0 * V0) < 1e-3 && fabs(b->vx + b->omega * R_DISC) < 1e-3);
    st_finish(s, &c, r);
}

/* A disc released against the side of a circular tank slides down and up the other side:
 * without friction (f = 1) it rises to the height it started from within 0.2% of the drop
 * (the projection removes only the O(dt) normal velocity that the curvature makes, and the
 * wall's normal turns smoothly: contact_detect.c), and it never ends a step inside the wall. */
static void test_circular_wall(void **st)
{
    (void)st;
    const double Rt = 0.3, L = Rt - R_DISC, a0 = -M_PI / 2 + 0.6;
    const double cx = L * cos(a0), cy[] = {Rt + L * sin(a0)};
    sph2d_case c;
    dry_case(&c, 0, 0, Rt, 1, &cx, cy, 1.0, 9.81, 1e-4, "restitution");
    sph2d_registry *r = NULL;
    sph2d_sim *s = start(&c, &r);
    sph2d_error err = {0};
    double ymax_left = -INFINITY, inside = 0.0;
    for (int k = 0; k < (int)(1.2 / 1e-4); k++) { /* ~1.2 s: down and up the other side (T/2 ~ 0.55 s) */
        assert_int_equal(sph2d_sim_step(s, &err), SPH2D_OK);
        const sph2d_rbody *b = &s->bodies[0];
        /* outside the wall: G no further than L from the tank's centre (the polygon's
         * corners reach R, its edges' middles R cos(pi/64): allow that) */
        inside = fmax(inside, hypot(b->gx, b->gy - Rt) - L - R_DISC * (1 - cos(M_PI / N_OUTLINE)));
        if (b->gx < 0)
            ymax_left = fmax(ymax_left, b->gy);
    }
    double drop = cy[0] - (Rt - L);
    print_message("circular wall: rose to %.6f m of %.6f (drop %.4f), worst overlap %.2e m\n",
                  ymax_left, cy[0], drop, inside);
    assert_true(fabs(ymax_left - cy[0]) < 0.002 * drop);
    assert_true(inside < 1e-9);
    st_finish(s, &c, r);
}

/* Two free discs meeting head on (r = 1, equal masses, no gravity) exchange their velocities:
 * the change is shared by the inverse masses, momentum is conserved. */
static void test_body_body(void **st)
{
    (void)st;
    const double cx[] = {-R_DISC - 0.003, R_DISC + 0.003}, cy[] = {0.5, 0.5};
    sph2d_case c;
    dry_case(&c, 1, 0.1, 0, 2, cx, cy, 1.0, 0.0, 1e-4, "restitution");
    sph2d_paramset_set_double(c.contact.params, "restitution", 1.0);
    c.bodies[0].vx = 1.0, c.bodies[1].vx = -1.0;
    sph2d_registry *r = NULL;
    sph2d_sim *s = start(&c, &r);
    st_run_steps(s, 100);
    assert_true(fabs(s->bodies[0].vx + 1.0) < 1e-12 && fabs(s->bodies[1].vx - 1.0) < 1e-12);
    assert_true(fabs(s->bodies[0].vx + s->bodies[1].vx) < 1e-15);
    assert_true(s->bodies[1].gx - s->bodies[0].gx > 2 * R_DISC);
    st_finish(s, &c, r);
}

/* The penalty law on a normal impact without gravity: the speed the disc leaves with is
 * that of its own equation, M x'' = -max(0, k x + c x') on the overlap x, integrated here
 * independently (RK4, 1e-7 s steps) - about exp(-pi zeta / sqrt(1 - zeta^2)) with
 * zeta = c / (2 sqrt(k M)), a little more since the dashpot never pulls. */
static double penalty_exit_speed(double M, double k, double cdamp, double v0)
{
    double x = 0.0, v = v0, h = 1e-7; /* x: overlap, v = dx/dt */
    do {
        double kx[4], kv[4], xs = x, vs = v;
        for (int q = 0; q < 4; q++) {
            double f = k * xs + cdamp * vs;
            kx[q] = vs, kv[q] = -(f > 0.0 ? f : 0.0) / M;
            double w = q < 2 ? 0.5 * h : h;
            xs = x + w * kx[q], vs = v + w * kv[q];
        }
        x += h / 6 * (kx[0] + 2 * kx[1] + 2 * kx[2] + kx[3]);
        v += h / 6 * (kv[0] + 2 * kv[1] + 2 * kv[2] + kv[3]);
    } while (x > 0.0);
    return -v;
}

static void test_penalty_bounce(void **st)
{
    (void)st;
    const double cx = 0.0, cy[] = {R_DISC + 0.002}, M = 1.0, k = 1e5, zeta = 0.1;
    const double cd = 2 * zeta * sqrt(k * M);
    sph2d_case c;
    dry_case(&c, 1, 0.2, 0, 1, &cx, cy, M, 0.0, 1e-5, "penalty");
    sph2d_paramset_set_double(c.contact.params, "stiffness", k);
    sph2d_paramset_set_double(c.contact.params, "damping", cd);
    c.bodies[0].vy = -1.0;
    sph2d_registry *r = NULL;
    sph2d_sim *s = start(&c, &r);
    st_run_steps(s, 2000); /* 2 mm of flight, then about 10 ms of contact */
    double e = penalty_exit_speed(M, k, cd, 1.0), e0 = exp(-M_PI * zeta / sqrt(1 - zeta * zeta));
    print_message("penalty: exit speed %.5f, its equation %.5f, exp(-pi zeta/...) %.5f\n",
                  s->bodies[0].vy, e, e0);
    assert_true(floor_gap(s) > 0.0);
    assert_true(fabs(s->bodies[0].vy - e) < 0.005 * e);
    /* the force's work on the disc (the output's econtact) is the kinetic energy it lost */
    sph2d_diagnostics d;
    sph2d_error err = {0};
    assert_int_equal(sph2d_sim_diagnostics(s, &d, &err), SPH2D_OK);
    double lost = 0.5 * M * (1.0 - s->bodies[0].vy * s->bodies[0].vy);
    print_message("penalty: contact work %.6f J/m, kinetic energy lost %.6f\n", d.econtact, lost);
    assert_true(fabs(d.econtact - lost) < 1e-3 * lost);
    assert_true(e > e0 && e < 1.0);
    st_finish(s, &c, r);
}

/* A law that fails, or answers NaN, stops the run (exit 3) naming the law, body and step. */
static void test_failing_law(void **st)
{
    (void)st;
    const char *answer[] = {"error", "nan"};
    for (int q = 0; q < 2; q++) {
        const double cx = 0.0, cy[] = {R_DISC + 0.002};
        sph2d_case c;
        dry_case(&c, 1, 0.2, 0, 1, &cx, cy, 1.0, 9.81, 1e-4, "broken");
        c.contact.file = strdup(tu_path("tests/plugins/contact_broken.so"));
        sph2d_paramset_set_string(c.contact.params, "answer", answer[q]);
        c.bodies[0].vy = -1.0;
        sph2d_registry *r = NULL;
        sph2d_sim *s = start(&c, &r);
        sph2d_error err = {0};
        int rc = SPH2D_OK;
        for (int k = 0; k < 100 && rc == SPH2D_OK; k++)
            rc = sph2d_sim_step(s, &err);
        print_message("%s\n", err.message);
        assert_int_equal(rc, SPH2D_ERR_UNSTABLE);
        assert_int_equal(sph2d_exit_code(err.code), 3);
        assert_non_null(strstr(err.message, "broken"));
        assert_non_null(strstr(err.message, "body 0 (disc0)"));
        assert_non_null(strstr(err.message, "at step"));
        st_finish(s, &c, r);
    }
}

/* A free body without an outline cannot take part in contact: refused at set-up (exit 2). */
static void test_free_body_needs_outline(void **st)
{
    (void)st;
    const double cx = 0.0, cy[] = {0.3};
    sph2d_case c;
    dry_case(&c, 1, 0.2, 0, 1, &cx, cy, 1.0, 9.81, 1e-4, "restitution");
    c.bodies[0].n_outline = 0;
    sph2d_registry *r = st_stock();
    sph2d_sim *s = NULL;
    sph2d_error err = {0};
    assert_int_equal(sph2d_sim_create(&c, r, &s, &err), SPH2D_ERR_INPUT);
    print_message("%s\n", err.message);
    assert_non_null(strstr(err.message, "needs an outline"));
    assert_non_null(strstr(err.message, "disc0"));
    sph2d_case_free(&c);
    sph2d_registry_free(r);
}

/* A contact law whose function table is smaller than ABI 2.0's is refused with the reason;
 * one whose mode is neither impulse nor force too. */
static void test_bad_contact_table_refused(void **st)
{
    (void)st;
    const char *fx[] = {"tests/plugins/contact_small.so", "tests/plugins/contact_badmode.so"};
    const char *why[] = {"contact 'small': functions struct_size", "mode 7 is neither"};
    for (int q = 0; q < 2; q++) {
        sph2d_registry *r = sph2d_registry_create();
        sph2d_error err = {0};
        assert_int_equal(sph2d_registry_load_file(r, tu_path(fx[q]), &err), SPH2D_ERR_PLUGIN);
        print_message("%s\n", err.message);
        assert_non_null(strstr(err.message, why[q]));
        sph2d_registry_free(r);
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_detect_floor),
        cmocka_unit_test(test_normal_impact_inelastic),
        cmocka_unit_test(test_normal_impact_elastic),
        cmocka_unit_test(test_elastic_bounces),
        cmocka_unit_test(test_oblique_impact),
        cmocka_unit_test(test_sliding_friction),
        cmocka_unit_test(test_rolling),
        cmocka_unit_test(test_circular_wall),
        cmocka_unit_test(test_body_body),
        cmocka_unit_test(test_penalty_bounce),
        cmocka_unit_test(test_failing_law),
        cmocka_unit_test(test_free_body_needs_outline),
        cmocka_unit_test(test_bad_contact_table_refused),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
