/* Conformance checks of an equation-of-state plugin (plugin.h, "equation of state"): p(rho),
 * c(rho) = sqrt(dp/drho), its inverse rho(p) and e(rho) = int_rho0^rho p/r^2 dr, over the
 * densities a weakly compressible run reaches.  docs/plugin-verification.md. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "conform.h"

/* The densities checked, [0.9, 1.1] rho0: a weakly compressible run keeps |rho - rho0| near
 * Ma^2 ~ 1% (c0 ten times the flow speed, Monaghan 1994), the hydrostatic start of a column
 * with c0 = 10 sqrt(g H) likewise; impacts reach a few per cent; 10% covers both with margin.
 * (The core's start check, plausible.c, asks only that c be within a factor 2 of c0.) */
#define RHO_LO 0.9
#define RHO_HI 1.1
#define N_RHO 2001
/* p(rho0) = P0: a definition, rounding only, relative to rho0 c0^2. */
#define TOL_P0 1e-12
/* c^2 against central differences of p with step 1e-5 rho0: their truncation error for a
 * smooth law is (1e-5)^2 p''' rho0^2 / 6 ~ 1e-9 c0^2 (Tait, gamma = 7 at 1.1 rho0), rounding
 * ~1e-11 c0^2; a stiffer law (gamma = 15) stays below 1e-8, and a wrong c is off by >= 1%. */
#define FD_STEP 1e-5
#define TOL_C2 1e-6
/* density(pressure(rho)) = rho: closed forms round-trip to ~1e-15; 1e-9 admits an iterative
 * inverse converged to that and keeps the start's pressure error below 1e-9 rho0 c0^2. */
#define TOL_INV 1e-9
/* e(rho) against the quadrature of p/rho^2 (Gauss-Legendre, exact to rounding for smooth p),
 * relative to c0^2, the scale of a specific energy: 1e-9 is rounding with margin. */
#define TOL_E 1e-9
#define N_E 21

typedef struct eos {
    conform_ctx *c;
    const sph2d_eos_functions *e;
    const sph2d_eos_internal_energy_ext *ie; /* its internal energy extension, or NULL */
    void *st;
    double rho0, c0, p0;
    int has_p0;
    char detail[CONFORM_DETAIL];
} eos;

/* ------------------------------------------------------------------ calls */

/* The block of an EOS call on n values `in`, of material 0 (as the host makes it). */
static sph2d_eos_block block_of(size_t n, const double *in)
{
    sph2d_eos_block b = {SPH2D_HEADER(sph2d_eos_block), n, 0, in};
    return b;
}

/* Names the first non-finite of n outputs x (the input `in` of that name), or returns 0. */
static int nonfinite(eos *s, const char *call, const char *out, size_t n, const double *x,
                     const char *inname, const double *in)
{
    size_t i = x ? conform_first_nonfinite(n, x) : n;
    if (i == n)
        return 0;
    snprintf(s->detail, sizeof s->detail, "%s() gave %s = %g at %s = %.17g", call, out, x[i],
             inname, in[i]);
    return 1;
}

/* pressure(), outputs prefilled with NaN: 0, or 1 with s->detail saying what it returned. */
static int press(eos *s, size_t n, const double *rho, double *p, double *c)
{
    for (size_t i = 0; i < n; i++) {
        p[i] = NAN;
        if (c)
            c[i] = NAN;
    }
    const sph2d_eos_block b = block_of(n, rho);
    int rc = s->e->pressure(s->st, &b, p, c);
    if (rc != SPH2D_OK) {
        conform_call_failed(s->c, rc, "pressure", s->detail);
        return 1;
    }
    return nonfinite(s, "pressure", "p", n, p, "rho", rho) ||
           nonfinite(s, "pressure", "c", n, c, "rho", rho);
}

/* A call of one input and one output array (density(), internal_energy()), the output
 * prefilled with NaN: 0, or 1 with s->detail saying what it returned. */
typedef int (*eos_call)(void *state, const sph2d_eos_block *block, double *out);

