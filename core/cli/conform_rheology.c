/* Conformance checks of a rheology plugin (plugin.h, "rheology"): its pair terms on a particle
 * of a square lattice and its neighbours, in flows whose answer is known, and its stress() on
 * velocity gradients.  docs/plugin-verification.md. */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>

#include "conform.h"

/* The lattice and state of the cases: spacing dx, h = 1.414 dx (validation/sphval/cases
 * common.py), water at rest (Tait, rho0 = 1000 kg m-3, gamma = 7, c0 = 20 m s-1, the order of
 * the cases' coefsound sqrt(g H)), particles of mass rho0 dx^2, flows of speed U. */
#define DX 0.01
#define H (1.414 * DX)
#define RHO0 1000.0
#define C0 20.0
#define GAMMA 7.0
#define U 1.0
/* The acceleration scale: U c0 / h, what an artificial viscosity of alpha = 1 gives at the
 * speed U (Monaghan 1992); every acceleration below is measured in it. */
#define A_REF (U * C0 / H)
/* What must vanish exactly (a rigid motion, a uniform shear at an interior particle,
 * objectivity): rounding of sums of ~20 terms of size <= A_REF is ~1e-15 A_REF; a defect of a
 * law with a coefficient as small as 1e-6 is still 1e3 times this. */
#define TOL_ZERO 1e-9
/* Each pair's power <= 0: rounding only, relative to A_REF U. */
#define TOL_POWER 1e-12
/* u = y^2 gives a_x = 2 nu: the cubic spline's gradient moment at h/dx = 1.414 is 1.016 (the
 * lattice error of the sum the viscous term is), and the usual r^2 + 0.01 h^2 guard of the
 * laminar laws takes up to 2% more: 5%. */
#define TOL_VISC 0.05
#define N_DRAWS 50 /* random states of the dissipation, symmetry and objectivity checks */
#define NB 64      /* neighbours within 2h at h/dx = 1.414: 20 */

/* A particle a at the origin and its neighbours b on the lattice within the cubic spline's
 * support 2h, with the pair block's arrays. */
typedef struct blk {
    size_t n;
    double xa, ya, vxa, vya, rhoa;
    double xb[NB], yb[NB], vxb[NB], vyb[NB], rhob[NB];
    double dx[NB], dy[NB], r2[NB], dvx[NB], dvy[NB], rho_b[NB], p_b[NB], c_b[NB], m_b[NB], f[NB];
    uint8_t kind_b[NB];
    int32_t material_b[NB]; /* 0: one material, as the host has today */
    double p_a, c_a;
    double pi[NB], visc[NB];
} blk;

typedef struct rheo {
    conform_ctx *c;
    const sph2d_rheology_functions *r;
    const sph2d_rheology_stress_ext *sx;             /* sph2d.rheology.stress/1, or NULL */
    const sph2d_rheology_artificial_stress_ext *ax; /* sph2d.rheology.artificial_stress/1 */
    void *st;
    sph2d_rheology_caps caps;
    sph2d_stress_caps scaps; /* the stress extension's query(), with sx */
    uint64_t seed;
    char detail[CONFORM_DETAIL];
} rheo;

/* ------------------------------------------------------------------ the state */

/* Tait (Cebron & Sigrist eq. 13): p = B((rho/rho0)^gamma - 1), c = c0 (rho/rho0)^((gamma-1)/2). */
static void tait(double rho, double *p, double *c)
{
    double r = rho / RHO0;
    *p = RHO0 * C0 * C0 / GAMMA * (pow(r, GAMMA) - 1.0);
    *c = C0 * pow(r, 0.5 * (GAMMA - 1.0));
}

/* F = (dW/dr)/r of the cubic spline (Monaghan & Lattanzio 1985, sigma = 10/(7 pi)), <= 0. */
static double cubic_f(double r)
{
    const double sigma = 10.0 / (7.0 * 3.14159265358979323846), q = r / H;
    double dwdq = q < 1.0 ? sigma * q * (-3.0 + 2.25 * q) : q < 2.0 ? -0.75 * sigma * (2.0 - q) * (2.0 - q) : 0.0;
    return dwdq / (H * H * H * r);
}

/* Uniform in [-1, 1), xorshift64: the same states on every machine. */
static double rnd(uint64_t *s)
{
    *s ^= *s << 13, *s ^= *s >> 7, *s ^= *s << 17;
    return (double)(*s >> 11) / 9007199254740992.0 * 2.0 - 1.0;
}

