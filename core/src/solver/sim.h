/* Internal state of a simulation, shared by the solver modules (not part of the public API). */
#ifndef SPH2D_SIM_H
#define SPH2D_SIM_H

#include <stddef.h>
#include <stdint.h>

#include "sph2d/sph2d.h"
#include "contact.h"

/* The block of an EOS call on n values `in` (densities for pressure(), pressures for
 * density()): the case has one material today, index 0. */
static inline sph2d_eos_block sph2d_eos_block_of(size_t n, const double *in)
{
    sph2d_eos_block b = {SPH2D_HEADER(sph2d_eos_block), n, 0, in};
    return b;
}

/* The kernel sampled once into tables that the inner loop interpolates linearly in q. */
typedef struct sph2d_kernel_table {
    double h;        /* smoothing length [m] */
    double qmax;     /* support in units of h [1] */
    double support;  /* qmax h [m] */
    double support2; /* support^2 [m^2] */
    double inv_dq;   /* table points per unit q */
    double inv_hdq;  /* table points per metre: inv_dq / h [m^-1] */
    size_t n;        /* table intervals; arrays hold n + 2 values */
    double *w;       /* W(q) = w(q) / h^2 [m^-2] */
    double *f;       /* F(q) = (dW/dr) / r = (dw/dq) / (q h^4) [m^-4], less its singular
                        part: (dw/dq - d0) / (q h^4), with d0 = dw/dq at q = 0 */
    double sing;     /* the singular part's d0 / h^3 [m^-3]: F = f + sing / r; 0 for a kernel
                        flat at q = 0 (all but the quadratic one) */
    double rfloor;   /* r below which sing / r is taken at rfloor (1e-15 h): coincident
                        particles give a finite F, and F x_ab = 0 [m] */
} sph2d_kernel_table;

int sph2d_kernel_table_build(sph2d_kernel_table *t, const sph2d_instance *kernel, double h,
                             sph2d_error *err);
void sph2d_kernel_table_free(sph2d_kernel_table *t);
/* The share of the kernel's integral beyond a straight line at distance d [m] >= 0 from its
 * centre: 1/2 at d = 0, falling to 0 at the support (the part of a sample's support that a
 * flat wall at that distance covers). */
double sph2d_kt_mass_beyond(const sph2d_kernel_table *t, double d);

/* Linear interpolation of a kernel table at r >= 0 (0 at and beyond the support).  Branch
 * free so that loops over neighbours vectorise: an index past the table is clamped to n,
 * where both table entries n and n + 1 are 0. */
static inline double sph2d_kt_interp(const sph2d_kernel_table *t, const double *tab, double r)
{
    double u = r * t->inv_hdq;
    double un = (double)t->n;
    u = u < un ? u : un;
    int i = (int)u; /* n < INT_MAX; an int converts in vector registers */
    double a = u - (double)i;
    return tab[i] + a * (tab[i + 1] - tab[i]);
}
/* W(r) [m^-2] and F(r) = (dW/dr)/r [m^-4]. */
static inline double sph2d_kt_w(const sph2d_kernel_table *t, double r) { return sph2d_kt_interp(t, t->w, r); }
static inline double sph2d_kt_f(const sph2d_kernel_table *t, double r)
{
    double f = sph2d_kt_interp(t, t->f, r);
    if (t->sing == 0.0) /* a smooth kernel: the table alone */
        return f;
    if (!(r < t->support)) /* the table's last entry is the singular part's opposite */
        return 0.0;
    return f + t->sing / (r > t->rfloor ? r : t->rfloor);
}

/* Particles as a struct of arrays, all of length n, permuted together by reordering. */
typedef struct sph2d_particles {
    size_t n;
    double *x, *y, *vx, *vy; /* position [m], velocity [m s^-1] */
    double *rho, *p, *c;     /* density, pressure, sound speed */
    double *mass;            /* [kg m^-1] */
    double *ax, *ay, *drho;  /* accelerations, density rate */
    double *mumax;           /* max over neighbours of h|v.x|/(r^2 + eta^2 h^2) [m s^-1] */
    double *sx, *sy, *svx, *svy, *srho; /* saved state: time n (symplectic) or n-1 (Verlet) */
    double *x0, *y0;         /* body particles: their body-frame coordinates (bodies.h) [m] */
    double *nx, *ny;         /* boundary particles: vector to the wall surface [m] (mdbc);
                                NULL unless the case has normals */
    double *nx0, *ny0;       /* body particles: the normal in the body frame (it turns with it) */
    int32_t *id;             /* index in the case (output order) */
    int32_t *body;           /* the body a boundary particle belongs to, -1 none */
    uint8_t *kind;           /* SPH2D_FLUID / SPH2D_BOUNDARY */
} sph2d_particles;