static int call1(eos *s, eos_call fn, const char *call, const char *outname, size_t n,
                 const double *in, const char *inname, double *out)
{
    for (size_t i = 0; i < n; i++)
        out[i] = NAN;
    const sph2d_eos_block b = block_of(n, in);
    int rc = fn(s->st, &b, out);
    if (rc != SPH2D_OK) {
        conform_call_failed(s->c, rc, call, s->detail);
        return 1;
    }
    return nonfinite(s, call, outname, n, out, inname, in);
}

static int dens(eos *s, size_t n, const double *p, double *rho)
{
    return call1(s, s->e->density, "density", "rho", n, p, "p", rho);
}

static int energy(eos *s, size_t n, const double *rho, double *e)
{
    return call1(s, s->ie->internal_energy, "internal_energy", "e", n, rho, "rho", e);
}

/* The densities of the range, rho0 (RHO_LO + k (RHO_HI - RHO_LO) / (N_RHO - 1)). */
static void range(const eos *s, double *rho)
{
    for (size_t k = 0; k < N_RHO; k++)
        rho[k] = s->rho0 * (RHO_LO + (RHO_HI - RHO_LO) * (double)k / (N_RHO - 1));
}

static void row_failed_call(eos *s, const char *check, double tol)
{
    conform_row(s->c, check, NAN, tol, CONFORM_FAIL, s->detail);
}

/* ------------------------------------------------------------------ checks */

/* reference(): rho0 > 0 and c0 > 0, finite (plugin.h).  0 when usable. */
static int check_reference(eos *s)
{
    conform_begin(s->c, "reference");
    double rho0 = NAN, c0 = NAN;
    int rc = s->e->reference(s->st, &rho0, &c0);
    if (rc != SPH2D_OK) {
        conform_call_failed(s->c, rc, "reference", s->detail);
        row_failed_call(s, "reference", 0.0);
        return 1;
    }
    int ok = isfinite(rho0) && rho0 > 0.0 && isfinite(c0) && c0 > 0.0;
    snprintf(s->detail, sizeof s->detail, "reference() gave rho0 = %.17g kg m-3, c0 = %.17g m s-1%s",
             rho0, c0, ok ? "" : ": both must be finite and > 0");
    conform_row(s->c, "reference", ok ? 0.0 : 1.0, 0.0, ok ? CONFORM_PASS : CONFORM_FAIL, s->detail);
    s->rho0 = rho0, s->c0 = c0;
    return !ok;
}

/* The background pressure P0 the plugin declares as parameter "p0" (the value it read, or its
 * spec's default), else 0. */
static void background(eos *s)
{
    const sph2d_plugin_descriptor *info = sph2d_instance_descriptor(s->c->inst);
    for (size_t k = 0; info->params && info->params[k]; k++)
        if (strcmp(info->params[k]->name, "p0") == 0) {
            s->has_p0 = 1;
            s->p0 = info->params[k]->default_value;
        }
    const sph2d_paramset *ps = sph2d_instance_params(s->c->inst);
    long i = s->has_p0 ? sph2d_paramset_find(ps, "p0") : -1;
    if (i >= 0)
        s->p0 = sph2d_paramset_get_double(ps, (size_t)i);
}

/* p(rho0) = P0 (plugin.h: rho0 is the reference density; the Tait law, Cebron & Sigrist
 * eq. 13, p = B((rho/rho0)^gamma - 1) + P0), relative to rho0 c0^2. */
static void check_background(eos *s)
{
    conform_begin(s->c, "background_pressure");
    background(s);
    double p;
    if (press(s, 1, &s->rho0, &p, NULL) != 0) {
        row_failed_call(s, "background_pressure", TOL_P0);
        return;
    }
    double e = fabs(p - s->p0) / (s->rho0 * s->c0 * s->c0);
    snprintf(s->detail, sizeof s->detail, "p(rho0) = %.17g Pa, want %.17g Pa (%s)", p, s->p0,
             s->has_p0 ? "its parameter p0" : "it declares no p0: 0");
    conform_row(s->c, "background_pressure", e, TOL_P0, conform_le(e, TOL_P0), s->detail);
}