/* The lattice sites within 2h of the origin (the origin excluded), at rest, rho0. */
static void blk_lattice(blk *b)
{
    memset(b, 0, sizeof *b);
    b->rhoa = RHO0;
    for (int i = -3; i <= 3; i++)
        for (int j = -3; j <= 3; j++) {
            double x = i * DX, y = j * DX;
            if ((i || j) && hypot(x, y) < 2.0 * H && b->n < NB)
                b->xb[b->n] = x, b->yb[b->n] = y, b->rhob[b->n++] = RHO0;
        }
}

/* v = v0 + L x + (k y^2, 0) at a and every b, L = [[lxx, lxy], [lyx, lyy]]. */
static void blk_flow(blk *b, double v0x, double v0y, const double L[4], double k)
{
    b->vxa = v0x + L[0] * b->xa + L[1] * b->ya + k * b->ya * b->ya;
    b->vya = v0y + L[2] * b->xa + L[3] * b->ya;
    for (size_t i = 0; i < b->n; i++) {
        b->vxb[i] = v0x + L[0] * b->xb[i] + L[1] * b->yb[i] + k * b->yb[i] * b->yb[i];
        b->vyb[i] = v0y + L[2] * b->xb[i] + L[3] * b->yb[i];
    }
}

/* Random velocities of size U and densities within 1% of rho0. */
static void blk_random(blk *b, uint64_t *s)
{
    b->vxa = U * rnd(s), b->vya = U * rnd(s), b->rhoa = RHO0 * (1.0 + 0.01 * rnd(s));
    for (size_t i = 0; i < b->n; i++)
        b->vxb[i] = U * rnd(s), b->vyb[i] = U * rnd(s), b->rhob[i] = RHO0 * (1.0 + 0.01 * rnd(s));
}

/* The whole configuration, positions and velocities, turned by theta about the origin. */
static void blk_rotate(blk *b, double theta)
{
    const double cs = cos(theta), sn = sin(theta);
    double *px[] = {&b->xa, &b->vxa}, *py[] = {&b->ya, &b->vya};
    for (int k = 0; k < 2; k++) {
        double x = *px[k], y = *py[k];
        *px[k] = cs * x - sn * y, *py[k] = sn * x + cs * y;
    }
    for (size_t i = 0; i < b->n; i++) {
        double x = b->xb[i], y = b->yb[i], u = b->vxb[i], v = b->vyb[i];
        b->xb[i] = cs * x - sn * y, b->yb[i] = sn * x + cs * y;
        b->vxb[i] = cs * u - sn * v, b->vyb[i] = sn * u + cs * v;
    }
}

/* The pair block's arrays from the particles, every field as the host fills it (pair_loop.c):
 * x_ab, r^2, v_ab, rho, p and c from the EOS, m_b, F_ab, kinds fluid. */
static void blk_fill(blk *b)
{
    tait(b->rhoa, &b->p_a, &b->c_a);
    for (size_t i = 0; i < b->n; i++) {
        b->dx[i] = b->xa - b->xb[i], b->dy[i] = b->ya - b->yb[i];
        b->r2[i] = b->dx[i] * b->dx[i] + b->dy[i] * b->dy[i];
        b->dvx[i] = b->vxa - b->vxb[i], b->dvy[i] = b->vya - b->vyb[i];
        b->rho_b[i] = b->rhob[i];
        tait(b->rhob[i], &b->p_b[i], &b->c_b[i]);
        b->m_b[i] = RHO0 * DX * DX;
        b->f[i] = cubic_f(sqrt(b->r2[i]));
        b->kind_b[i] = SPH2D_PARTICLE_FLUID;
        b->material_b[i] = 0;
    }
}

/* pair_terms() on pairs [i0, i0 + n) of the block (outputs zeroed first, as the host does).
 * 0, or 1 with r->detail saying what the plugin returned. */