/* Every array of sph2d_particles, for the code that treats them all alike (allocation,
 * reordering, checkpoints): X(name) for each double array, then the normals (allocated only
 * for a case with wall normals, NULL otherwise), then the integer arrays. */
#define SPH2D_PARTICLE_DOUBLES(X)                                                               \
    X(x) X(y) X(vx) X(vy) X(rho) X(p) X(c) X(mass) X(ax) X(ay) X(drho) X(mumax) X(sx) X(sy)    \
        X(svx) X(svy) X(srho) X(x0) X(y0)
#define SPH2D_PARTICLE_NORMALS(X) X(nx) X(ny) X(nx0) X(ny0)

int sph2d_particles_alloc(sph2d_particles *pa, size_t n);
void sph2d_particles_free(sph2d_particles *pa);
/* Allocates the (zeroed) wall-normal arrays nx, ny, nx0, ny0 of the n particles. */
int sph2d_particles_alloc_normals(sph2d_particles *pa);
/* Applies new[k] = old[order[k]] to every array.  *spare is a buffer of n doubles; the
 * double arrays are permuted into it and swapped with it (so the arrays' addresses
 * change, and *spare is then another buffer of n doubles, owned by the caller). */
void sph2d_particles_permute(sph2d_particles *pa, const int32_t *order, double **spare);

/* Cell-linked list: a grid of square cells of side support / SPH2D_GRID_REACH over the domain.
 * After a build, the particles of cell k are order[cell_start[k] .. cell_start[k+1]), and
 * the cells of one row are consecutive, so a row segment of the stencil is one index range. */
typedef struct sph2d_grid {
    double x0, y0;    /* lower-left corner [m] */
    double cell;      /* cell side [m] */
    double inv_cell;  /* 1 / cell [m^-1] */
    int ncx, ncy;     /* cells per row, rows */
    int32_t *start;   /* ncx*ncy + 1 offsets */
    int32_t *cellof;  /* cell of each particle (n) */
    int32_t *order;   /* particles sorted by cell (n) */
    double *xs, *ys;  /* positions in sorted order, xs[k] = x[order[k]]: the candidate scan
                         of the force loop then reads memory contiguously (n +
                         SPH2D_SCAN_PAD entries, the last ones 0) */
    size_t n_alloc;   /* particles the arrays can hold */
    /* start[c] is 0 for c <= c_lo and n_built for c >= c_hi: a build touches only the cells
     * between the occupied ones of this build and the last, so its cost follows the
     * particles, not a domain mostly empty */
    size_t c_lo, c_hi, n_built;
} sph2d_grid;

/* The neighbour scan tests candidates 4 at a time, so the sorted arrays it reads (xs, ys,
 * and the sim's ks) have this many readable entries past the last particle. */
#define SPH2D_SCAN_PAD 4

int sph2d_grid_init(sph2d_grid *g, double xmin, double xmax, double ymin, double ymax,
                    double support, size_t n);
void sph2d_grid_free(sph2d_grid *g);
/* Bins n particles (positions must lie inside the domain; outliers are clamped). */
void sph2d_grid_build(sph2d_grid *g, size_t n, const double *x, const double *y);
/* After the particles' storage was permuted by this grid's order (sph2d_particles_permute,
 * nothing moved in between): the grid of the new storage without binning again. */
void sph2d_grid_sorted(sph2d_grid *g, size_t n, const double *x, const double *y);
/* Cell coordinates of a point, clamped to the grid. */
static inline void sph2d_grid_cell(const sph2d_grid *g, double x, double y, int *cx, int *cy)
{
    int i = (int)((x - g->x0) * g->inv_cell), j = (int)((y - g->y0) * g->inv_cell);
    *cx = i < 0 ? 0 : i >= g->ncx ? g->ncx - 1 : i;
    *cy = j < 0 ? 0 : j >= g->ncy ? g->ncy - 1 : j;
}
/* Cells are half the kernel support (a hair more), so a pair closer than the support is at
 * most SPH2D_GRID_REACH cells apart in x and in y: the 5x5 stencil covers (5/2)^2 = 6.25
 * support^2 against 9 for support-sized cells, about 30% fewer candidates to test. */
