/* The particle interactions: continuity and momentum in the sigma form, delta-SPH, Shepard. */
#include <math.h>
#include <omp.h>
#include <stdlib.h>
#include <string.h>

#include "sim.h"

int sph2d_block_buf_reserve(sph2d_block_buf *b, size_t cap)
{
    if (cap <= b->cap)
        return SPH2D_OK;
    size_t c = b->cap ? b->cap : 64;
    while (c < cap)
        c *= 2;
    int bad = 0;
#define GROW(f)                                                                                 \
    {                                                                                           \
        void *p = realloc(b->f, c * sizeof *b->f);                                              \
        if (p)                                                                                  \
            b->f = p;                                                                           \
        else                                                                                    \
            bad = 1;                                                                            \
    }
    GROW(j) GROW(dx) GROW(dy) GROW(r2) GROW(dvx) GROW(dvy) GROW(rho_b) GROW(p_b) GROW(c_b)
    GROW(mass_b) GROW(f) GROW(pi) GROW(visc) GROW(pr_b) GROW(vol_b) GROW(dmask) GROW(kind_b)
#undef GROW
    if (bad)
        return SPH2D_ERR_NOMEM;
    b->cap = c;
    return SPH2D_OK;
}

void sph2d_block_buf_free(sph2d_block_buf *b)
{
    free(b->j), free(b->dx), free(b->dy), free(b->r2), free(b->dvx), free(b->dvy);
    free(b->rho_b), free(b->p_b), free(b->c_b), free(b->mass_b), free(b->f), free(b->pi);
    free(b->visc), free(b->pr_b), free(b->vol_b), free(b->dmask), free(b->kind_b);
    memset(b, 0, sizeof *b);
}

int sph2d_eos_update(sph2d_sim *s, sph2d_error *err)
{
    sph2d_particles *pa = &s->pa;
    void *st = sph2d_instance_state(s->eos);
    int status = SPH2D_OK;
    size_t n = pa->n, chunk = 4096;
    /* Batched calls on chunks, in parallel: the ABI makes pressure() reentrant. */
#pragma omp parallel for schedule(static)
    for (size_t c0 = 0; c0 < n; c0 += chunk) {
        size_t m = n - c0 < chunk ? n - c0 : chunk;
        int rc = s->eos_d->pressure(st, m, pa->rho + c0, pa->p + c0, pa->c + c0);
        if (rc != SPH2D_OK) {
#pragma omp critical(sph2d_eos_fail)
            if (status == SPH2D_OK)
                status = rc;
        }
    }
    if (status != SPH2D_OK)
        return sph2d_instance_fail(s->eos, status, "pressure", err);
    return SPH2D_OK;
}

/* Gathers the neighbours of particle a (at position i of the grid's sorted order) into
 * buf: those within the support but a itself, and for a boundary particle only fluid ones
 * (boundary-boundary pairs do not interact, SPHYSICS).  The scan reads the cell-sorted
 * positions and kinds contiguously and keeps a candidate branch-free (a rejected slot is
 * overwritten); only accepted ones go through the order indirection.  Inlined into each
 * clone of interact().  Returns the count, or -1 when the buffer cannot grow. */
static inline __attribute__((always_inline)) long gather(const sph2d_sim *s, size_t a, int32_t i,
                                                         sph2d_block_buf *buf)
{
    const sph2d_particles *pa = &s->pa;
    const sph2d_grid *g = &s->grid;
    const double xa = pa->x[a], ya = pa->y[a], sup2 = s->kt.support2;
    const double *xs = g->xs, *ys = g->ys;
    const uint8_t *ks = s->ks;
    const int fluid_a = pa->kind[a] == SPH2D_FLUID;
    int32_t lo[SPH2D_GRID_ROWS], hi[SPH2D_GRID_ROWS];
    int nr = sph2d_grid_near(g, xa, ya, lo, hi);
    size_t m = 0;
    for (int r = 0; r < nr; r++) {
        if (m + (size_t)(hi[r] - lo[r]) > buf->cap &&
            sph2d_block_buf_reserve(buf, m + (size_t)(hi[r] - lo[r])) != SPH2D_OK)
            return -1;
        for (int32_t k = lo[r]; k < hi[r]; k++) {
            double dx = xa - xs[k], dy = ya - ys[k];
            double r2 = dx * dx + dy * dy;
            buf->j[m] = k;
            buf->dx[m] = dx;
            buf->dy[m] = dy;
            buf->r2[m] = r2;
            m += (r2 < sup2) & (k != i) & (fluid_a | (ks[k] == SPH2D_FLUID));
        }
    }
    const double vxa = pa->vx[a], vya = pa->vy[a];
    for (size_t k = 0; k < m; k++) {
        int32_t b = g->order[buf->j[k]];
        buf->j[k] = b;
        buf->dvx[k] = vxa - pa->vx[b];
        buf->dvy[k] = vya - pa->vy[b];
        buf->rho_b[k] = pa->rho[b];
        buf->p_b[k] = pa->p[b];
        buf->c_b[k] = pa->c[b];
        buf->mass_b[k] = pa->mass[b];
        buf->kind_b[k] = pa->kind[b];
        buf->pr_b[k] = s->pr[b];
        buf->vol_b[k] = s->vol[b];
        buf->dmask[k] = (fluid_a && buf->kind_b[k] == SPH2D_FLUID) ? 1.0 : 0.0;
        buf->f[k] = sph2d_kt_f(&s->kt, sqrt(buf->r2[k]));
        buf->pi[k] = 0.0;
        buf->visc[k] = 0.0;
    }
    return (long)m;
}

