/* Conformance checks of a contact plugin (plugin.h, "contact"): a disc against a flat wall,
 * stepped as the host steps a free body and driven by respond() as the host calls it
 * (core/src/bodies/contact_detect.c, body_contact.c).  docs/plugin-verification.md. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "conform.h"

/* The dry cylinder_in_tank case (validation/sphval/cases/cylinder_in_tank.py): a disc of
 * 1 kg/m and 466 kg/m3 (radius sqrt(M / (pi rho)) = 26.1 mm), I = M R^2 / 2, 20 spacings
 * across (dx = 2.61 mm), the fixed step dt_dry = 1e-4 s, g = 9.81 m s-2; it meets the tank's
 * wall at 2.87 m/s. */
#define MASS 1.0
#define RADIUS 0.026135577768381255
#define INERTIA (0.5 * MASS * RADIUS * RADIUS)
#define DX (2.0 * RADIUS / 20.0)
#define DT 1e-4
#define GRAVITY 9.81
#define V_IMPACT 3.0
/* No penetration: the largest overlap below dx/2.  The host puts the wall's face dx/2 beyond its
 * particles and the disc's outer particles dx/2 inside its outline: an overlap of dx/2 brings
 * the two layers to half a spacing, where the fluid between them is squeezed out of a kernel
 * support; the cylinder case's penalty stiffness is chosen for the same bound. */
#define TOL_OVERLAP 0.5
/* No energy created: the kinetic energy may exceed its value before the impact by the
 * symplectic scheme's energy error over a contact it resolves, ~(omega dt)^2 / 8 of the energy
 * (omega^2 = k / M: 0.1% for the case's stiffness 1e6 N m-2 at dt 1e-4 s): 1%. */
#define TOL_ENERGY 0.01
/* A resting contact: after REST_TIME on the wall under gravity, the speed of the disc's
 * points below what one step of gravity gives (g dt: an impulse law acting after the step
 * leaves at most that), and G within a tenth of a spacing of where it was put (a penalty law
 * sinks M g / k = 1e-5 m = 0.004 dx at the case's stiffness). */
#define REST_TIME 0.2
#define TOL_REST_SPEED (GRAVITY * DT)
#define TOL_REST_DRIFT (0.1 * DX)

typedef struct disc {
    double x, y, th, vx, vy, om; /* G [m], angle [rad], velocity of G [m s-1], omega [rad s-1] */
    double fx, fy, tq;           /* the contact load of the last force evaluation */
} disc;

typedef struct cont {
    conform_ctx *c;
    const sph2d_contact_functions *law;
    void *st;
    double g;       /* gravity along y: 0 or -GRAVITY */
    double t;
    double min_gap; /* the smallest gap of the states the run went through */
    int failed;     /* a call failed: detail says how */
    char detail[CONFORM_DETAIL];
} cont;

/* ------------------------------------------------------------------ the host's side */

/* The contact of the disc with the wall y = 0 (its face), as contact_detect.c finds it: gap =
 * distance of the outline from the face (< 0 overlapping), the contact point the outline's
 * lowest point, n = e_y from the wall towards the body; pushed when gap < dx.  The sides as
 * side_of_body() fills them, into sides[0] (the disc) and sides[1] (the wall), at which the
 * pair points: the load without contact is gravity (no fluid here); both of material 0. */
static int find_contact(const cont *k, const disc *d, sph2d_contact_pair *p,
                        sph2d_contact_side sides[2])
{
    double gap = d->y - RADIUS;
    if (!(gap < DX))
        return 0;
    memset(p, 0, sizeof *p);
    *p = (sph2d_contact_pair){SPH2D_HEADER(sph2d_contact_pair), d->x, d->y - RADIUS, 0.0, 1.0, gap,
                              &sides[0], &sides[1]};
    sides[0] = (sph2d_contact_side){SPH2D_HEADER(sph2d_contact_side), 0, 1, 0, 0, d->x, d->y, d->vx,
                                    d->vy, d->om, 1.0 / MASS, 1.0 / INERTIA, 0.0, MASS * k->g, 0.0};
    sides[1] = (sph2d_contact_side){SPH2D_HEADER(sph2d_contact_side), SPH2D_CONTACT_WALL, 0, 0, 0,
                                    p->px, p->py, 0, 0, 0, 0, 0, 0, 0, 0};
    return 1;
}