#ifndef SPH2D_GRID_REACH
#define SPH2D_GRID_REACH 2
#endif
#define SPH2D_GRID_ROWS (2 * SPH2D_GRID_REACH + 1)
/* The sorted-index ranges [lo[r], hi[r]) of the cells within `reach` cells of (x, y)'s, in
 * x and in y: one per row of cells inside the grid, as the cells of a row are consecutive.
 * Returns the count (<= 2 reach + 1, the arrays' length). */
static inline int sph2d_grid_near_reach(const sph2d_grid *g, double x, double y, int reach,
                                        int32_t *lo, int32_t *hi)
{
    int cx, cy, nr = 0;
    sph2d_grid_cell(g, x, y, &cx, &cy);
    int a = cx - reach, b = cx + reach;
    a = a < 0 ? 0 : a;
    b = b >= g->ncx ? g->ncx - 1 : b;
    for (int row = cy - reach; row <= cy + reach; row++) {
        if (row < 0 || row >= g->ncy)
            continue;
        lo[nr] = g->start[row * g->ncx + a];
        hi[nr] = g->start[row * g->ncx + b + 1];
        nr++;
    }
    return nr;
}
/* The kernel support's stencil around (x, y) (sph2d_grid_near_reach at SPH2D_GRID_REACH). */
static inline int sph2d_grid_near(const sph2d_grid *g, double x, double y,
                                  int32_t lo[SPH2D_GRID_ROWS], int32_t hi[SPH2D_GRID_ROWS])
{
    return sph2d_grid_near_reach(g, x, y, SPH2D_GRID_REACH, lo, hi);
}

/* Per-thread scratch for one particle's neighbour block; each on cache lines of its own
 * (the threads' structs sit side by side in one array). */
typedef struct __attribute__((aligned(64))) sph2d_block_buf {
    size_t cap;
    int32_t *j;   /* the neighbours' positions in the grid's sorted order */
    double *dx, *dy, *r2, *dvx, *dvy, *rho_b, *p_b, *c_b, *mass_b, *f, *pi, *visc;
    double *pr_b;  /* p_b / rho_b^sigma: the pressure term's b part */
    double *vol_b; /* m_b / rho_b */
    double *dmask; /* 1 for a fluid-fluid pair (delta-SPH), else 0 */
    uint8_t *kind_b;
    int32_t *material_b; /* the pair block's material of each b: zeros (one material today),
                            written once when the buffer grows, never after */
} sph2d_block_buf;

int sph2d_block_buf_reserve(sph2d_block_buf *b, size_t cap);

/* The pair loop (pair_loop.h): the interactions of the particles at positions [i0, i1) of
 * the grid's sorted order; fills their ax, ay, drho and mumax and raises mx.  Returns
 * SPH2D_OK, SPH2D_ERR_NOMEM or the rheology plugin's status (then the range is part done). */
typedef struct sph2d_force_consts sph2d_force_consts;
typedef struct sph2d_force_max sph2d_force_max;
typedef int (*sph2d_pair_loop_fn)(struct sph2d_sim *s, int32_t i0, int32_t i1,
                                  sph2d_block_buf *buf, const sph2d_force_consts *K,
                                  sph2d_force_max *mx);
/* The build a new simulation runs, into *out: x86-64-v3 when the CPU has it, unless the
 * environment variable SPH2D_PAIR_LOOP is "base" (A/B runs, tests).  Another non-empty value
 * is SPH2D_ERR_INPUT (*out then the automatic choice). */
int sph2d_pair_loop_select(sph2d_pair_loop_fn *out, sph2d_error *err);
void sph2d_block_buf_free(sph2d_block_buf *b);