/* What every particle's interaction needs besides the state: set once per evaluation. */
typedef struct force_consts {
    double h, eta2, gx, gy;
    double dcoef;    /* delta-SPH: 2 delta h c0 */
    double khx, khy; /* Fourtakas: -rho0 g / c0^2 (0 for Molteni) */
    int sigma, use_pairs;
    int adami; /* boundary_model adami: walls without continuity */
    const sph2d_rheology_plugin *rh;
    void *rst;
} force_consts;

/* Per-particle maxima for the time step. */
typedef struct force_max {
    double a2, v2, c, mu;
} force_max;

/* The interactions of particle a = order[i]: gather, rheology pair terms, then continuity and momentum.
 * Cloned for AVX2/FMA (x86-64-v3) and chosen at load time: the loops are the same code,
 * and one machine always runs the same clone, so results stay independent of the thread
 * count.  Returns SPH2D_OK, SPH2D_ERR_NOMEM or the plugin's status. */
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__) && !defined(__SANITIZE_ADDRESS__) && \
    !defined(SPH2D_NO_CLONES)
__attribute__((target_clones("arch=x86-64-v3", "default")))
#endif
static int interact(sph2d_sim *s, int32_t i, sph2d_block_buf *buf, const force_consts *K,
                    force_max *mx)
{
    sph2d_particles *pa = &s->pa;
    const size_t a = (size_t)s->grid.order[i];
    long m = gather(s, a, i, buf);
    if (m < 0)
        return SPH2D_ERR_NOMEM;
    const double h = K->h, eta2 = K->eta2, dcoef = K->dcoef, khx = K->khx, khy = K->khy;
    const int sigma = K->sigma;
    const double rho_a = pa->rho[a], p_a = pa->p[a];
    const int fluid_a = pa->kind[a] == SPH2D_FLUID;
    if (K->use_pairs && m > 0) {
        sph2d_pair_block blk = {SPH2D_HEADER(sph2d_pair_block),
                                (size_t)m,
                                h,
                                rho_a,
                                p_a,
                                pa->c[a],
                                pa->kind[a],
                                0,
                                buf->dx,
                                buf->dy,
                                buf->r2,
                                buf->dvx,
                                buf->dvy,
                                buf->rho_b,
                                buf->p_b,
                                buf->c_b,
                                buf->mass_b,
                                buf->f,
                                buf->kind_b};
        sph2d_pair_terms out = {SPH2D_HEADER(sph2d_pair_terms), buf->pi, buf->visc};
        int prc = K->rh->pair_terms(K->rst, &blk, &out);
        if (prc != SPH2D_OK)
            return prc;
    }
    /* Continuity and momentum, eq. 11-12 of Cebron & Sigrist in the sigma form:
     *   drho_a/dt = sum_b m_b v_ab.gradW / (rho_a^(sigma-2) rho_b^(2-sigma))
     *   dv_a/dt   = g - sum_b m_b (p_a/(rho_a^s rho_b^(2-s)) + p_b/(rho_a^(2-s) rho_b^s)
     *                              + Pi_ab) gradW + sum_b m_b visc_ab v_ab
     * sigma = 2: Monaghan (1992), pressure term p_a/rho_a^2 + p_b/rho_b^2;
     * sigma = 1: Colagrossi & Landrini (2003), (p_a + p_b)/(rho_a rho_b), continuity
     * rho_a sum_b V_b v_ab.gradW.  With pr = p/rho^2 (sigma = 2) or p (sigma = 1)
     * both pressure terms are (pr_a + pr_b) w_b, w_b = m_b or V_b / rho_a.
     * The sums run in a fixed order per particle (SIMD lanes included), so the
     * result does not depend on the thread count. */
    double drho = 0.0, ax = 0.0, ay = 0.0, mu_a = 0.0;
    const double *dx = buf->dx, *dy = buf->dy, *r2 = buf->r2, *dvx = buf->dvx;
    const double *dvy = buf->dvy, *rb = buf->rho_b, *mb = buf->mass_b, *prb = buf->pr_b;
    const double *vb = buf->vol_b, *dm = buf->dmask, *f = buf->f, *pi = buf->pi;
    const double *visc = buf->visc;
    const double pr_a = s->pr[a];
    /* weights on m_b and V_b: continuity m_b (sigma 2) or rho_a V_b (sigma 1),
     * pressure m_b (sigma 2) or V_b / rho_a (sigma 1) */
    const double cw_m = sigma == 2 ? 1.0 : 0.0, cw_v = sigma == 2 ? 0.0 : rho_a;
    const double pw_v = sigma == 2 ? 0.0 : 1.0 / rho_a;
#pragma omp simd reduction(+ : drho, ax, ay) reduction(max : mu_a)
    for (long k = 0; k < m; k++) {
        double vdotx = dvx[k] * dx[k] + dvy[k] * dy[k];
        double vgrad = vdotx * f[k]; /* v_ab . grad_a W_ab */
        double inv = 1.0 / (r2[k] + eta2);
        double rho_ba = rb[k] - rho_a - (khx * dx[k] + khy * dy[k]);
        drho += (cw_m * mb[k] + cw_v * vb[k]) * vgrad +
                dcoef * dm[k] * rho_ba * (-r2[k] * f[k]) * inv * vb[k];
        double coef = -((pr_a + prb[k]) * (cw_m * mb[k] + pw_v * vb[k]) + mb[k] * pi[k]) * f[k];
        ax += coef * dx[k] + mb[k] * visc[k] * dvx[k];
        ay += coef * dy[k] + mb[k] * visc[k] * dvy[k];
        double mu = h * fabs(vdotx) * inv;
        mu_a = mu > mu_a ? mu : mu_a;
    }
    pa->drho[a] = fluid_a || !K->adami ? drho : 0.0;
    pa->mumax[a] = mu_a;
    if (fluid_a) {
        ax += K->gx;
        ay += K->gy;
        double a2 = ax * ax + ay * ay, v2 = pa->vx[a] * pa->vx[a] + pa->vy[a] * pa->vy[a];
        mx->a2 = a2 > mx->a2 ? a2 : mx->a2;
        mx->v2 = v2 > mx->v2 ? v2 : mx->v2;
    }
    /* a boundary particle's acceleration is the fluid's reaction on it (per unit
     * mass): not integrated, but it closes the momentum balance and moves bodies */
    pa->ax[a] = ax;
    pa->ay[a] = ay;
    mx->c = pa->c[a] > mx->c ? pa->c[a] : mx->c;
    mx->mu = mu_a > mx->mu ? mu_a : mx->mu;
    return SPH2D_OK;
}

