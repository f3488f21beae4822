/* The pair loop of a force evaluation (pair_loop.c), shared with its caller forces.c.
 * Not part of the public API. */
#ifndef SPH2D_PAIR_LOOP_H
#define SPH2D_PAIR_LOOP_H

#include "sim.h"

/* What every particle's interaction needs besides the state: set once per evaluation. */
struct sph2d_force_consts {
    double h, eta2, gx, gy;
    double dcoef;    /* delta-SPH: 2 delta h c0 */
    double khx, khy; /* Fourtakas: -rho0 g / c0^2 (0 for Molteni) */
    const double *grx, *gry; /* Antuono: the renormalised density gradients (NULL otherwise) */
    int sigma, use_pairs;
    int walls_extrapolated; /* boundary_model adami or mdbc: walls without continuity */
    int wall_viscosity;     /* 0: no rheology pair terms between fluid and walls (free slip) */
    int energy;             /* 1: the pair terms' power on each particle, into s->scratch */
    const sph2d_rheology_functions *rh;
    void *rst;
};

/* Maxima over particles for the time step: |a|^2 and |v|^2 of fluid particles, c, mu. */
struct sph2d_force_max {
    double a2, v2, c, mu;
};

/* The same source compiled for the baseline ISA and, on x86-64 with GCC, once more for
 * x86-64-v3 (AVX2, FMA) by pair_loop_v3.c: a simulation picks one when it is created
 * (sph2d_pair_loop_select), so its results do not depend on the thread count.  Sanitizer
 * builds and -DSPH2D_NO_CLONES (A/B runs) have the baseline only. */
int sph2d_pair_loop_base(sph2d_sim *s, int32_t i0, int32_t i1, sph2d_block_buf *buf,
                         const sph2d_force_consts *K, sph2d_force_max *mx);
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__) && \
    !defined(__SANITIZE_ADDRESS__) && !defined(SPH2D_NO_CLONES)
#define SPH2D_PAIR_LOOP_V3 1
int sph2d_pair_loop_v3(sph2d_sim *s, int32_t i0, int32_t i1, sph2d_block_buf *buf,
                       const sph2d_force_consts *K, sph2d_force_max *mx);
#endif

#endif