static int blk_terms_range(rheo *r, blk *b, size_t i0, size_t n)
{
    memset(b->pi + i0, 0, n * sizeof(double));
    memset(b->visc + i0, 0, n * sizeof(double));
    sph2d_pair_block pb = {SPH2D_HEADER(sph2d_pair_block), n, H, b->rhoa, b->p_a, b->c_a,
                           SPH2D_PARTICLE_FLUID, 0, b->dx + i0, b->dy + i0, b->r2 + i0,
                           b->dvx + i0, b->dvy + i0, b->rho_b + i0, b->p_b + i0, b->c_b + i0,
                           b->m_b + i0, b->f + i0, b->kind_b + i0, b->material_b + i0};
    sph2d_pair_terms out = {SPH2D_HEADER(sph2d_pair_terms), b->pi + i0, b->visc + i0};
    int rc = r->r->pair_terms(r->st, &pb, &out);
    if (rc != SPH2D_OK) {
        conform_call_failed(r->c, rc, "pair_terms", r->detail);
        return 1;
    }
    const double *o[2] = {b->pi + i0, b->visc + i0};
    const char *name[2] = {"pi", "visc"};
    for (int k = 0; k < 2; k++) {
        size_t i = conform_first_nonfinite(n, o[k]);
        if (i < n) {
            snprintf(r->detail, sizeof r->detail, "pair_terms() gave %s = %g for the pair x_ab = "
                     "(%g, %g) m, v_ab = (%g, %g) m/s", name[k], o[k][i], b->dx[i0 + i],
                     b->dy[i0 + i], b->dvx[i0 + i], b->dvy[i0 + i]);
            return 1;
        }
    }
    return 0;
}

static int blk_terms(rheo *r, blk *b)
{
    blk_fill(b);
    return blk_terms_range(r, b, 0, b->n);
}

/* Pair i's part of dv_a/dt (plugin.h): -m_b pi_ab x_ab F_ab + m_b visc_ab v_ab. */
static void pair_accel(const blk *b, size_t i, double *ax, double *ay)
{
    *ax = -b->m_b[i] * b->pi[i] * b->dx[i] * b->f[i] + b->m_b[i] * b->visc[i] * b->dvx[i];
    *ay = -b->m_b[i] * b->pi[i] * b->dy[i] * b->f[i] + b->m_b[i] * b->visc[i] * b->dvy[i];
}

static void blk_accel(const blk *b, double *ax, double *ay)
{
    *ax = *ay = 0.0;
    for (size_t i = 0; i < b->n; i++) {
        double x, y;
        pair_accel(b, i, &x, &y);
        *ax += x, *ay += y;
    }
}

static void row_failed_call(rheo *r, const char *check, double tol)
{
    conform_row(r->c, check, NAN, tol, CONFORM_FAIL, r->detail);
}

/* ------------------------------------------------------------------ caps */

/* query(): known flags, each call it announces present, a finite viscosity bound >= 0; the
 * stress extension's query() with known flags; the artificial stress's exponent finite. */
static int check_caps(rheo *r)
{
    conform_begin(r->c, "caps");
    r->caps = (sph2d_rheology_caps){SPH2D_HEADER(sph2d_rheology_caps), 0, 0, 0.0};
    r->scaps = (sph2d_stress_caps){SPH2D_HEADER(sph2d_stress_caps), 0, 0};
    int rc = r->r->query(r->st, &r->caps);
    const char *failed = "query";
    if (rc == SPH2D_OK && r->sx != NULL) {
        rc = r->sx->query(r->st, &r->scaps);
        failed = "the stress extension's query";
    }
    double n_art = 0.0;
    if (rc == SPH2D_OK && r->ax != NULL) {
        rc = r->ax->exponent(r->st, &n_art);
        failed = "the artificial stress extension's exponent";
    }
    if (rc != SPH2D_OK) {
        conform_call_failed(r->c, rc, failed, r->detail);
        row_failed_call(r, "caps", 0.0);
        return 1;
    }
    const uint32_t f = r->caps.flags, known = SPH2D_RHEO_PAIR_TERMS;
    const uint32_t sf = r->scaps.flags, sknown = SPH2D_STRESS_NEEDS_GRADIENT | SPH2D_STRESS_RATE;
    const char *bad = (f & ~known) ? "unknown flag bits"
                      : !(f & SPH2D_RHEO_PAIR_TERMS) && r->sx == NULL
                          ? "neither PAIR_TERMS nor the extension " SPH2D_EXT_RHEOLOGY_STRESS
                      : (f & SPH2D_RHEO_PAIR_TERMS) && !r->r->pair_terms ? "PAIR_TERMS without pair_terms()"
                      : r->sx && !r->sx->stress ? "the stress extension without stress()"
                      : (sf & ~sknown) ? "unknown stress flag bits"
                      : r->ax && !r->ax->artificial_stress
                          ? "the artificial stress extension without artificial_stress()"
                      : !(isfinite(r->caps.max_kinematic_viscosity) && r->caps.max_kinematic_viscosity >= 0.0)
                          ? "max_kinematic_viscosity not finite and >= 0"
                      : r->ax && !isfinite(n_art) ? "the artificial stress exponent not finite"
                          : NULL;
    snprintf(r->detail, sizeof r->detail, "flags 0x%x, max_kinematic_viscosity %g m2 s-1%s%s%s%s",
             f, r->caps.max_kinematic_viscosity, r->sx ? ", stress extension flags " : "",
             r->sx ? (sf & SPH2D_STRESS_RATE ? "RATE" : sf ? "NEEDS_GRADIENT" : "0") : "",
             bad ? ": " : "", bad ? bad : "");
    conform_row(r->c, "caps", bad != NULL, 0.0, bad ? CONFORM_FAIL : CONFORM_PASS, r->detail);
    return bad != NULL;
}

