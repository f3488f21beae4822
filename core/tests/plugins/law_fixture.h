/* A correct plugin of one kind, one of whose parts a fixture of `sph2d check-plugin`'s tests
 * replaces, shaped by macros set before inclusion (as fixture.h and contact_fixture.h are):
 *   LF_ID, and LF_KIND one of (numbers, for the preprocessor)
 *   LF_KERNEL            Wendland's C2 kernel (support 2): LF_W(q), LF_DW(q) replace w and
 *                        dw/dq, LF_EVALUATE a whole evaluate();
 *   LF_EOS               Tait, rho0 = 1000 kg m-3, c0 = 20 m s-1, gamma = 7, p0 = 0: LF_P(rho),
 *                        LF_C(rho), LF_RHO(p) replace p, c and the inverse, LF_CREATE create(),
 *                        LF_EOS_EXTENSION get_extension();
 *   LF_RHEOLOGY          Monaghan's artificial viscosity, alpha = 0.1: LF_PI(b, i), LF_VISC(b, i)
 *                        replace pi and visc of pair i of block b, LF_NU the viscosity it
 *                        announces; LF_STRESS(g, s) (g: dudx, dudy, dvdx, dvdy; s: sxx, sxy, syy
 *                        out; S_zz = 0) makes it a stress law instead, through the
 *                        extension sph2d.rheology.stress/1. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "sph2d/plugin.h"

#define LF_KERNEL 1
#define LF_EOS 2
#define LF_RHEOLOGY 3
#ifndef LF_ID
#define LF_ID "law"
#endif

/* The state is the host table, for error messages (plugin.h: valid until destroy()). */
static inline int lf_create(const sph2d_host *host, void **state)
{
    *state = (void *)host;
    return SPH2D_OK;
}
#ifndef LF_CREATE
#define LF_CREATE lf_create
#else
static int LF_CREATE(const sph2d_host *host, void **state);
#endif
static void lf_destroy(void *state) { (void)state; }

static inline int lf_fail(void *state, int status, const char *msg)
{
    const sph2d_host *host = state;
    host->error(host->ctx, status, msg);
    return status;
}

/* The descriptor of the kind's function table `functions`, with get_extension `ext`. */
#define LF_DESCRIPTOR(kind, functions, ext)                                                   \
    {SPH2D_HEADER(sph2d_plugin_descriptor), kind, SPH2D_ABI_VERSION, LF_ID, "0.0.1",          \
     "a check-plugin test fixture", "", NULL, &(functions), LF_CREATE, lf_destroy, ext}

/* ------------------------------------------------------------------ kernel */
#if LF_KIND == LF_KERNEL
#define LF_WC (7.0 / (4.0 * 3.14159265358979323846))

/* Wendland (1995): w = 7/(4 pi) (1 - q/2)^4 (2q + 1), dw/dq = -35/(4 pi) q (1 - q/2)^3. */
static inline double lf_wendland_w(double q)
{
    double t = q < 2.0 ? 1.0 - 0.5 * q : 0.0;
    return LF_WC * t * t * t * t * (2.0 * q + 1.0);
}
static inline double lf_wendland_dw(double q)
{
    double t = q < 2.0 ? 1.0 - 0.5 * q : 0.0;
    return -5.0 * LF_WC * q * t * t * t;
}
#ifndef LF_W
#define LF_W(q) lf_wendland_w(q)
#endif
#ifndef LF_DW
#define LF_DW(q) lf_wendland_dw(q)
#endif

static int lf_support(void *state, double *q_max)
{
    (void)state;
    *q_max = 2.0;
    return SPH2D_OK;
}

#ifndef LF_EVALUATE
#define LF_EVALUATE lf_evaluate
static int lf_evaluate(void *state, size_t n, const double *q, double *w, double *dw)
{
    for (size_t i = 0; i < n; i++) {
        if (!(q[i] >= 0.0))
            return lf_fail(state, SPH2D_ERR_DOMAIN, "q must be >= 0");
        if (w)
            w[i] = LF_W(q[i]);
        if (dw)
            dw[i] = LF_DW(q[i]);
    }
    return SPH2D_OK;
}
#else
static int LF_EVALUATE(void *state, size_t n, const double *q, double *w, double *dw);
#endif

static const sph2d_kernel_functions lf_functions = {SPH2D_HEADER(sph2d_kernel_functions),
                                                    lf_support, LF_EVALUATE};
static const sph2d_plugin_descriptor lf_plugin =
    LF_DESCRIPTOR(SPH2D_KIND_KERNEL, lf_functions, NULL);

/* ------------------------------------------------------------------ eos */
#elif LF_KIND == LF_EOS
#define LF_RHO0 1000.0
#define LF_C0 20.0
#define LF_B (LF_RHO0 * LF_C0 * LF_C0 / 7.0)

/* Tait (Cebron & Sigrist eq. 13): p = B((rho/rho0)^7 - 1), c = c0 (rho/rho0)^3. */
static inline double lf_tait_p(double rho) { return LF_B * (pow(rho / LF_RHO0, 7.0) - 1.0); }
static inline double lf_tait_c(double rho) { return LF_C0 * pow(rho / LF_RHO0, 3.0); }
static inline double lf_tait_rho(double p) { return LF_RHO0 * pow(p / LF_B + 1.0, 1.0 / 7.0); }
#ifndef LF_P
#define LF_P(rho) lf_tait_p(rho)
#endif
#ifndef LF_C
#define LF_C(rho) lf_tait_c(rho)
#endif
#ifndef LF_RHO
#define LF_RHO(p) lf_tait_rho(p)
#endif