/* The response prefilled as call_law() does: the pair's velocities, the rest zero. */
static void prefill(const sph2d_contact_pair *p, sph2d_contact_response *o)
{
    *o = (sph2d_contact_response){SPH2D_HEADER(sph2d_contact_response), 0, 0, p->a->vx, p->a->vy,
                                  p->a->omega, p->b->vx, p->b->vy, p->b->omega, 0, 0, 0, 0, 0, 0, 0};
}

/* respond() on a batch of n pairs at the given strides; checks the status and that every
 * response is finite, as call_law() does.  0, or 1 with k->detail. */
static int respond(cont *k, const void *pairs, size_t psize, void *out, size_t osize, size_t n,
                   uint32_t stage)
{
    sph2d_contact_batch batch = {SPH2D_HEADER(sph2d_contact_batch), n, psize, osize, pairs, k->t,
                                 DT, DX, 0.0, k->g, stage, 0};
    int rc = k->law->respond(k->st, &batch, out);
    if (rc != SPH2D_OK) {
        conform_call_failed(k->c, rc, "respond", k->detail);
        return k->failed = 1;
    }
    for (size_t i = 0; i < n; i++) {
        const sph2d_contact_response *o = sph2d_contact_response_at(&batch, out, i);
        const double v[] = {o->vx_a, o->vy_a, o->omega_a, o->vx_b, o->vy_b, o->omega_b,
                            o->sx_a, o->sy_a, o->sx_b, o->sy_b, o->fx, o->fy, o->torque};
        if (conform_first_nonfinite(13, v) < 13) {
            snprintf(k->detail, sizeof k->detail, "respond() returned a non-finite response at t "
                     "= %.9g s: v_a = (%g, %g), omega_a = %g, shift (%g, %g), F = (%g, %g), C = %g",
                     k->t, o->vx_a, o->vy_a, o->omega_a, o->sx_a, o->sy_a, o->fx, o->fy, o->torque);
            return k->failed = 1;
        }
    }
    return 0;
}

/* A force evaluation (stage 0 or 1): a FORCE law's load at the contact point, its moment
 * (p - G) x F plus the law's couple (body_contact.c, sph2d_contacts_force). */
static int evaluate(cont *k, disc *d, uint32_t stage)
{
    sph2d_contact_pair p;
    sph2d_contact_side sides[2];
    sph2d_contact_response o;
    d->fx = d->fy = d->tq = 0.0;
    if (k->law->mode != SPH2D_CONTACT_FORCE || !find_contact(k, d, &p, sides))
        return 0;
    k->min_gap = fmin(k->min_gap, p.gap);
    prefill(&p, &o);
    if (respond(k, &p, sizeof p, &o, sizeof o, 1, stage) != 0)
        return 1;
    if (o.active) {
        d->fx = o.fx, d->fy = o.fy;
        d->tq = (p.px - d->x) * o.fy - (p.py - d->y) * o.fx + o.torque;
    }
    return 0;
}

/* An IMPULSE law after the step: the body takes the velocities it returns (and with
 * SPH2D_CONTACT_SHIFTS the displacement), body_contact.c's sph2d_contacts_impulse. */
static int impulse(cont *k, disc *d)
{
    sph2d_contact_pair p;
    sph2d_contact_side sides[2];
    sph2d_contact_response o;
    if (k->law->mode != SPH2D_CONTACT_IMPULSE || !find_contact(k, d, &p, sides))
        return 0;
    prefill(&p, &o);
    if (respond(k, &p, sizeof p, &o, sizeof o, 1, 0) != 0)
        return 1;
    if (o.active) {
        d->vx = o.vx_a, d->vy = o.vy_a, d->om = o.omega_a;
        if (k->law->flags & SPH2D_CONTACT_SHIFTS)
            d->x += o.sx_a, d->y += o.sy_a;
    }
    return 0;
}