/* ------------------------------------------------------------------ pair-term checks */

/* Rigid translation (Galilean invariance: v_ab = 0): every pair's part vanishes. */
static void check_translation(rheo *r)
{
    conform_begin(r->c, "rigid_translation");
    blk b;
    const double L[4] = {0, 0, 0, 0};
    blk_lattice(&b);
    blk_flow(&b, U, 0.5 * U, L, 0.0);
    if (blk_terms(r, &b) != 0) {
        row_failed_call(r, "rigid_translation", TOL_ZERO);
        return;
    }
    double worst = 0.0;
    for (size_t i = 0; i < b.n; i++) {
        double ax, ay;
        pair_accel(&b, i, &ax, &ay);
        worst = fmax(worst, hypot(ax, ay) / A_REF);
    }
    snprintf(r->detail, sizeof r->detail, "largest |pair part of dv_a/dt| / (U c0/h) for a uniform "
             "velocity (%g, %g) m/s: each pair's part must vanish (v_ab = 0)", U, 0.5 * U);
    conform_row(r->c, "rigid_translation", worst, TOL_ZERO, conform_le(worst, TOL_ZERO), r->detail);
}

/* |dv_a/dt| / A_REF in the flow v0 + L x + (k y^2, 0): 0, or 1 on a failed call. */
static int flow_accel(rheo *r, const double L[4], double k, double *ax, double *ay)
{
    blk b;
    blk_lattice(&b);
    blk_flow(&b, 0.0, 0.0, L, k);
    if (blk_terms(r, &b) != 0)
        return 1;
    blk_accel(&b, ax, ay);
    return 0;
}

/* A flow whose acceleration must vanish at the lattice's interior particle. */
static void check_zero_flow(rheo *r, const char *check, const double L[4], const char *what)
{
    conform_begin(r->c, check);
    double ax, ay;
    if (flow_accel(r, L, 0.0, &ax, &ay) != 0) {
        row_failed_call(r, check, TOL_ZERO);
        return;
    }
    double e = hypot(ax, ay) / A_REF;
    snprintf(r->detail, sizeof r->detail, "dv_a/dt = (%.6g, %.6g) m s-2 for %s at an interior "
             "particle of the lattice (want 0)", ax, ay, what);
    conform_row(r->c, check, e, TOL_ZERO, conform_le(e, TOL_ZERO), r->detail);
}

/* Objectivity (material frame indifference): the configuration and its velocities turned by
 * theta give dv_a/dt turned by theta, in random states. */
static void check_objectivity(rheo *r)
{
    conform_begin(r->c, "objectivity");
    const double th = 0.7, cs = cos(th), sn = sin(th);
    double worst = 0.0;
    uint64_t s = r->seed;
    for (int d = 0; d < N_DRAWS; d++) {
        blk b;
        double ax, ay, bx, by;
        blk_lattice(&b);
        blk_random(&b, &s);
        if (blk_terms(r, &b) != 0) {
            row_failed_call(r, "objectivity", TOL_ZERO);
            return;
        }
        blk_accel(&b, &ax, &ay);
        blk_rotate(&b, th);
        if (blk_terms(r, &b) != 0) {
            row_failed_call(r, "objectivity", TOL_ZERO);
            return;
        }
        blk_accel(&b, &bx, &by);
        worst = fmax(worst, hypot(bx - (cs * ax - sn * ay), by - (sn * ax + cs * ay)) / A_REF);
    }
    snprintf(r->detail, sizeof r->detail, "largest |a(R x, R v) - R a(x, v)| / (U c0/h), R a turn "
             "by %g rad, %d random states", th, N_DRAWS);
    conform_row(r->c, "objectivity", worst, TOL_ZERO, conform_le(worst, TOL_ZERO), r->detail);
}

/* Dissipation: the pair's forces m_a m_b(-pi x F + visc v) on a and its opposite on b have the
 * power m_a m_b (-pi_ab F_ab (v_ab . x_ab) + visc_ab |v_ab|^2) (plugin.h's dv_a/dt, dotted
 * with v_ab), which must be <= 0 (second law: the pair terms only take kinetic energy);
 * per unit m_a, relative to A_REF U, in random states. */