int sph2d_forces_compute(sph2d_sim *s, sph2d_error *err)
{
    sph2d_particles *pa = &s->pa;
    const size_t n = pa->n;
    /* every evaluation, the predictor's included: a bad state is named, not fed to plugins */
    int rc = sph2d_state_check(s, err);
    if (rc != SPH2D_OK)
        return rc;
    sph2d_grid_build(&s->grid, n, pa->x, pa->y);
    rc = sph2d_eos_update(s, err);
    if (rc != SPH2D_OK)
        return rc;
    /* Adami et al. (2012): the walls' p, rho and c from the fluid, replacing the EOS values
     * of their own (then unused) densities; the wall particles have no continuity equation */
    const int adami = s->prm.boundary_model == SPH2D_BOUNDARY_MODEL_ADAMI;
    if (adami && (rc = sph2d_boundary_adami(s, err)) != SPH2D_OK)
        return rc;
    const int sig = (int)s->prm.sigma;
#pragma omp parallel for schedule(static)
    for (size_t k = 0; k < n; k++) {
        double r = pa->rho[k];
        s->pr[k] = sig == 2 ? pa->p[k] / (r * r) : pa->p[k];
        s->vol[k] = pa->mass[k] / r;
        s->ks[k] = pa->kind[s->grid.order[k]];
    }

    force_consts K;
    K.h = s->prm.h;
    K.eta2 = 0.01 * K.h * K.h;
    K.gx = s->prm.gravity_x;
    K.gy = s->prm.gravity_y;
    /* delta-SPH (Molteni & Colagrossi 2009): D_a += delta h c0 sum_b psi_ab.grad_a W_ab V_b,
     * psi_ab = 2 (rho_b - rho_a) x_ba / |x_ab|^2 (with the eta^2 guard) */
    K.dcoef = 2.0 * s->prm.delta_sph * K.h * s->c0;
    /* Fourtakas et al. (2019): diffuse rho_ba - rho_ba^H, where the hydrostatic difference
     * rho_ba^H = (p_b^H - p_a^H) / c0^2 = -rho0 g.x_ab / c0^2 (linearised EOS at rho0) */
    const double kh = s->prm.delta_sph_variant == SPH2D_DELTA_FOURTAKAS ? -s->rho0 / (s->c0 * s->c0) : 0.0;
    K.khx = kh * K.gx;
    K.khy = kh * K.gy;
    K.sigma = sig;
    K.adami = adami;
    K.rh = s->rheo_d;
    K.rst = sph2d_instance_state(s->rheology);
    K.use_pairs = (s->caps.flags & SPH2D_RHEO_PAIR_TERMS) && K.rh->pair_terms != NULL;
    int status = SPH2D_OK;
    double amax = 0.0, cmax = 0.0, vmax = 0.0, mumax = 0.0;

#pragma omp parallel reduction(max : amax, cmax, vmax, mumax)
    {
        sph2d_block_buf *buf = &s->bufs[omp_get_thread_num()];
        force_max mx = {0.0, 0.0, 0.0, 0.0};
        /* particles in the grid's order: neighbours' data stays in cache from one to the next */
#pragma omp for schedule(static)
        for (size_t i = 0; i < n; i++) {
            int prc = interact(s, (int32_t)i, buf, &K, &mx);
            if (prc != SPH2D_OK) {
#pragma omp critical(sph2d_forces_fail)
                if (status == SPH2D_OK)
                    status = prc;
            }
        }
        amax = mx.a2, vmax = mx.v2, cmax = mx.c, mumax = mx.mu;
    }
    if (status == SPH2D_ERR_NOMEM)
        return sph2d_error_set(err, SPH2D_ERR_NOMEM, "neighbour buffers: out of memory");
    if (status != SPH2D_OK)
        return sph2d_instance_fail(s->rheology, status, "pair_terms", err);
    s->amax = sqrt(amax);
    s->vmax = sqrt(vmax);
    s->cmax = cmax;
    s->mumax = mumax;
    return SPH2D_OK;
}

