/* The pair loop of a force evaluation: each particle's neighbours gathered into a pair
 * block, the rheology plugin's pair terms on it, then continuity and momentum (eq. 11-12
 * of Cebron & Sigrist in the sigma form) and delta-SPH.  Gather style: a particle sums its
 * own neighbours in a fixed order and writes only its own results, so the state does not
 * depend on the thread count.  Compiled twice (pair_loop.h): the helpers below take
 * restrict parameters so that their loops vectorise. */
#include <math.h>
#if defined(__AVX2__)
#include <immintrin.h>
#endif

#include "pair_loop.h"

#ifndef SPH2D_PAIR_LOOP_NAME
#define SPH2D_PAIR_LOOP_NAME sph2d_pair_loop_base
#endif

#define INLINE static inline __attribute__((always_inline))

/* Compaction tables: for the 4-bit mask of the accepted lanes of a block of 4
 * candidates, those lanes in order (padded with 0), and their count. */
static const int32_t lane_lut[16][4] = {
    {0, 0, 0, 0}, {0, 0, 0, 0}, {1, 0, 0, 0}, {0, 1, 0, 0}, {2, 0, 0, 0}, {0, 2, 0, 0}, {1, 2, 0, 0}, {0, 1, 2, 0},
    {3, 0, 0, 0}, {0, 3, 0, 0}, {1, 3, 0, 0}, {0, 1, 3, 0}, {2, 3, 0, 0}, {0, 2, 3, 0}, {1, 2, 3, 0}, {0, 1, 2, 3}};
static const uint8_t lane_count[16] = {0, 1, 1, 2, 1, 2, 2, 3, 1, 2, 2, 3, 2, 3, 3, 4};

/* The scan's block of candidates. */
#define SCAN_W 4

/* Appends to bj (from m on) the sorted indices k in [lo, hi), k != skip, with
 * |x_k - (xa, ya)|^2 < sup2 and, when fluid_only, ks[k] fluid; returns the new count.
 * SCAN_W candidates at a time: their squared distances, the mask of the accepted ones,
 * then the accepted indices stored through lane_lut with one 4-wide store (bj needs 3
 * slots of slack).  Reads up to SCAN_W - 1 entries past hi (SPH2D_SCAN_PAD); lanes past hi
 * are masked off.  The squared distance is
 * dx*dx + dy*dy, rounded as in fill_block. */
INLINE size_t scan_row(int32_t lo, int32_t hi, const double *restrict xs,
                       const double *restrict ys, const uint8_t *restrict ks, double xa,
                       double ya, double sup2, int32_t skip, int fluid_only,
                       int32_t *restrict bj, size_t m)
{
#if defined(__AVX2__)
    const __m256d vxa = _mm256_set1_pd(xa), vya = _mm256_set1_pd(ya);
    const __m256d vsup2 = _mm256_set1_pd(sup2);
#endif
    for (int32_t k0 = lo; k0 < hi; k0 += SCAN_W) {
        unsigned mask = 0;
#if defined(__AVX2__)
        __m256d dx = _mm256_sub_pd(vxa, _mm256_loadu_pd(xs + k0));
        __m256d dy = _mm256_sub_pd(vya, _mm256_loadu_pd(ys + k0));
        __m256d r2 = _mm256_add_pd(_mm256_mul_pd(dx, dx), _mm256_mul_pd(dy, dy));
        mask = (unsigned)_mm256_movemask_pd(_mm256_cmp_pd(r2, vsup2, _CMP_LT_OQ));
#else
        for (int j = 0; j < SCAN_W; j++) {
            double dx = xa - xs[k0 + j], dy = ya - ys[k0 + j];
            mask |= (unsigned)(dx * dx + dy * dy < sup2) << j;
        }
#endif
        int32_t rem = hi - k0;
        if (rem < SCAN_W)
            mask &= (1u << rem) - 1u;
        unsigned sk = (unsigned)(skip - k0);
        if (sk < (unsigned)SCAN_W)
            mask &= ~(1u << sk);
        if (fluid_only) {
            unsigned fm = 0;
            for (int j = 0; j < SCAN_W; j++)
                fm |= (unsigned)(ks[k0 + j] == SPH2D_FLUID) << j;
            mask &= fm;
        }
        const int32_t *lanes = lane_lut[mask];
        for (int j = 0; j < 4; j++)
            bj[m + (size_t)j] = k0 + lanes[j];
        m += lane_count[mask];
    }
    return m;
}