static void check_dissipation(rheo *r)
{
    conform_begin(r->c, "dissipation");
    double worst = -INFINITY;
    uint64_t s = r->seed + 1;
    for (int d = 0; d < N_DRAWS; d++) {
        blk b;
        blk_lattice(&b);
        blk_random(&b, &s);
        if (blk_terms(r, &b) != 0) {
            row_failed_call(r, "dissipation", TOL_POWER);
            return;
        }
        for (size_t i = 0; i < b.n; i++) {
            double vx = b.dvx[i] * b.dx[i] + b.dvy[i] * b.dy[i];
            double v2 = b.dvx[i] * b.dvx[i] + b.dvy[i] * b.dvy[i];
            double pw = b.m_b[i] * (-b.pi[i] * b.f[i] * vx + b.visc[i] * v2) / (A_REF * U);
            worst = fmax(worst, pw);
        }
    }
    snprintf(r->detail, sizeof r->detail, "largest pair power m_b(-pi F v_ab.x_ab + visc |v_ab|^2) "
             "/ (U^2 c0/h) in %d random states (want <= 0)", N_DRAWS);
    conform_row(r->c, "dissipation", worst, TOL_POWER, conform_le(worst, TOL_POWER), r->detail);
}

/* Pair symmetry: pi_ab = pi_ba and visc_ab = visc_ba, so that the pair's forces on a and b
 * are opposite and momentum is conserved (Monaghan 1992, section 3.1); the value is the
 * largest difference of the pair's acceleration, relative to A_REF, in random states. */
static void check_symmetry(rheo *r)
{
    conform_begin(r->c, "pair_symmetry");
    double worst = 0.0;
    uint64_t s = r->seed + 2;
    for (int d = 0; d < N_DRAWS; d++) {
        blk b, t;
        blk_lattice(&b);
        blk_random(&b, &s);
        if (blk_terms(r, &b) != 0) {
            row_failed_call(r, "pair_symmetry", TOL_ZERO);
            return;
        }
        for (size_t i = 0; i < b.n; i++) {
            /* b's block with a as its one neighbour: x_ba = -x_ab, v_ba = -v_ab */
            blk_lattice(&t);
            t.n = 1, t.xa = b.xb[i], t.ya = b.yb[i], t.vxa = b.vxb[i], t.vya = b.vyb[i];
            t.rhoa = b.rhob[i], t.xb[0] = b.xa, t.yb[0] = b.ya, t.vxb[0] = b.vxa, t.vyb[0] = b.vya;
            t.rhob[0] = b.rhoa;
            if (blk_terms(r, &t) != 0) {
                row_failed_call(r, "pair_symmetry", TOL_ZERO);
                return;
            }
            double e = b.m_b[i] * (fabs(b.pi[i] - t.pi[0]) * fabs(b.f[i]) * sqrt(b.r2[i]) +
                                   fabs(b.visc[i] - t.visc[0]) * sqrt(b.dvx[i] * b.dvx[i] + b.dvy[i] * b.dvy[i]));
            worst = fmax(worst, e / A_REF);
        }
    }
    snprintf(r->detail, sizeof r->detail, "largest m_b(|pi_ab - pi_ba| |F| r + |visc_ab - visc_ba| "
             "|v_ab|) / (U c0/h) in %d random states", N_DRAWS);
    conform_row(r->c, "pair_symmetry", worst, TOL_ZERO, conform_le(worst, TOL_ZERO), r->detail);
}

/* The viscous response: u = k y^2 has nu d2u/dy2 = 2 nu k, the laminar term's limit (Lo & Shao
 * 2002, Morris et al. 1997: sum_b m_b visc_ab v_ab -> nu laplacian v), k = U/h^2. */
static void check_viscosity_pairs(rheo *r)
{
    conform_begin(r->c, "viscosity");
    const double nu = r->caps.max_kinematic_viscosity, k = U / (H * H), L[4] = {0, 0, 0, 0};
    if (!(nu > 0.0)) {
        conform_row(r->c, "viscosity", NAN, NAN, CONFORM_NA,
                    "not applicable: the law defines no viscosity (caps.max_kinematic_viscosity "
                    "= 0, no STRESS)");
        return;
    }
    double ax, ay;
    if (flow_accel(r, L, k, &ax, &ay) != 0) {
        row_failed_call(r, "viscosity", TOL_VISC);
        return;
    }
    double e = fabs(ax / (2.0 * nu * k) - 1.0) + fabs(ay) / (2.0 * nu * k);
    snprintf(r->detail, sizeof r->detail, "u = k y^2 (k = U/h^2): dv_a/dt = (%.6g, %.3g) m s-2, "
             "want (2 nu k, 0) = (%.6g, 0) with nu = caps.max_kinematic_viscosity = %g", ax, ay,
             2.0 * nu * k, nu);
    conform_row(r->c, "viscosity", e, TOL_VISC, conform_le(e, TOL_VISC), r->detail);
}