double sph2d_time_step(const sph2d_sim *s)
{
    if (s->prm.dt_fixed > 0.0)
        return s->prm.dt_fixed;
    const double h = s->prm.h;
    /* Monaghan & Kos (1999), as in SPHYSICS/DualSPHysics: the force limit sqrt(h/|a|) and
     * the acoustic-viscous limit h/(c + v + max mu); Morris et al. (1997) for viscosity. */
    double dt_f = s->amax > 0.0 ? sqrt(h / s->amax) : INFINITY;
    double dt_c = h / (s->cmax + s->vmax + s->mumax);
    double dt = s->prm.cfl * (dt_f < dt_c ? dt_f : dt_c);
    if (s->caps.max_kinematic_viscosity > 0.0) {
        double dt_v = 0.125 * h * h / s->caps.max_kinematic_viscosity;
        dt = dt_v < dt ? dt_v : dt;
    }
    return dt;
}

void sph2d_shepard_filter(sph2d_sim *s)
{
    /* rho_a = sum_b m_b W_ab / sum_b (m_b / rho_b) W_ab over fluid b, self included: a
     * zeroth-order kernel correction that removes the density noise of WCSPH. */
    sph2d_particles *pa = &s->pa;
    const sph2d_grid *g = &s->grid;
    const size_t n = pa->n;
    const double sup2 = s->kt.support2, w0 = s->kt.w[0];
    double *out = s->scratch;
#pragma omp parallel for schedule(static)
    for (size_t a = 0; a < n; a++) {
        out[a] = pa->rho[a];
        if (pa->kind[a] != SPH2D_FLUID)
            continue;
        double num = pa->mass[a] * w0, den = pa->mass[a] / pa->rho[a] * w0;
        int32_t lo[SPH2D_GRID_ROWS], hi[SPH2D_GRID_ROWS];
        int nr = sph2d_grid_near(g, pa->x[a], pa->y[a], lo, hi);
        for (int r = 0; r < nr; r++) {
            for (int32_t k = lo[r]; k < hi[r]; k++) {
                int32_t b = g->order[k];
                double dx = pa->x[a] - pa->x[b], dy = pa->y[a] - pa->y[b];
                double r2 = dx * dx + dy * dy;
                if (r2 >= sup2 || (size_t)b == a || pa->kind[b] != SPH2D_FLUID)
                    continue;
                double w = sph2d_kt_w(&s->kt, sqrt(r2));
                num += pa->mass[b] * w;
                den += pa->mass[b] / pa->rho[b] * w;
            }
        }
        out[a] = num / den;
    }
    memcpy(pa->rho, out, n * sizeof *out);
}
