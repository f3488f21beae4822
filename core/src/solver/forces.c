/* The particle interactions: continuity and momentum in the sigma form, delta-SPH, Shepard. */
#include <limits.h>
#include <math.h>
#include <stdio.h>
#include <omp.h>
#include <stdlib.h>
#include <string.h>

#include "bodies.h"
#include "pair_loop.h"

int sph2d_block_buf_reserve(sph2d_block_buf *b, size_t cap)
{
    if (cap <= b->cap)
        return SPH2D_OK;
    size_t c = b->cap ? b->cap : 64;
    while (c < cap)
        c *= 2;
    int bad = 0;
    /* Each thread's arrays start on a cache line of their own and end on one (the block is
     * filled anew for every particle, so nothing is copied): two threads never write the
     * same line, whatever the heap's layout. */
#define GROW(f)                                                                                 \
    {                                                                                           \
        size_t bytes = (c * sizeof *b->f + 63) & ~(size_t)63;                                   \
        void *p = NULL;                                                                         \
        if (posix_memalign(&p, 64, bytes) == 0) {                                               \
            free(b->f);                                                                         \
            b->f = p;                                                                           \
        } else                                                                                  \
            bad = 1;                                                                            \
    }
    GROW(j) GROW(dx) GROW(dy) GROW(r2) GROW(dvx) GROW(dvy) GROW(rho_b) GROW(p_b) GROW(c_b)
    GROW(mass_b) GROW(f) GROW(pi) GROW(visc) GROW(pr_b) GROW(vol_b) GROW(dmask) GROW(kind_b)
    GROW(material_b)
#undef GROW
    if (bad)
        return SPH2D_ERR_NOMEM;
    memset(b->material_b, 0, c * sizeof *b->material_b); /* every particle is of material 0 */
    b->cap = c;
    return SPH2D_OK;
}