/* The neighbours' kinds and the delta-SPH mask (1 for a fluid-fluid pair). */
INLINE void fill_kinds(size_t m, const int32_t *restrict bj, const uint8_t *restrict ks,
                       int fluid_a, uint8_t *restrict kb, double *restrict dm)
{
    for (size_t q = 0; q < m; q++) {
        uint8_t kk = ks[bj[q]];
        kb[q] = kk;
        dm[q] = fluid_a && kk == SPH2D_FLUID ? 1.0 : 0.0;
    }
}

/* The pair block's per-neighbour arrays, through the sorted-to-storage indirection. */
INLINE void fill_block(size_t m, const int32_t *restrict bj, const int32_t *restrict order,
                       const double *restrict xs, const double *restrict ys,
                       const double *restrict vx, const double *restrict vy,
                       const double *restrict rho, const double *restrict p,
                       const double *restrict c, const double *restrict mass,
                       const double *restrict pr, const double *restrict vol, double xa,
                       double ya, double vxa, double vya, const double *restrict ftab,
                       double inv_hdq, double tab_n, double *restrict bdx,
                       double *restrict bdy, double *restrict br2, double *restrict bdvx,
                       double *restrict bdvy, double *restrict brho, double *restrict bp,
                       double *restrict bc, double *restrict bm, double *restrict bpr,
                       double *restrict bvol, double *restrict bf, double *restrict bpi,
                       double *restrict bvisc)
{
    for (size_t q = 0; q < m; q++) {
        int32_t k = bj[q], b = order[k];
        double dx = xa - xs[k], dy = ya - ys[k], r2 = dx * dx + dy * dy;
        bdx[q] = dx;
        bdy[q] = dy;
        br2[q] = r2;
        bdvx[q] = vxa - vx[b];
        bdvy[q] = vya - vy[b];
        brho[q] = rho[b];
        bp[q] = p[b];
        bc[q] = c[b];
        bm[q] = mass[b];
        bpr[q] = pr[b];
        bvol[q] = vol[b];
        /* F(r): sph2d_kt_interp written out, as GCC 12 vectorises this loop only so (a
         * kernel with a slope at q = 0 adds its singular part after: add_singular) */
        double u = sqrt(r2) * inv_hdq;
        u = u < tab_n ? u : tab_n;
        int t = (int)u;
        double w = u - (double)t;
        bf[q] = ftab[t] + w * (ftab[t + 1] - ftab[t]);
        bpi[q] = 0.0;
        bvisc[q] = 0.0;
    }
}

/* The singular part of F, sing / r (sim.h, sph2d_kernel_table), for a kernel with a slope
 * at q = 0: a pass of its own, so that the smooth kernels' loop above stays as it was. */
INLINE void add_singular(size_t m, const double *restrict br2, double *restrict bf, double sing,
                         double rfloor)
{
    for (size_t q = 0; q < m; q++) {
        double r = sqrt(br2[q]);
        bf[q] += sing / (r > rfloor ? r : rfloor);
    }
}

/* Gathers the neighbours of particle a (at position i of the grid's sorted order) into
 * buf: those within the support but a itself, and for a boundary particle only fluid
 * ones.  Three passes: the squared distances of all the stencil's candidates (contiguous
 * per row of cells), the compaction of the accepted sorted indices, then the block's
 * arrays.  Returns the count, or -1 when the buffer cannot grow. */
INLINE long gather(const sph2d_sim *s, size_t a, int32_t i, sph2d_block_buf *buf)
{
    const sph2d_particles *pa = &s->pa;
    const sph2d_grid *g = &s->grid;
    const double xa = pa->x[a], ya = pa->y[a], sup2 = s->kt.support2;
    const int fluid_a = pa->kind[a] == SPH2D_FLUID;
    int32_t lo[SPH2D_GRID_ROWS], hi[SPH2D_GRID_ROWS];
    int nr = sph2d_grid_near(g, xa, ya, lo, hi);
    size_t nc = 3; /* the scan's slack */
    for (int r = 0; r < nr; r++)
        nc += (size_t)(hi[r] - lo[r]);
    if (nc > buf->cap && sph2d_block_buf_reserve(buf, nc) != SPH2D_OK)
        return -1;
    /* a itself is skipped by index for a fluid a, by the kind test for a boundary one */
    const int32_t skip = fluid_a ? i : -1;
    size_t m = 0;
    for (int r = 0; r < nr; r++)
        m = scan_row(lo[r], hi[r], g->xs, g->ys, s->ks, xa, ya, sup2, skip, !fluid_a, buf->j, m);
    fill_kinds(m, buf->j, s->ks, fluid_a, buf->kind_b, buf->dmask);
    const sph2d_kernel_table *kt = &s->kt;
    fill_block(m, buf->j, g->order, g->xs, g->ys, pa->vx, pa->vy, pa->rho, pa->p, pa->c,
               pa->mass, s->pr, s->vol, xa, ya, pa->vx[a], pa->vy[a], kt->f, kt->inv_hdq,
               (double)kt->n, buf->dx, buf->dy, buf->r2, buf->dvx, buf->dvy, buf->rho_b,
               buf->p_b, buf->c_b, buf->mass_b, buf->pr_b, buf->vol_b, buf->f, buf->pi,
               buf->visc);
    if (kt->sing != 0.0)
        add_singular(m, buf->r2, buf->f, kt->sing, kt->rfloor);
    return (long)m;
}