static int bits_differ(double a, double b) { return memcmp(&a, &b, sizeof a) != 0; }

/* Determinism and batch independence (plugin.h): a random block in one call, pair by pair and
 * in reverse order gives the same pi and visc, bit for bit. */
static void check_determinism(rheo *r)
{
    conform_begin(r->c, "determinism");
    blk b, t;
    uint64_t s = r->seed + 3;
    blk_lattice(&b);
    blk_random(&b, &s);
    if (blk_terms(r, &b) != 0) {
        row_failed_call(r, "determinism", 0.0);
        return;
    }
    t = b;
    int bad = 0;
    for (size_t i = 0; i < t.n && !bad; i++)
        bad = blk_terms_range(r, &t, i, 1);
    size_t diff = 0;
    for (size_t i = 0; i < b.n; i++)
        diff += bits_differ(b.pi[i], t.pi[i]) + bits_differ(b.visc[i], t.visc[i]);
    for (size_t i = 0; i < b.n; i++) { /* reversed */
        size_t j = b.n - 1 - i;
        t.dx[i] = b.dx[j], t.dy[i] = b.dy[j], t.r2[i] = b.r2[j], t.dvx[i] = b.dvx[j];
        t.dvy[i] = b.dvy[j], t.rho_b[i] = b.rho_b[j], t.p_b[i] = b.p_b[j], t.c_b[i] = b.c_b[j];
        t.f[i] = b.f[j];
    }
    bad = bad || blk_terms_range(r, &t, 0, t.n);
    if (bad) {
        row_failed_call(r, "determinism", 0.0);
        return;
    }
    for (size_t i = 0; i < b.n; i++)
        diff += bits_differ(b.pi[i], t.pi[b.n - 1 - i]) + bits_differ(b.visc[i], t.visc[b.n - 1 - i]);
    snprintf(r->detail, sizeof r->detail, "%zu of %zu values differ between one block, pair by "
             "pair and reversed", diff, 4 * b.n);
    conform_row(r->c, "determinism", (double)diff, 0.0, diff ? CONFORM_FAIL : CONFORM_PASS, r->detail);
}

/* ------------------------------------------------------------------ stress checks */

/* stress() at n particles of density rho0 (material 0) with velocity gradients g (dudx, dudy,
 * dvdx, dvdy, n each) and current stress s (sxx, sxy, syy; S_zz = 0): out (sxx, sxy, syy) and
 * nu (0, as the host zeroes it, when the law gives none).  0, or 1 with r->detail. */
static int stress_call(rheo *r, size_t n, const double *g, const double *s, double *out, double *nu)
{
    double rho[NB], p[NB], c[NB], szz[NB], outz[NB];
    for (size_t i = 0; i < n; i++)
        rho[i] = RHO0, p[i] = 0.0, c[i] = C0, szz[i] = 0.0, outz[i] = NAN, nu[i] = 0.0;
    for (size_t i = 0; i < 3 * n; i++)
        out[i] = NAN;
    int grad = (r->scaps.flags & SPH2D_STRESS_NEEDS_GRADIENT) != 0;
    sph2d_particle_block pb = {SPH2D_HEADER(sph2d_particle_block), n, 0, 0.0, 1e-4, H, rho, p, c,
                               grad ? g : NULL, grad ? g + n : NULL, grad ? g + 2 * n : NULL,
                               grad ? g + 3 * n : NULL, s, s + n, s + 2 * n, szz};
    sph2d_stress_out so = {SPH2D_HEADER(sph2d_stress_out), out, out + n, out + 2 * n, outz, nu};
    int rc = r->sx->stress(r->st, &pb, &so);
    if (rc != SPH2D_OK) {
        conform_call_failed(r->c, rc, "stress", r->detail);
        return 1;
    }
    size_t i = conform_first_nonfinite(3 * n, out);
    if (i < 3 * n) {
        snprintf(r->detail, sizeof r->detail, "stress() gave S = %g at particle %zu", out[i], i % n);
        return 1;
    }
    if ((i = conform_first_nonfinite(n, outz)) < n) {
        snprintf(r->detail, sizeof r->detail, "stress() gave S_zz = %g at particle %zu", outz[i], i);
        return 1;
    }
    return 0;
}