/* Every p, c, rho(p) and e over the range finite, each call returning SPH2D_OK. */
static void check_finite(eos *s)
{
    conform_begin(s->c, "finite");
    static double rho[N_RHO], p[N_RHO], c[N_RHO], r[N_RHO], e[N_RHO];
    range(s, rho);
    int bad = press(s, N_RHO, rho, p, c) || dens(s, N_RHO, p, r) ||
              (s->ie && energy(s, N_RHO, rho, e));
    if (!bad)
        snprintf(s->detail, sizeof s->detail, "p, c, density(p)%s finite at %d densities in "
                 "[%g, %g] rho0", s->ie ? ", e" : "", N_RHO, RHO_LO, RHO_HI);
    conform_row(s->c, "finite", bad, 0.0, bad ? CONFORM_FAIL : CONFORM_PASS, s->detail);
}

/* dp/drho > 0 over the range (a sound speed exists, c^2 = dp/drho): the value is the
 * smallest slope between neighbouring densities over c0^2. */
static void check_monotone(eos *s)
{
    conform_begin(s->c, "monotone");
    static double rho[N_RHO], p[N_RHO];
    range(s, rho);
    if (press(s, N_RHO, rho, p, NULL) != 0) {
        row_failed_call(s, "monotone", 0.0);
        return;
    }
    double lo = INFINITY;
    size_t at = 0;
    for (size_t k = 0; k + 1 < N_RHO; k++) {
        double slope = (p[k + 1] - p[k]) / (rho[k + 1] - rho[k]) / (s->c0 * s->c0);
        if (slope < lo)
            lo = slope, at = k;
    }
    snprintf(s->detail, sizeof s->detail, "smallest (p[k+1] - p[k]) / (rho[k+1] - rho[k]) / c0^2 = "
             "%.6g between rho = %.9g and %.9g kg m-3 (want > 0)", lo, rho[at], rho[at + 1]);
    conform_row(s->c, "monotone", lo, 0.0, lo > 0.0 ? CONFORM_PASS : CONFORM_FAIL, s->detail);
}

/* c^2 = dp/drho (plugin.h; the isentropic sound speed), dp/drho by central differences. */
static void check_sound_speed(eos *s)
{
    conform_begin(s->c, "sound_speed");
    static double rho[N_RHO], rp[N_RHO], rm[N_RHO], p[N_RHO], c[N_RHO], pp[N_RHO], pm[N_RHO];
    const double d = FD_STEP * s->rho0;
    range(s, rho);
    for (size_t k = 0; k < N_RHO; k++)
        rp[k] = rho[k] + d, rm[k] = rho[k] - d;
    if (press(s, N_RHO, rho, p, c) || press(s, N_RHO, rp, pp, NULL) || press(s, N_RHO, rm, pm, NULL)) {
        row_failed_call(s, "sound_speed", TOL_C2);
        return;
    }
    double worst = 0.0, fd_at = 0.0;
    size_t at = 0;
    for (size_t k = 0; k < N_RHO; k++) {
        double fd = (pp[k] - pm[k]) / (2.0 * d), e = fabs(c[k] * c[k] - fd) / (s->c0 * s->c0);
        if (!(e <= worst)) /* a NaN is the worst */
            worst = e, at = k, fd_at = fd;
    }
    snprintf(s->detail, sizeof s->detail, "largest |c^2 - dp/drho| / c0^2 at rho = %.9g kg m-3: "
             "c^2 = %.9g, central difference %.9g m2 s-2 (step %g rho0)", rho[at], c[at] * c[at],
             fd_at, FD_STEP);
    conform_row(s->c, "sound_speed", worst, TOL_C2, conform_le(worst, TOL_C2), s->detail);
}

/* density(pressure(rho)) = rho (plugin.h: density() is the inverse of pressure()). */
static void check_inverse(eos *s)
{
    conform_begin(s->c, "inverse");
    static double rho[N_RHO], p[N_RHO], r[N_RHO];
    range(s, rho);
    if (press(s, N_RHO, rho, p, NULL) != 0 || dens(s, N_RHO, p, r) != 0) {
        row_failed_call(s, "inverse", TOL_INV);
        return;
    }
    double worst = 0.0;
    size_t at = 0;
    for (size_t k = 0; k < N_RHO; k++) {
        double e = fabs(r[k] - rho[k]) / rho[k];
        if (!(e <= worst))
            worst = e, at = k;
    }
    snprintf(s->detail, sizeof s->detail, "largest |density(pressure(rho)) - rho| / rho at rho = "
             "%.12g kg m-3: density() gave %.12g", rho[at], r[at]);
    conform_row(s->c, "inverse", worst, TOL_INV, conform_le(worst, TOL_INV), s->detail);
}