void sph2d_block_buf_free(sph2d_block_buf *b)
{
    free(b->j), free(b->dx), free(b->dy), free(b->r2), free(b->dvx), free(b->dvy);
    free(b->rho_b), free(b->p_b), free(b->c_b), free(b->mass_b), free(b->f), free(b->pi);
    free(b->visc), free(b->pr_b), free(b->vol_b), free(b->dmask), free(b->kind_b);
    free(b->material_b);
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
        const sph2d_eos_block blk = sph2d_eos_block_of(m, pa->rho + c0);
        int rc = s->eos_d->pressure(st, &blk, pa->p + c0, pa->c + c0);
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

/* Boundary particles are handed to the EOS in batches of at most this many. */
#define WALL_CHUNK 256

int sph2d_eos_walls(sph2d_sim *s, int from_pressure, const char *wall, sph2d_error *err)
{
    sph2d_particles *pa = &s->pa;
    const size_t n = pa->n;
    void *st = sph2d_instance_state(s->eos);
    const sph2d_eos_functions *eos = s->eos_d;
    int status = SPH2D_OK;
    const char *failed = "pressure"; /* the EOS call that failed first */
    /* the boundary particles of each slice of the storage are packed into one batch (the calls
     * are elementwise, hence thread-safe and independent of the batching) */
#pragma omp parallel for schedule(static)
    for (size_t c0 = 0; c0 < n; c0 += WALL_CHUNK) {
        size_t c1 = n - c0 < WALL_CHUNK ? n : c0 + WALL_CHUNK, m = 0;
        size_t idx[WALL_CHUNK];
        double pb[WALL_CHUNK], rb[WALL_CHUNK], cb[WALL_CHUNK];
        for (size_t k = c0; k < c1; k++)
            if (pa->kind[k] == SPH2D_BOUNDARY) {
                idx[m] = k;
                pb[m] = pa->p[k];
                rb[m++] = pa->rho[k];
            }
        if (m == 0)
            continue;
        const sph2d_eos_block pblk = sph2d_eos_block_of(m, pb), rblk = sph2d_eos_block_of(m, rb);
        int rc = from_pressure ? eos->density(st, &pblk, rb) : SPH2D_OK;
        const char *what = "density";
        /* from the pressure, p stays the given value (p(rho) equals it up to round-off) */
        double pq[WALL_CHUNK];
        if (rc == SPH2D_OK) {
            rc = eos->pressure(st, &rblk, from_pressure ? pq : pb, cb);
            what = "pressure";
        }
        if (rc != SPH2D_OK) {
#pragma omp critical(sph2d_walls_fail)
            if (status == SPH2D_OK) {
                status = rc;
                failed = what;
            }
            continue;
        }
        for (size_t i = 0; i < m; i++) {
            pa->rho[idx[i]] = rb[i];
            pa->p[idx[i]] = pb[i];
            pa->c[idx[i]] = cb[i];
        }
    }
    if (status != SPH2D_OK) {
        char call[64];
        snprintf(call, sizeof call, "%s (%s)", failed, wall);
        return sph2d_instance_fail(s->eos, status, call, err);
    }
    return SPH2D_OK;
}

/* (An x86-64-v4 build, AVX-512 with 8-wide compress stores in the scan, was measured slower
 * here: 2.33e6 against 2.70e6 particle-steps/s at 1 thread, best of 3 alternating runs.) */
int sph2d_pair_loop_select(sph2d_pair_loop_fn *out, sph2d_error *err)
{
    const char *want = getenv("SPH2D_PAIR_LOOP");
    if (want && strcmp(want, "base") == 0) {
        *out = sph2d_pair_loop_base;
        return SPH2D_OK;
    }
    *out = sph2d_pair_loop_base;
#ifdef SPH2D_PAIR_LOOP_V3
    __builtin_cpu_init();
    if (__builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma") &&
        __builtin_cpu_supports("bmi2"))
        *out = sph2d_pair_loop_v3;
#endif
    /* a misspelt value would otherwise run another build than the one asked for, unsaid */
    if (want && *want != '\0')
        return sph2d_error_set(err, SPH2D_ERR_INPUT, "SPH2D_PAIR_LOOP in the environment takes "
                               "'base' (the baseline build of the pair loop), or nothing (the "
                               "widest build this CPU runs); it is '%s'", want);
    return SPH2D_OK;
}

const char *sph2d_pair_loop_build(void)
{
    sph2d_pair_loop_fn f;
    sph2d_pair_loop_select(&f, NULL);
    return f == sph2d_pair_loop_base ? "baseline" : "x86-64-v3";
}

/* Particles per work item of the pair loop: small enough that the two halves of a tank
 * (bottom rows dense, top rows sparse) spread over the threads, large enough that the
 * neighbours' data stays in cache from one particle to the next. */
#define PAIR_CHUNK 256

int sph2d_forces_compute(sph2d_sim *s, sph2d_error *err)
{
    sph2d_particles *pa = &s->pa;
    const size_t n = pa->n;
    /* every evaluation, the predictor's included: a bad state is named, not fed to plugins */
    int rc = s->state_checked ? SPH2D_OK : sph2d_state_check(s, err);
    s->state_checked = 0;
    if (rc != SPH2D_OK)
        return rc;
    if (!s->grid_fresh)
        sph2d_grid_build(&s->grid, n, pa->x, pa->y);
    s->grid_fresh = 0;
    rc = sph2d_eos_update(s, err);
    if (rc != SPH2D_OK)
        return rc;
    /* Adami et al. (2012): the walls' p, rho and c from the fluid, replacing the EOS values
     * of their own (then unused) densities; the wall particles have no continuity equation */
    const int adami = s->prm.boundary_model == SPH2D_BOUNDARY_MODEL_ADAMI;
    if (adami && (rc = sph2d_boundary_adami(s, err)) != SPH2D_OK)
        return rc;
    /* English et al. (2021): the walls' rho, p and c extrapolated from the fluid at their
     * ghost nodes; no continuity equation for them either */
    const int mdbc = s->prm.boundary_model == SPH2D_BOUNDARY_MODEL_MDBC;
    if (mdbc && (rc = sph2d_boundary_mdbc(s, err)) != SPH2D_OK)
        return rc;
    const int sig = (int)s->prm.sigma;
    long bad = LONG_MAX; /* the first particle whose EOS state is not finite (storage order) */
#pragma omp parallel for schedule(static) reduction(min : bad)
    for (size_t k = 0; k < n; k++) {
        double r = pa->rho[k];
        s->pr[k] = sig == 2 ? pa->p[k] / (r * r) : pa->p[k];
        s->vol[k] = pa->mass[k] / r;
        s->ks[k] = pa->kind[s->grid.order[k]];
        if (!(isfinite(pa->p[k]) && isfinite(pa->c[k]) && isfinite(r)) && (long)k < bad)
            bad = (long)k;
    }
    if (bad != LONG_MAX) /* before a non-finite state reaches any force */
        return sph2d_eos_state_refused(s, (size_t)bad, err);

    sph2d_force_consts K;
    K.h = s->prm.h;
    K.eta2 = 0.01 * K.h * K.h;
    K.gx = s->prm.gravity_x;
    K.gy = s->prm.gravity_y;
    /* delta-SPH (Molteni & Colagrossi 2009): D_a += delta h c0 sum_b psi_ab.grad_a W_ab V_b,
     * psi_ab = 2 (rho_b - rho_a) x_ba / |x_ab|^2 (with the eta^2 guard); the Fourtakas and
     * Antuono variants take a part out of psi_ab, below */
    K.dcoef = 2.0 * s->prm.delta_sph * K.h * s->c0;
    /* Fourtakas et al. (2019): diffuse rho_ba - rho_ba^H, where the hydrostatic difference
     * rho_ba^H = (p_b^H - p_a^H) / c0^2 = -rho0 g.x_ab / c0^2 (linearised EOS at rho0) */
    const double kh = s->prm.delta_sph_variant == SPH2D_DELTA_FOURTAKAS ? -s->rho0 / (s->c0 * s->c0) : 0.0;
    K.khx = kh * K.gx;
    K.khy = kh * K.gy;
    /* Antuono et al. (2010): psi_ab less the renormalised gradients <grad rho>_a + <grad rho>_b */
    const int antuono = s->prm.delta_sph_variant == SPH2D_DELTA_ANTUONO && s->prm.delta_sph > 0.0;
    if (antuono)
        sph2d_delta_gradient(s);
    K.grx = antuono ? s->grx : NULL;
    K.gry = antuono ? s->gry : NULL;
    K.sigma = sig;
    K.walls_extrapolated = adami || mdbc; /* walls without a continuity equation */
    K.wall_viscosity = s->prm.wall_viscosity != 0;
    K.energy = s->prm.energy_work != 0;
    K.rh = s->rheo_d;
    K.rst = sph2d_instance_state(s->rheology);
    K.use_pairs = (s->caps.flags & SPH2D_RHEO_PAIR_TERMS) && K.rh->pair_terms != NULL;
    const sph2d_pair_loop_fn run = s->pair_loop;
    int status = SPH2D_OK;
    double amax = 0.0, cmax = 0.0, vmax = 0.0, mumax = 0.0;
    const long nchunks = ((long)n + PAIR_CHUNK - 1) / PAIR_CHUNK;

#pragma omp parallel reduction(max : amax, cmax, vmax, mumax)
    {
        sph2d_block_buf *buf = &s->bufs[omp_get_thread_num()];
        sph2d_force_max mx = {0.0, 0.0, 0.0, 0.0};
        /* particles in the grid's order: neighbours' data stays in cache from one to the next */
#pragma omp for schedule(static)
        for (long ch = 0; ch < nchunks; ch++) {
            int32_t i0 = (int32_t)(ch * PAIR_CHUNK);
            int32_t i1 = (size_t)i0 + PAIR_CHUNK < n ? i0 + PAIR_CHUNK : (int32_t)n;
            int prc = run(s, i0, i1, buf, &K, &mx);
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
    /* the power of the pair terms (artificial viscosity, viscous laws) on all particles,
     * sum_a m_a v_a . a_a^visc: their dissipation, the energy bookkeeping's; a serial sum in
     * storage order, the same on any thread count */
    double pw = 0.0;
    for (size_t k = 0; K.energy && k < n; k++)
        pw += s->scratch[k];
    s->visc_power = pw;
    s->amax = sqrt(amax);
    s->vmax = sqrt(vmax);
    double vb = sph2d_bodies_vmax(s); /* a body's particles move through the fluid too */
    s->vmax = vb > s->vmax ? vb : s->vmax;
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