/* The law's answer to one gradient (g[4]) and current stress (s[3]); the scale of its answer
 * to a simple shear of rate U/h, for the relative errors below. */
static int stress_one(rheo *r, const double g[4], const double s[3], double out[3])
{
    double nu;
    return stress_call(r, 1, g, s, out, &nu);
}

static double stress_scale(rheo *r)
{
    const double g[4] = {0, U / H, 0, 0}, s[3] = {0, 0, 0};
    double out[3];
    if (stress_one(r, g, s, out) != 0)
        return NAN;
    double m = fmax(fmax(fabs(out[0]), fabs(out[1])), fabs(out[2]));
    return m > 0.0 ? m : RHO0 * U * C0;
}

/* Rigid rotation: L = omega [[0, -1], [1, 0]] has no strain rate: S (or dS/dt of S = 0) is 0. */
static void check_stress_rotation(rheo *r)
{
    conform_begin(r->c, "stress_rigid_rotation");
    const double w = U / H, g[4] = {0, -w, w, 0}, s[3] = {0, 0, 0};
    double out[3], scale = stress_scale(r);
    if (isnan(scale) || stress_one(r, g, s, out) != 0) {
        row_failed_call(r, "stress_rigid_rotation", TOL_ZERO);
        return;
    }
    double e = fmax(fmax(fabs(out[0]), fabs(out[1])), fabs(out[2])) / scale;
    snprintf(r->detail, sizeof r->detail, "S = (%.6g, %.6g, %.6g) for a rigid rotation of %g s-1, "
             "relative to its answer to a shear of that rate (want 0)", out[0], out[1], out[2], w);
    conform_row(r->c, "stress_rigid_rotation", e, TOL_ZERO, conform_le(e, TOL_ZERO), r->detail);
}

/* R A R^T of a symmetric (xx, xy, yy) or, with four entries, of a general 2x2 tensor. */
static void turn(double th, const double *a, double *out, int general)
{
    const double c = cos(th), s = sin(th);
    double m[4] = {a[0], a[1], general ? a[2] : a[1], general ? a[3] : a[2]};
    double t[4] = {c * m[0] - s * m[2], c * m[1] - s * m[3], s * m[0] + c * m[2], s * m[1] + c * m[3]};
    double u[4] = {t[0] * c - t[1] * s, t[0] * s + t[1] * c, t[2] * c - t[3] * s, t[2] * s + t[3] * c};
    if (general)
        memcpy(out, u, sizeof u);
    else
        out[0] = u[0], out[1] = u[1], out[2] = u[3];
}

/* Objectivity of the stress: S(R L R^T, R S R^T) = R S(L, S) R^T, random L and S. */
static void check_stress_objectivity(rheo *r)
{
    conform_begin(r->c, "stress_objectivity");
    const double th = 0.7;
    double scale = stress_scale(r), worst = 0.0;
    uint64_t sd = r->seed + 4;
    for (int d = 0; d < N_DRAWS && !isnan(scale); d++) {
        double g[4], s[3], gr[4], sr[3], o[3], orot[3], want[3];
        for (int k = 0; k < 4; k++)
            g[k] = U / H * rnd(&sd);
        for (int k = 0; k < 3; k++)
            s[k] = scale * rnd(&sd);
        turn(th, g, gr, 1);
        turn(th, s, sr, 0);
        if (stress_one(r, g, s, o) != 0 || stress_one(r, gr, sr, orot) != 0) {
            scale = NAN;
            break;
        }
        turn(th, o, want, 0);
        for (int k = 0; k < 3; k++)
            worst = fmax(worst, fabs(orot[k] - want[k]) / scale);
    }
    if (isnan(scale)) {
        row_failed_call(r, "stress_objectivity", TOL_ZERO);
        return;
    }
    snprintf(r->detail, sizeof r->detail, "largest |S(R L R^T, R S R^T) - R S(L, S) R^T| relative "
             "to its answer to a shear, turn %g rad, %d random states", th, N_DRAWS);
    conform_row(r->c, "stress_objectivity", worst, TOL_ZERO, conform_le(worst, TOL_ZERO), r->detail);
}

/* The viscous response of a stress law: u = k y^2, du/dy = 2 k y at each particle, S from
 * stress(), and dv_a/dt = sum_b m_b (S_a/rho_a^2 + S_b/rho_b^2) . grad_a W_ab (Libersky &
 * Petschek 1991), whose x part tends to (1/rho) dS_xy/dy = nu d2u/dy2 = 2 nu k. */