struct sph2d_sim {
    sph2d_params prm;
    sph2d_particles pa;
    sph2d_grid grid;
    sph2d_kernel_table kt;
    sph2d_instance *kernel, *eos, *rheology, *contact;
    const sph2d_eos_functions *eos_d;
    const sph2d_eos_internal_energy_ext *eos_ie; /* its internal energy extension, or NULL */
    const sph2d_rheology_functions *rheo_d;
    sph2d_rheology_caps caps;
    double rho0, c0;         /* reference density and sound speed of the EOS */
    double time, dt;
    int64_t step;
    int nthreads;            /* buffers allocated for this many threads */
    sph2d_block_buf *bufs;   /* one per thread */
    sph2d_pair_loop_fn pair_loop; /* chosen at creation: one build for the whole run */
    double *scratch;         /* n doubles (reordering, output gathering) */
    size_t n_bodies;
    struct sph2d_rbody *bodies; /* the bodies' state (bodies.h; owned) */
    sph2d_contacts ct;       /* the contact law and its search (contact.h; owned) */
    sph2d_probes probes;     /* copied from the case (owned) */
    int n_fluid;
    int state_checked;       /* the state passed sph2d_state_check and nothing moved since
                                (set after a step, cleared by the next force evaluation) */
    int grid_fresh;          /* the grid is that of the current positions (set by the reorder,
                                used and cleared by the next force evaluation) */
    double *pr, *vol;        /* per particle: p / rho^sigma and m / rho, each evaluation */
    uint8_t *ks;             /* kinds in the grid's sorted order, each evaluation (n +
                                SPH2D_SCAN_PAD entries) */
    double *grx, *gry;       /* delta_sph_variant antuono: each fluid particle's renormalised
                                density gradient, each evaluation (delta_gradient.c) */
    /* reductions of the last force evaluation */
    double amax, cmax, vmax, mumax;
    double visc_power;       /* the pair terms' power on all particles [W m^-1] (forces.c) */
    double contact_power;    /* a force law's power on the bodies [W m^-1] (body_contact.c) */
    /* energy bookkeeping since t = 0 [J m^-1]: the work the pair terms took (integrator.c),
     * and the work the contact law took from the bodies (body_contact.c) */
    double e_visc, e_contact;
};

/* forces.c: EOS pressure, then continuity and momentum for every particle at the current
 * state (grid rebuilt).  Fills ax, ay, drho, mumax and the reductions. */
int sph2d_forces_compute(sph2d_sim *s, sph2d_error *err);
/* delta_gradient.c: grx, gry of every particle at the current state (grid current). */
void sph2d_delta_gradient(sph2d_sim *s);
/* Shepard density filter on fluid particles (grid must be current). */
void sph2d_shepard_filter(sph2d_sim *s);
/* The variable (or fixed) time step from the last force evaluation. */
double sph2d_time_step(const sph2d_sim *s);
/* integrator.c: one step of the chosen integrator. */
int sph2d_integrate_step(sph2d_sim *s, sph2d_error *err);
/* boundary_adami.c: the generalized wall boundary of Adami, Hu & Adams (2012): pressure
 * (eq. 27), density (eq. 28, EOS inverse) and sound speed of every boundary particle from
 * its fluid neighbours (grid current, fluid p current).  Called by sph2d_forces_compute
 * when boundary_model is adami, after the EOS update. */
int sph2d_boundary_adami(sph2d_sim *s, sph2d_error *err);
/* boundary_mdbc.c: the modified dynamic boundary of English et al. (2021): density,
 * pressure and sound speed of every boundary particle extrapolated from the fluid at its
 * ghost node (grid current, fluid rho current).  Called by sph2d_forces_compute when
 * boundary_model is mdbc, after the EOS update. */
int sph2d_boundary_mdbc(sph2d_sim *s, sph2d_error *err);
/* probes.c: the fluid's kernel moments around (x, y) for a per-particle field f, over
 * `scale` kernel supports (1: the kernel's own), and the linear MLS fit from them (see
 * probes.c); shared by the probes, the hydrostatic start and the mdbc walls. */
int sph2d_fluid_moments(const sph2d_sim *s, double x, double y, const double *f, double scale,
                        double m[6], double q[3], double frange[2]);
int sph2d_mls_solve(const double m[6], const double q[3], double b[3]);
/* The pressure at (x, y) by the linear MLS fit over `scale` kernel supports, bounded by the
 * neighbours' pressures widened by `widen` times their range (Shepard where the fit is
 * ill-conditioned, NaN without fluid near; grid and pressures current; probes.c).
 * fluid_share (may be NULL) receives the fluid's kernel sum phi = sum V W there, the
 * fluid indicator of the height gauges: 1 inside the fluid, falling to 0 across its edge. */
double sph2d_probe_pressure(const sph2d_sim *s, double x, double y, double scale, double widen,
                            double *fluid_share);