/* One step of the host's symplectic scheme for a free body (integrator.c, body_dynamics.c):
 *   a^n at x^n;  x^{n+1/2} = x^n + dt/2 v^n,  v^{n+1/2} = v^n + dt/2 a^n;  a^{n+1/2} there;
 *   v^{n+1} = v^n + dt a^{n+1/2},  x^{n+1} = x^{n+1/2} + dt/2 v^{n+1};
 * then an impulse law's corrections.  The smallest gap is noted after each. */
static int step(cont *k, disc *d)
{
    if (evaluate(k, d, 0) != 0)
        return 1;
    const double hdt = 0.5 * DT, vx = d->vx, vy = d->vy, om = d->om;
    d->x += hdt * d->vx, d->y += hdt * d->vy, d->th += hdt * d->om;
    d->vx += hdt * d->fx / MASS, d->vy += hdt * (d->fy / MASS + k->g), d->om += hdt * d->tq / INERTIA;
    if (evaluate(k, d, 1) != 0)
        return 1;
    d->vx = vx + DT * d->fx / MASS, d->vy = vy + DT * (d->fy / MASS + k->g);
    d->om = om + DT * d->tq / INERTIA;
    d->x += hdt * d->vx, d->y += hdt * d->vy, d->th += hdt * d->om;
    k->t += DT;
    if (impulse(k, d) != 0)
        return 1;
    k->min_gap = fmin(k->min_gap, d->y - RADIUS);
    return 0;
}

/* The kinetic energy M V^2/2 + I omega^2/2 [J m-1]. */
static double kinetic(const disc *d)
{
    return 0.5 * MASS * (d->vx * d->vx + d->vy * d->vy) + 0.5 * INERTIA * d->om * d->om;
}

/* An impact without gravity: the disc starts 2 dx from the wall at normal speed vn, tangential
 * speed vt and spin om, and runs until 20 ms after it would have reached the wall.  Its
 * largest kinetic energy after the start over the one at the start, minus 1, in *gain. */
static int impact(cont *k, double vn, double vt, double om, double *gain, disc *end)
{
    disc d = {0.0, RADIUS + 2.0 * DX, 0.0, vt, -vn, om, 0, 0, 0};
    const double e0 = kinetic(&d);
    const long n = (long)((2.0 * DX / vn + 0.02) / DT);
    k->g = 0.0, k->t = 0.0;
    double emax = e0;
    for (long s = 0; s < n; s++) {
        if (step(k, &d) != 0)
            return 1;
        emax = fmax(emax, kinetic(&d));
    }
    *gain = emax / e0 - 1.0;
    if (end)
        *end = d;
    return 0;
}

/* ------------------------------------------------------------------ checks */

static void row_failed_call(cont *k, const char *check, double tol)
{
    conform_row(k->c, check, NAN, tol, CONFORM_FAIL, k->detail);
}

/* No penetration: normal impacts at 0.5, 1.5 and 3 m/s (the case's impact speed, 2.87 m/s);
 * the value is the largest overlap -gap of any state the run went through, over dx. */
static void check_penetration(cont *k)
{
    conform_begin(k->c, "no_penetration");
    const double speeds[] = {0.5, 1.5, V_IMPACT};
    double worst = -INFINITY, at = 0.0, gain;
    for (int i = 0; i < 3; i++) {
        k->min_gap = INFINITY;
        if (impact(k, speeds[i], 0.0, 0.0, &gain, NULL) != 0) {
            row_failed_call(k, "no_penetration", TOL_OVERLAP);
            return;
        }
        if (-k->min_gap / DX > worst) /* < 0: it never touched the wall's face */
            worst = 0.0 - k->min_gap / DX, at = speeds[i];
    }
    snprintf(k->detail, sizeof k->detail, "largest overlap -gap = %.4g dx (dx = %.4g mm) at %g m/s, "
             "normal impacts at 0.5, 1.5, %g m/s of a %g kg/m disc, dt = %g s", worst, 1e3 * DX,
             at, V_IMPACT, MASS, DT);
    conform_row(k->c, "no_penetration", worst, TOL_OVERLAP, conform_le(worst, TOL_OVERLAP), k->detail);
}