/* Sums over a's m neighbours in buf.  Continuity and momentum, eq. 11-12 of Cebron &
 * Sigrist in the sigma form:
 *   drho_a/dt = sum_b m_b v_ab.gradW / (rho_a^(sigma-2) rho_b^(2-sigma))
 *   dv_a/dt   = g - sum_b m_b (p_a/(rho_a^s rho_b^(2-s)) + p_b/(rho_a^(2-s) rho_b^s)
 *                              + Pi_ab) gradW + sum_b m_b visc_ab v_ab
 * sigma = 2: Monaghan (1992), pressure term p_a/rho_a^2 + p_b/rho_b^2; sigma = 1:
 * Colagrossi & Landrini (2003), (p_a + p_b)/(rho_a rho_b), continuity
 * rho_a sum_b V_b v_ab.gradW.  With pr = p/rho^2 (sigma = 2) or p (sigma = 1) both pressure
 * terms are (pr_a + pr_b) w_b, w_b = m_b or V_b / rho_a.  Delta-SPH (Molteni & Colagrossi
 * 2009): D_a += delta h c0 sum_b psi_ab.grad_a W_ab V_b, psi_ab = 2 (rho_b - rho_a) x_ba /
 * (|x_ab|^2 + eta^2), minus the hydrostatic difference for Fourtakas et al. (2019).  The
 * sums run in a fixed order per particle (SIMD lanes included). */
typedef struct sums {
    double drho, ax, ay, mu;
    double pw; /* v_a . (the pair terms' acceleration of a): their power per unit mass on a */
} sums;

INLINE sums pair_sums(long m, const double *restrict dx, const double *restrict dy,
                      const double *restrict r2, const double *restrict dvx,
                      const double *restrict dvy, const double *restrict rb,
                      const double *restrict mb, const double *restrict prb,
                      const double *restrict vb, const double *restrict dm,
                      const double *restrict f, const double *restrict pi,
                      const double *restrict visc, double rho_a, double pr_a, double vxa,
                      double vya, const int energy, const sph2d_force_consts *K)
{
    const double h = K->h, eta2 = K->eta2, dcoef = K->dcoef, khx = K->khx, khy = K->khy;
    /* weights on m_b and V_b: continuity m_b (sigma 2) or rho_a V_b (sigma 1), pressure
     * m_b (sigma 2) or V_b / rho_a (sigma 1) */
    const int sigma2 = K->sigma == 2;
    const double cw_m = sigma2 ? 1.0 : 0.0, cw_v = sigma2 ? 0.0 : rho_a;
    const double pw_v = sigma2 ? 0.0 : 1.0 / rho_a;
    double drho = 0.0, ax = 0.0, ay = 0.0, mu_a = 0.0, pw = 0.0;
#pragma omp simd reduction(+ : drho, ax, ay, pw) reduction(max : mu_a)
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
        /* the pair terms alone (Pi_ab and visc_ab), dotted with v_a: summed over every
         * particle, m_a times this is the power of the viscous forces, <= 0 for Pi_ab
         * (energy is a constant at each call: the compiler builds the loop with and without) */
        if (energy)
            pw += -mb[k] * pi[k] * f[k] * (vxa * dx[k] + vya * dy[k]) +
                  mb[k] * visc[k] * (vxa * dvx[k] + vya * dvy[k]);
        double mu = h * fabs(vdotx) * inv;
        mu_a = mu > mu_a ? mu : mu_a;
    }
    return (sums){drho, ax, ay, mu_a, pw};
}

/* Antuono et al. (2010) (delta_gradient.c): the part of delta-SPH's psi_ab that the renormalised
 * gradients take out, sum_b dmask_b (<grad rho>_a + <grad rho>_b) . grad_a W_ab V_b, with
 * grad_a W_ab = x_ab F: for a linear density field it cancels the Molteni & Colagrossi term
 * pair by pair (up to the eta^2 guard), so only the second-order part of rho is diffused. */