/* p/rho^2 at n densities, for the quadrature of e. */
static int p_over_rho2(void *user, size_t n, const double *rho, double *y)
{
    eos *s = user;
    if (press(s, n, rho, y, NULL) != 0)
        return 1;
    for (size_t i = 0; i < n; i++)
        y[i] /= rho[i] * rho[i];
    return 0;
}

/* e(rho) = int_rho0^rho p/r^2 dr (plugin.h; the first law at constant entropy, de = p/rho^2
 * drho), the integral by Gauss-Legendre on panels of 1e-3 rho0 through pressure(). */
static void check_energy(eos *s)
{
    conform_begin(s->c, "internal_energy");
    if (s->ie == NULL) {
        conform_row(s->c, "internal_energy", NAN, NAN, CONFORM_NA,
                    "not applicable: the extension " SPH2D_EXT_EOS_INTERNAL_ENERGY " is not "
                    "provided (the host integrates "
                    "p/rho^2 itself)");
        return;
    }
    double rho[N_E], e[N_E], worst = 0.0, ref_at = 0.0;
    size_t at = 0;
    for (size_t k = 0; k < N_E; k++)
        rho[k] = s->rho0 * (RHO_LO + (RHO_HI - RHO_LO) * (double)k / (N_E - 1));
    if (energy(s, N_E, rho, e) != 0) {
        row_failed_call(s, "internal_energy", TOL_E);
        return;
    }
    for (size_t k = 0; k < N_E; k++) {
        double lo = fmin(rho[k], s->rho0), hi = fmax(rho[k], s->rho0);
        double q = conform_integrate(p_over_rho2, s, lo, hi, 1e-3 * s->rho0);
        if (isnan(q)) {
            row_failed_call(s, "internal_energy", TOL_E);
            return;
        }
        q = rho[k] < s->rho0 ? -q : q;
        double err = fabs(e[k] - q) / (s->c0 * s->c0);
        if (!(err <= worst))
            worst = err, at = k, ref_at = q;
    }
    snprintf(s->detail, sizeof s->detail, "largest |e - int_rho0^rho p/r^2 dr| / c0^2 at rho = "
             "%.9g kg m-3: e = %.12g, quadrature %.12g J kg-1", rho[at], e[at], ref_at);
    conform_row(s->c, "internal_energy", worst, TOL_E, conform_le(worst, TOL_E), s->detail);
}

/* plugin.h: pressure() returns SPH2D_ERR_DOMAIN for rho <= 0 or NaN (alone and among valid
 * densities, with and without c), and density() where no density gives the pressure (NaN).
 * The value is the number of calls that did not. */
static void check_domain(eos *s)
{
    conform_begin(s->c, "domain");
    const double bad[] = {0.0, -0.0, -s->rho0, NAN};
    const char *name[] = {"0", "-0", "-rho0", "NaN"};
    int wrong = 0;
    char first[160] = "";
    for (size_t k = 0; k < 4; k++)
        for (int batch = 0; batch < 2; batch++)
            for (int withc = 0; withc < 2; withc++) {
                double rho[3] = {s->rho0, bad[k], s->rho0}, p[3], c[3];
                const sph2d_eos_block b = batch ? block_of(3, rho) : block_of(1, rho + 1);
                int rc = s->e->pressure(s->st, &b, p, withc ? c : NULL);
                if (rc != SPH2D_ERR_DOMAIN && wrong++ == 0)
                    snprintf(first, sizeof first, "pressure() at rho = %s%s%s returned %d (%s)", name[k],
                             batch ? " among valid densities" : "", withc ? " with c" : "", rc,
                             sph2d_status_name(rc));
            }
    double pn = NAN, r;
    const sph2d_eos_block bn = block_of(1, &pn);
    int rc = s->e->density(s->st, &bn, &r);
    if (rc != SPH2D_ERR_DOMAIN && wrong++ == 0)
        snprintf(first, sizeof first, "density() at p = NaN returned %d (%s)", rc, sph2d_status_name(rc));
    if (wrong)
        snprintf(s->detail, sizeof s->detail, "%d of 17 calls did not return SPH2D_ERR_DOMAIN; "
                 "first: %s", wrong, first);
    else
        snprintf(s->detail, sizeof s->detail, "SPH2D_ERR_DOMAIN for rho = 0, -0, -rho0, NaN (16 "
                 "calls) and for p = NaN");
    conform_row(s->c, "domain", wrong, 0.0, wrong ? CONFORM_FAIL : CONFORM_PASS, s->detail);
}