/* No energy created (a passive contact only takes kinetic energy): normal impacts at the three
 * speeds, and grazing ones (v_n = 0.5, v_t = 2 m/s) without spin, with the spin of rolling and
 * with the opposite; the value is the largest kinetic energy after the start over the one at
 * the start, minus 1. */
static void check_energy(cont *k)
{
    conform_begin(k->c, "no_energy_created");
    const double vt = 2.0, w = vt / RADIUS;
    const double cases[][3] = {{0.5, 0, 0}, {1.5, 0, 0}, {V_IMPACT, 0, 0}, {0.5, vt, 0},
                               {0.5, vt, -w}, {0.5, vt, w}};
    double worst = -INFINITY, gain;
    int at = 0;
    for (int i = 0; i < 6; i++) {
        if (impact(k, cases[i][0], cases[i][1], cases[i][2], &gain, NULL) != 0) {
            row_failed_call(k, "no_energy_created", TOL_ENERGY);
            return;
        }
        if (gain > worst)
            worst = gain, at = i;
    }
    snprintf(k->detail, sizeof k->detail, "largest max_t E_kin / E_kin(0) - 1 = %.4g, at v_n = %g, "
             "v_t = %g m/s, omega = %g rad/s (normal impacts at 0.5, 1.5, %g m/s; grazing ones "
             "at v_t = %g m/s with omega 0, -v_t/R, v_t/R; no gravity)", worst, cases[at][0],
             cases[at][1], cases[at][2], V_IMPACT, vt);
    conform_row(k->c, "no_energy_created", worst, TOL_ENERGY, conform_le(worst, TOL_ENERGY), k->detail);
}

/* A resting contact: the disc put on the wall (gap 0) at rest under gravity for REST_TIME;
 * over its second half, the largest speed of its points |V| + R |omega| and the largest
 * distance of G from where it was put. */
static void check_rest(cont *k)
{
    conform_begin(k->c, "resting_contact");
    disc d = {0.0, RADIUS, 0.0, 0.0, 0.0, 0.0, 0, 0, 0};
    const long n = (long)(REST_TIME / DT);
    double speed = 0.0, drift = 0.0;
    k->g = -GRAVITY, k->t = 0.0, k->min_gap = INFINITY;
    for (long s = 0; s < n; s++) {
        if (step(k, &d) != 0) {
            row_failed_call(k, "resting_contact", 1.0);
            return;
        }
        if (s >= n / 2) {
            speed = fmax(speed, hypot(d.vx, d.vy) + RADIUS * fabs(d.om));
            drift = fmax(drift, hypot(d.x, d.y - RADIUS));
        }
    }
    /* one row, its value the larger of the two ratios to their bounds */
    double e = fmax(speed / TOL_REST_SPEED, drift / TOL_REST_DRIFT);
    snprintf(k->detail, sizeof k->detail, "after %g s at rest on the wall under gravity: speed up "
             "to %.4g m/s (bound g dt = %.4g), G moved up to %.4g mm (bound dx/10 = %.4g mm); the "
             "value is the larger ratio to its bound", REST_TIME, speed, TOL_REST_SPEED, 1e3 * drift,
             1e3 * TOL_REST_DRIFT);
    conform_row(k->c, "resting_contact", e, 1.0, conform_le(e, 1.0), k->detail);
}

static int bits_differ(double a, double b) { return memcmp(&a, &b, sizeof a) != 0; }