/* A sample's fields (probes.c): the pressures of the current densities (EOS) and the grid of
 * the current positions, which the probes and the bodies' outlines read. */
int sph2d_sample_fields(sph2d_sim *s, sph2d_error *err);
/* Whether a sample reads them: pressure probes or height gauges, or a body with an outline. */
int sph2d_sample_needs_fields(const sph2d_sim *s);
/* The probes' values and the bodies' samples (sim.c) from the fields of the current state
 * (sph2d_sample_fields done since the state last changed; the bodies' loads are those of the
 * last force evaluation). */
void sph2d_probes_fill(const sph2d_sim *s, double *pressure, double *height);
void sph2d_bodies_fill(const sph2d_sim *s, sph2d_body_sample *out);
/* plausible.c.  The start state a weakly compressible run can take (after the EOS and the
 * hydrostatic start): h within [SPH2D_H_OVER_DX_MIN, MAX] dx; every particle slower than c0,
 * its sound speed within a factor 2 of c0 and its mass within [SPH2D_MASS_FACTOR_MIN, MAX]
 * rho0 dx^2; every body's particles slower than c0.  SPH2D_ERR_INPUT names the dataset,
 * index and value. */
#define SPH2D_H_OVER_DX_MIN 0.5
#define SPH2D_H_OVER_DX_MAX 4.0
#define SPH2D_MASS_FACTOR_MIN 0.25
#define SPH2D_MASS_FACTOR_MAX 4.0
int sph2d_start_plausible(const sph2d_sim *s, const char *src, sph2d_error *err);
/* The parameters a run can finish with, once the EOS gave c0 and rho0 (before the kernel
 * table, which h = 1e-300 would overflow): h within [SPH2D_H_OVER_DX_MIN, MAX] dx, at most
 * the domain's larger side and the domain at most SPH2D_DOMAIN_H2_MAX h^2; dt_fixed at least
 * SPH2D_DT_COLLAPSE of the acoustic step cfl h / c0; t_end / dt (dt_fixed, or that acoustic
 * step) at most SPH2D_STEP_BUDGET steps. */
#define SPH2D_DOMAIN_H2_MAX 1e10
int sph2d_params_plausible(const sph2d_sim *s, const char *src, sph2d_error *err);
/* "/plugins/eos (id: name = value, ...)", the EOS's effective parameters, for messages. */
void sph2d_eos_describe(const sph2d_sim *s, char *buf, size_t len);
/* Replaces the error of a failed hydrostatic start by SPH2D_ERR_INPUT naming the surface
 * height, gravity and the EOS's parameters, with the EOS's words after them. */
int sph2d_hydrostatic_refused(const sph2d_sim *s, const char *src, sph2d_error *err);
/* A variable time step below SPH2D_DT_COLLAPSE of the acoustic step at rest, cfl h / c0, or
 * one that no longer advances t, is a collapse: SPH2D_ERR_UNSTABLE names the particle that
 * set it, the step and the time (a run would otherwise step forever). */
#define SPH2D_DT_COLLAPSE 1e-6
int sph2d_time_step_plausible(const sph2d_sim *s, double dt, sph2d_error *err);
/* Checks the state: finite, inside the domain.  SPH2D_ERR_UNSTABLE names the particle. */
int sph2d_state_check(const sph2d_sim *s, sph2d_error *err);
/* Particle k's density, pressure or sound speed is not finite after the EOS (and the wall
 * model): SPH2D_ERR_UNSTABLE naming the particle, the step and the time (forces.c finds k in
 * the pass that reads p and rho for the pair loop). */
int sph2d_eos_state_refused(const sph2d_sim *s, size_t k, sph2d_error *err);
/* hydrostatic.c: initial density from the hydrostatic pressure through the EOS inverse. */
int sph2d_hydrostatic_init(sph2d_sim *s, sph2d_error *err);
/* Pressure and sound speed of every particle from its density (EOS plugin). */
int sph2d_eos_update(sph2d_sim *s, sph2d_error *err);
/* The EOS for the boundary particles alone: from their pressure (density by the EOS inverse,
 * then the sound speed; from_pressure = 1) or from their density (pressure and sound speed;
 * 0).  `wall` names the wall model in an error message, after the call that failed:
 * "density (adami wall)". */
int sph2d_eos_walls(sph2d_sim *s, int from_pressure, const char *wall, sph2d_error *err);

#endif