static int lf_reference(void *state, double *rho0, double *c0)
{
    (void)state;
    *rho0 = LF_RHO0, *c0 = LF_C0;
    return SPH2D_OK;
}

static int lf_pressure(void *state, const sph2d_eos_block *b, double *p, double *c)
{
    const double *rho = b->in;
    for (size_t i = 0; i < b->n; i++) {
        if (!(rho[i] > 0.0))
            return lf_fail(state, SPH2D_ERR_DOMAIN, "rho must be > 0");
        p[i] = LF_P(rho[i]);
        if (c)
            c[i] = LF_C(rho[i]);
    }
    return SPH2D_OK;
}

static int lf_density(void *state, const sph2d_eos_block *b, double *rho)
{
    const double *p = b->in;
    for (size_t i = 0; i < b->n; i++) {
        if (!(p[i] / LF_B + 1.0 > 0.0))
            return lf_fail(state, SPH2D_ERR_DOMAIN, "no density gives that pressure");
        rho[i] = LF_RHO(p[i]);
    }
    return SPH2D_OK;
}

static const sph2d_eos_functions lf_functions = {SPH2D_HEADER(sph2d_eos_functions), lf_reference,
                                                 lf_pressure, lf_density};
#ifndef LF_EOS_EXTENSION /* the EOS's get_extension, when a fixture gives one */
#define LF_EOS_EXTENSION NULL
#else
static const void *LF_EOS_EXTENSION(void *state, const char *id);
#endif
static const sph2d_plugin_descriptor lf_plugin =
    LF_DESCRIPTOR(SPH2D_KIND_EOS, lf_functions, LF_EOS_EXTENSION);

/* ------------------------------------------------------------------ rheology */
#elif LF_KIND == LF_RHEOLOGY

/* Monaghan (1992): pi = -alpha cbar mu / rhobar for v_ab . x_ab < 0, mu = h v.x / (r^2 + 0.01 h^2). */
static inline double lf_monaghan_pi(const sph2d_pair_block *b, size_t i)
{
    double vr = b->dvx[i] * b->dx[i] + b->dvy[i] * b->dy[i];
    double mu = vr < 0.0 ? b->h * vr / (b->r2[i] + 0.01 * b->h * b->h) : 0.0;
    return -0.1 * 0.5 * (b->c_a + b->c_b[i]) * mu / (0.5 * (b->rho_a + b->rho_b[i]));
}
#ifndef LF_PI
#define LF_PI(b, i) lf_monaghan_pi(b, i)
#endif
#ifndef LF_VISC
#define LF_VISC(b, i) 0.0
#endif
#ifndef LF_NU
#define LF_NU 0.0
#endif

static int lf_query(void *state, sph2d_rheology_caps *caps)
{
    (void)state;
#ifdef LF_STRESS
    caps->flags = 0; /* no pair terms: the stress extension */
#else
    caps->flags = SPH2D_RHEO_PAIR_TERMS;
#endif
    caps->max_kinematic_viscosity = LF_NU;
    return SPH2D_OK;
}

#ifdef LF_STRESS
static int lf_stress(void *state, const sph2d_particle_block *b, sph2d_stress_out *out)
{
    (void)state;
    for (size_t i = 0; i < b->n; i++) {
        const double g[4] = {b->dudx[i], b->dudy[i], b->dvdx[i], b->dvdy[i]};
        double s[3];
        LF_STRESS(g, s);
        out->sxx[i] = b->rho[i] * s[0], out->sxy[i] = b->rho[i] * s[1], out->syy[i] = b->rho[i] * s[2];
        out->szz[i] = 0.0;
    }
    return SPH2D_OK;
}
static int lf_stress_query(void *state, sph2d_stress_caps *caps)
{
    (void)state;
    caps->flags = SPH2D_STRESS_NEEDS_GRADIENT;
    return SPH2D_OK;
}
static const sph2d_rheology_stress_ext lf_stress_ext = {SPH2D_HEADER(sph2d_rheology_stress_ext),
                                                        lf_stress_query, lf_stress};
static const void *lf_extension(void *state, const char *id)
{
    (void)state;
    return strcmp(id, SPH2D_EXT_RHEOLOGY_STRESS) == 0 ? &lf_stress_ext : NULL;
}
static const sph2d_rheology_functions lf_functions = {SPH2D_HEADER(sph2d_rheology_functions),
                                                      lf_query, NULL};
static const sph2d_plugin_descriptor lf_plugin =
    LF_DESCRIPTOR(SPH2D_KIND_RHEOLOGY, lf_functions, lf_extension);
#else
static int lf_pair_terms(void *state, const sph2d_pair_block *b, sph2d_pair_terms *out)
{
    (void)state;
    for (size_t i = 0; i < b->n; i++) {
        out->pi[i] = LF_PI(b, i);
        out->visc[i] = LF_VISC(b, i);
    }
    return SPH2D_OK;
}
static const sph2d_rheology_functions lf_functions = {SPH2D_HEADER(sph2d_rheology_functions),
                                                      lf_query, lf_pair_terms};
static const sph2d_plugin_descriptor lf_plugin =
    LF_DESCRIPTOR(SPH2D_KIND_RHEOLOGY, lf_functions, NULL);
#endif
#else
#error "LF_KIND must be LF_KERNEL, LF_EOS or LF_RHEOLOGY"
#endif

SPH2D_DEFINE_SINGLE_ENTRY(lf_plugin)