/* The number of response fields of o and q whose bits differ. */
static size_t responses_differ(const sph2d_contact_response *o, const sph2d_contact_response *q)
{
    const double a[] = {o->vx_a, o->vy_a, o->omega_a, o->vx_b, o->vy_b, o->omega_b, o->sx_a,
                        o->sy_a, o->sx_b, o->sy_b, o->fx, o->fy, o->torque};
    const double b[] = {q->vx_a, q->vy_a, q->omega_a, q->vx_b, q->vy_b, q->omega_b, q->sx_a,
                        q->sy_a, q->sx_b, q->sy_b, q->fx, q->fy, q->torque};
    size_t n = o->active != q->active;
    for (size_t i = 0; i < 13; i++)
        n += bits_differ(a[i], b[i]);
    return n;
}

/* A contact answered alone and as the middle of a batch of three whose arrays have a stride 32
 * bytes longer than the structs (a later minor version's, plugin.h: "use the accessors"); the
 * number of response values that differ (0 with k->failed set on a failed call). */
static size_t batch_independence(cont *k)
{
    enum { PAD = 32 };
    const size_t ps = sizeof(sph2d_contact_pair) + PAD, os = sizeof(sph2d_contact_response) + PAD;
    const double gaps[3] = {0.3 * DX, -0.05 * DX, -0.2 * DX}, vys[3] = {0.5, -1.0, -2.0};
    char *pairs = calloc(3, ps), *outs = calloc(3, os); /* allocated: no declared type */
    sph2d_contact_side sides[3][2];
    size_t diff = 0;
    if (pairs == NULL || outs == NULL) {
        snprintf(k->detail, sizeof k->detail, "out of memory for a batch of 3 contacts");
        k->failed = 1;
    }
    k->g = -GRAVITY, k->t = 0.0;
    for (int i = 0; !k->failed && i < 3; i++) {
        disc d = {0.01 * i, RADIUS + gaps[i], 0.0, 0.3, vys[i], 5.0, 0, 0, 0};
        sph2d_contact_pair *p = (sph2d_contact_pair *)(void *)(pairs + i * ps);
        find_contact(k, &d, p, sides[i]);
        prefill(p, (sph2d_contact_response *)(void *)(outs + i * os));
    }
    if (!k->failed) {
        sph2d_contact_pair one = *(sph2d_contact_pair *)(void *)(pairs + ps);
        sph2d_contact_response alone;
        prefill(&one, &alone);
        if (respond(k, &one, sizeof one, &alone, sizeof alone, 1, 0) == 0 &&
            respond(k, pairs, ps, outs, os, 3, 0) == 0)
            diff = responses_differ(&alone, (sph2d_contact_response *)(void *)(outs + os));
    }
    free(pairs);
    free(outs);
    return diff;
}

/* Determinism (plugin.h: respond() is deterministic): the same grazing impact twice gives the
 * same end state, bit for bit, and a contact's response does not depend on its batch. */
static void check_determinism(cont *k)
{
    conform_begin(k->c, "determinism");
    disc a, b;
    double gain;
    if (impact(k, 0.5, 2.0, 10.0, &gain, &a) != 0 || impact(k, 0.5, 2.0, 10.0, &gain, &b) != 0) {
        row_failed_call(k, "determinism", 0.0);
        return;
    }
    size_t diff = (size_t)bits_differ(a.x, b.x) + bits_differ(a.y, b.y) + bits_differ(a.vx, b.vx) +
                  bits_differ(a.vy, b.vy) + bits_differ(a.om, b.om);
    size_t batch = batch_independence(k);
    if (k->failed) {
        row_failed_call(k, "determinism", 0.0);
        return;
    }
    snprintf(k->detail, sizeof k->detail, "%zu of 5 end-state values differ between two identical "
             "runs; %zu of 14 response values differ between a contact alone and in a batch of "
             "3 with longer strides", diff, batch);
    conform_row(k->c, "determinism", (double)(diff + batch), 0.0,
                diff + batch ? CONFORM_FAIL : CONFORM_PASS, k->detail);
}

void conform_contact(conform_ctx *c)
{
    cont k = {c, sph2d_instance_functions(c->inst),
              sph2d_instance_state(c->inst), 0.0, 0.0, INFINITY, 0, ""};
    check_penetration(&k);
    check_energy(&k);
    check_rest(&k);
    check_determinism(&k);
}