INLINE double antuono_sum(long m, const int32_t *restrict bj, const int32_t *restrict order,
                          const double *restrict dx, const double *restrict dy,
                          const double *restrict vb, const double *restrict dm,
                          const double *restrict f, double gxa, double gya,
                          const double *restrict grx, const double *restrict gry)
{
    double sum = 0.0;
    for (long k = 0; k < m; k++) {
        int32_t b = order[bj[k]];
        sum += dm[k] * f[k] * vb[k] * ((gxa + grx[b]) * dx[k] + (gya + gry[b]) * dy[k]);
    }
    return sum;
}

/* The interactions of particle a = order[i]. */
INLINE int interact(sph2d_sim *s, int32_t i, sph2d_block_buf *buf, const sph2d_force_consts *K,
                    sph2d_force_max *mx)
{
    sph2d_particles *pa = &s->pa;
    const size_t a = (size_t)s->grid.order[i];
    long m = gather(s, a, i, buf);
    if (m < 0)
        return SPH2D_ERR_NOMEM;
    const double rho_a = pa->rho[a];
    const int fluid_a = pa->kind[a] == SPH2D_FLUID;
    if (K->use_pairs && m > 0) {
        sph2d_pair_block blk = {SPH2D_HEADER(sph2d_pair_block),
                                (size_t)m,
                                K->h,
                                rho_a,
                                pa->p[a],
                                pa->c[a],
                                pa->kind[a],
                                0, /* material_a: the one material */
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
                                buf->kind_b,
                                buf->material_b};
        sph2d_pair_terms out = {SPH2D_HEADER(sph2d_pair_terms), buf->pi, buf->visc};
        int prc = K->rh->pair_terms(K->rst, &blk, &out);
        if (prc != SPH2D_OK)
            return prc;
        /* free-slip walls (wall_viscosity = 0): the pair terms act between fluid particles
         * only, dmask being 1 exactly for fluid-fluid pairs; a wall then acts on the fluid
         * through pressure alone, both ways (the wall's reaction loses them too) */
        if (!K->wall_viscosity)
            for (long q = 0; q < m; q++) {
                buf->pi[q] *= buf->dmask[q];
                buf->visc[q] *= buf->dmask[q];
            }
    }
#define PAIR_SUMS(energy)                                                                   \
    pair_sums(m, buf->dx, buf->dy, buf->r2, buf->dvx, buf->dvy, buf->rho_b, buf->mass_b,     \
              buf->pr_b, buf->vol_b, buf->dmask, buf->f, buf->pi, buf->visc, rho_a, s->pr[a], \
              pa->vx[a], pa->vy[a], energy, K)
    sums S = K->energy ? PAIR_SUMS(1) : PAIR_SUMS(0);
#undef PAIR_SUMS
    if (K->grx != NULL && fluid_a)
        S.drho -= antuono_sum(m, buf->j, s->grid.order, buf->dx, buf->dy, buf->vol_b, buf->dmask,
                              buf->f, K->grx[a], K->gry[a], K->grx, K->gry) *
                  (0.5 * K->dcoef);
    pa->drho[a] = fluid_a || !K->walls_extrapolated ? S.drho : 0.0;
    pa->mumax[a] = S.mu;
    if (K->energy)
        s->scratch[a] = pa->mass[a] * S.pw; /* summed in a fixed order by sph2d_forces_compute */
    double ax = S.ax, ay = S.ay;
    if (fluid_a) {
        ax += K->gx;
        ay += K->gy;
        double a2 = ax * ax + ay * ay, v2 = pa->vx[a] * pa->vx[a] + pa->vy[a] * pa->vy[a];
        mx->a2 = a2 > mx->a2 ? a2 : mx->a2;
        mx->v2 = v2 > mx->v2 ? v2 : mx->v2;
    }
    /* a boundary particle's acceleration is the fluid's reaction on it (per unit mass):
     * not integrated, but it closes the momentum balance and moves bodies */
    pa->ax[a] = ax;
    pa->ay[a] = ay;
    mx->c = pa->c[a] > mx->c ? pa->c[a] : mx->c;
    mx->mu = S.mu > mx->mu ? S.mu : mx->mu;
    return SPH2D_OK;
}

int SPH2D_PAIR_LOOP_NAME(sph2d_sim *s, int32_t i0, int32_t i1, sph2d_block_buf *buf,
                         const sph2d_force_consts *K, sph2d_force_max *mx)
{
    for (int32_t i = i0; i < i1; i++) {
        int rc = interact(s, i, buf, K, mx);
        if (rc != SPH2D_OK)
            return rc;
    }
    return SPH2D_OK;
}