static int bits_differ(double a, double b) { return memcmp(&a, &b, sizeof a) != 0; }

/* Determinism and batch independence (plugin.h: the hot calls give the same outputs for the
 * same inputs, bit for bit): p, c and density(p) in one batch, in reverse order in batches of
 * 7 and one by one; the value is the number of values that differ from the first batch. */
static void check_determinism(eos *s)
{
    conform_begin(s->c, "determinism");
    enum { N = 257 };
    double rho[N], p[N], c[N], r[N], rr[N], rp[N], rc[N], rd[N], sp[N], sc[N], sd[N];
    for (size_t k = 0; k < N; k++)
        rho[k] = s->rho0 * (RHO_LO + (RHO_HI - RHO_LO) * (double)k / (N - 1));
    for (size_t k = 0; k < N; k++)
        rr[k] = rho[N - 1 - k];
    int bad = press(s, N, rho, p, c) || dens(s, N, p, r);
    for (size_t k = 0; !bad && k < N; k += 7) {
        size_t m = k + 7 <= N ? 7 : N - k;
        bad = press(s, m, rr + k, rp + k, rc + k) || dens(s, m, rp + k, rd + k);
    }
    for (size_t k = 0; !bad && k < N; k++)
        bad = press(s, 1, rho + k, sp + k, sc + k) || dens(s, 1, p + k, sd + k);
    if (bad) {
        row_failed_call(s, "determinism", 0.0);
        return;
    }
    size_t diff = 0;
    for (size_t k = 0; k < N; k++) {
        size_t j = N - 1 - k;
        diff += bits_differ(p[k], rp[j]) + bits_differ(c[k], rc[j]) + bits_differ(r[k], rd[j]) +
                bits_differ(p[k], sp[k]) + bits_differ(c[k], sc[k]) + bits_differ(r[k], sd[k]);
    }
    snprintf(s->detail, sizeof s->detail, "%zu of %d values differ between batches (one of %d, "
             "reversed in 7s, one by one)", diff, 6 * N, N);
    conform_row(s->c, "determinism", (double)diff, 0.0, diff ? CONFORM_FAIL : CONFORM_PASS, s->detail);
}

static const char *const AFTER_REFERENCE[] = {"background_pressure", "finite", "monotone",
                                              "sound_speed", "inverse", "internal_energy",
                                              "domain", "determinism"};

void conform_eos(conform_ctx *c)
{
    eos s = {c, sph2d_instance_functions(c->inst),
             sph2d_instance_extension(c->inst, SPH2D_EXT_EOS_INTERNAL_ENERGY),
             sph2d_instance_state(c->inst), NAN, NAN, 0.0, 0, ""};
    if (check_reference(&s) != 0) {
        for (size_t i = 0; i < sizeof AFTER_REFERENCE / sizeof AFTER_REFERENCE[0]; i++)
            conform_row(c, AFTER_REFERENCE[i], NAN, NAN, CONFORM_NA,
                        "not run: reference() gave no usable rho0, c0");
        return;
    }
    check_background(&s);
    check_finite(&s);
    check_monotone(&s);
    check_sound_speed(&s);
    check_inverse(&s);
    check_energy(&s);
    check_domain(&s);
    check_determinism(&s);
}