static void check_viscosity_stress(rheo *r)
{
    conform_begin(r->c, "viscosity");
    if (r->scaps.flags & SPH2D_STRESS_RATE) {
        conform_row(r->c, "viscosity", NAN, NAN, CONFORM_NA,
                    "not applicable: stress() returns a stress rate (an elastic law), no viscosity");
        return;
    }
    blk b;
    blk_lattice(&b);
    blk_fill(&b);
    const size_t n = b.n + 1; /* the neighbours, then a */
    const double k = U / (H * H);
    double g[4 * NB] = {0}, s[3 * NB] = {0}, out[3 * NB], nu[NB];
    for (size_t i = 0; i < n; i++)
        g[n + i] = 2.0 * k * (i < b.n ? b.yb[i] : b.ya); /* dudy */
    if (stress_call(r, n, g, s, out, nu) != 0) {
        row_failed_call(r, "viscosity", TOL_VISC);
        return;
    }
    double ax = 0.0, ay = 0.0, nua = nu[b.n] == 0.0 ? r->caps.max_kinematic_viscosity : nu[b.n];
    const double inv2 = 1.0 / (RHO0 * RHO0);
    for (size_t i = 0; i < b.n; i++) {
        double sxx = (out[b.n] + out[i]) * inv2, sxy = (out[n + b.n] + out[n + i]) * inv2;
        double syy = (out[2 * n + b.n] + out[2 * n + i]) * inv2, gx = b.dx[i] * b.f[i], gy = b.dy[i] * b.f[i];
        ax += b.m_b[i] * (sxx * gx + sxy * gy);
        ay += b.m_b[i] * (sxy * gx + syy * gy);
    }
    double e = nua > 0.0 ? fabs(ax / (2.0 * nua * k) - 1.0) + fabs(ay) / (2.0 * nua * k) : NAN;
    snprintf(r->detail, sizeof r->detail, "u = k y^2 (k = U/h^2): dv_a/dt = (%.6g, %.3g) m s-2 from "
             "the divergence of S, want (2 nu k, 0) = (%.6g, 0) with nu = %g (%s)", ax, ay,
             2.0 * nua * k, nua, nu[b.n] == 0.0 ? "caps.max_kinematic_viscosity" : "stress()'s nu");
    conform_row(r->c, "viscosity", e, TOL_VISC, conform_le(e, TOL_VISC), r->detail);
}

/* ------------------------------------------------------------------ runner */

static const char *const PAIR_CHECKS[] = {"rigid_translation", "rigid_rotation", "shear",
                                          "objectivity", "dissipation", "pair_symmetry",
                                          "determinism"};

void conform_rheology(conform_ctx *c)
{
    rheo r = {c,
              sph2d_instance_functions(c->inst),
              sph2d_instance_extension(c->inst, SPH2D_EXT_RHEOLOGY_STRESS),
              sph2d_instance_extension(c->inst, SPH2D_EXT_RHEOLOGY_ARTIFICIAL_STRESS),
              sph2d_instance_state(c->inst),
              {0},
              {0},
              0x9e3779b97f4a7c15ull,
              ""};
    if (check_caps(&r) != 0)
        return;
    const int pairs = (r.caps.flags & SPH2D_RHEO_PAIR_TERMS) != 0;
    const int stress = r.sx != NULL;
    const double w = U / H, rot[4] = {0, -w, w, 0}, shear[4] = {0, w, 0, 0};
    if (pairs) {
        check_translation(&r);
        check_zero_flow(&r, "rigid_rotation", rot, "a rigid rotation v = omega e_z x x");
        check_zero_flow(&r, "shear", shear, "a simple shear u = gamma y");
        check_objectivity(&r);
        check_dissipation(&r);
        check_symmetry(&r);
        check_determinism(&r);
    } else {
        for (size_t i = 0; i < sizeof PAIR_CHECKS / sizeof PAIR_CHECKS[0]; i++)
            conform_row(c, PAIR_CHECKS[i], NAN, NAN, CONFORM_NA, "not applicable: no pair terms");
    }
    if (stress) {
        check_stress_rotation(&r);
        check_stress_objectivity(&r);
        check_viscosity_stress(&r);
    } else {
        conform_row(c, "stress_rigid_rotation", NAN, NAN, CONFORM_NA, "not applicable: no stress()");
        conform_row(c, "stress_objectivity", NAN, NAN, CONFORM_NA, "not applicable: no stress()");
        check_viscosity_pairs(&r);
    }
}
