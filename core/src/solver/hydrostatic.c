/* The hydrostatic start: density from the pressure of a resting column, through the EOS inverse. */
#include <math.h>
#include <stdlib.h>

#include <gsl/gsl_errno.h>
#include <gsl/gsl_odeiv2.h>

#include "sim.h"

/* dp/dd = g rho(p) with d the depth below the free surface: hydrostatic balance with the
 * EOS's own compressibility.  For Tait this integrates to the seed's exact form
 * rho(z) = rho0 (1 - (gamma-1) g z / c0^2)^(1/(gamma-1)) (z < 0 below the surface);
 * integrating the ODE keeps it exact for any EOS plugin instead of Tait alone. */
typedef struct hs_ctx {
    const sph2d_eos_functions *eos;
    void *state;
    double g;
    int status;
} hs_ctx;

static int hs_rhs(double d, const double p[], double dpdd[], void *params)
{
    (void)d;
    hs_ctx *c = params;
    double rho;
    const sph2d_eos_block blk = sph2d_eos_block_of(1, p);
    int rc = c->eos->density(c->state, &blk, &rho);
    if (rc != SPH2D_OK || !(rho > 0.0)) {
        c->status = rc != SPH2D_OK ? rc : SPH2D_ERR_DOMAIN;
        return GSL_EBADFUNC;
    }
    dpdd[0] = c->g * rho;
    return GSL_SUCCESS;
}

typedef struct depth_idx {
    double d;
    size_t k;
} depth_idx;

static int cmp_depth(const void *a, const void *b)
{
    double x = ((const depth_idx *)a)->d, y = ((const depth_idx *)b)->d;
    return (x > y) - (x < y);
}

/* A boundary particle is under water at the start when a fluid particle lies inside its
 * kernel support: those are the walls the resting fluid presses on.  A wall the water has not
 * reached (the floor ahead of a dam-break column, the far wall) is unloaded: a dynamic
 * boundary particle's density changes only by the continuity equation, so a hydrostatic
 * density given to a dry wall would stay there as a pressure cushion that holds the arriving
 * water off it.  Needs the grid built on the current positions. */
static int wetted(const sph2d_sim *s, size_t k)
{
    double m[6], q[3], range[2];
    return sph2d_fluid_moments(s, s->pa.x[k], s->pa.y[k], s->pa.rho, 1.0, m, q, range) > 0;
}

int sph2d_hydrostatic_init(sph2d_sim *s, sph2d_error *err)
{
    sph2d_particles *pa = &s->pa;
    const double g = -s->prm.gravity_y, ys = s->prm.hydrostatic_surface_y;
    void *st = sph2d_instance_state(s->eos);
    /* the surface pressure is the EOS pressure at rho0 (the background P0 for Tait) */
    double p_surf;
    const sph2d_eos_block blk0 = sph2d_eos_block_of(1, &s->rho0);
    int rc = s->eos_d->pressure(st, &blk0, &p_surf, NULL);
    if (rc != SPH2D_OK)
        return sph2d_instance_fail(s->eos, rc, "pressure", err);

    depth_idx *list = malloc((pa->n ? pa->n : 1) * sizeof *list);
    if (list == NULL)
        return sph2d_error_set(err, SPH2D_ERR_NOMEM, "hydrostatic start: out of memory");
    size_t m = 0;
    sph2d_grid_build(&s->grid, pa->n, pa->x, pa->y);
    for (size_t k = 0; k < pa->n; k++) {
        double d = ys - pa->y[k];
        if (d > 0.0 && (pa->kind[k] == SPH2D_FLUID || wetted(s, k)))
            list[m++] = (depth_idx){d, k};
        else
            pa->rho[k] = s->rho0; /* above the surface, or a dry wall: unloaded */
    }
    qsort(list, m, sizeof *list, cmp_depth);

    hs_ctx ctx = {s->eos_d, st, g, SPH2D_OK};
    gsl_odeiv2_system sys = {hs_rhs, NULL, 1, &ctx};
    gsl_odeiv2_driver *drv =
        gsl_odeiv2_driver_alloc_y_new(&sys, gsl_odeiv2_step_rk8pd, 1e-4, 1e-13, 1e-13);
    if (drv == NULL) {
        free(list);
        return sph2d_error_set(err, SPH2D_ERR_NOMEM, "hydrostatic start: out of memory");
    }
    gsl_error_handler_t *old = gsl_set_error_handler_off(); /* never abort inside GSL */
    double d = 0.0, p[1] = {p_surf};
    int status = SPH2D_OK;
    for (size_t i = 0; i < m && status == SPH2D_OK; i++) {
        if (list[i].d > d && gsl_odeiv2_driver_apply(drv, &d, list[i].d, p) != GSL_SUCCESS) {
            status = ctx.status != SPH2D_OK ? ctx.status : SPH2D_ERR_INTERNAL;
            break;
        }
        double rho;
        const sph2d_eos_block blk = sph2d_eos_block_of(1, p);
        rc = s->eos_d->density(st, &blk, &rho);
        if (rc != SPH2D_OK)
            status = rc;
        else
            pa->rho[list[i].k] = rho;
    }
    gsl_set_error_handler(old);
    gsl_odeiv2_driver_free(drv);
    free(list);
    if (status != SPH2D_OK)
        return sph2d_instance_fail(s->eos, status, "density (hydrostatic start)", err);
    return SPH2D_OK;
}
