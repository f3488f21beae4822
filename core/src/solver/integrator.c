/* Time integration: symplectic position Verlet and SPHYSICS Verlet, plus the state check. */
#include <limits.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "bodies.h"
#include "contact.h"
#include "sim.h"

/* Boundary particles never fall below factor * rho0: a wall that sucks fluid in is the
 * classic failure of dynamic boundaries (DualSPHysics clamps the same way).  Under the
 * Adami and mdbc models drho = 0 for walls and their density is recomputed from the fluid
 * before every force evaluation (clamped there already), so it is left alone. */
static inline double clamp_boundary(const sph2d_sim *s, double rho)
{
    if (s->prm.boundary_model != SPH2D_BOUNDARY_MODEL_DYNAMIC)
        return rho;
    double lo = s->prm.boundary_rho_min_factor * s->rho0;
    return rho < lo ? lo : rho;
}

/* A force evaluation at the current state (`stage` of the step), then the fluid's load on
 * every body from it, a force law's contact loads and the free bodies' accelerations. */
static int evaluate(sph2d_sim *s, uint32_t stage, sph2d_error *err)
{
    int rc = sph2d_forces_compute(s, err);
    if (rc != SPH2D_OK || s->n_bodies == 0)
        return rc;
    sph2d_bodies_loads(s);
    rc = sph2d_contacts_force(s, stage, err);
    sph2d_bodies_accelerate(s);
    return rc;
}

/* Symplectic (Leimkuhler 1996; SPHYSICS/DualSPHysics form), two force evaluations, the
 * bodies stepped by the same scheme between them (body_dynamics.c):
 *   x^{n+1/2} = x^n + dt/2 v^n,  v^{n+1/2} = v^n + dt/2 F^n,  rho^{n+1/2} = rho^n + dt/2 D^n
 *   v^{n+1} = v^n + dt F^{n+1/2},  x^{n+1} = x^{n+1/2} + dt/2 v^{n+1},
 *   rho^{n+1} = rho^n (2 - eps)/(2 + eps) with eps = -(D^{n+1/2}/rho^{n+1/2}) dt. */
static int step_symplectic(sph2d_sim *s, sph2d_error *err)
{
    sph2d_particles *pa = &s->pa;
    const size_t n = pa->n;
    int rc = evaluate(s, 0, err);
    if (rc != SPH2D_OK)
        return rc;
    const double dt = sph2d_time_step(s), hdt = 0.5 * dt;
    if ((rc = sph2d_time_step_plausible(s, dt, err)) != SPH2D_OK)
        return rc;
    s->dt = dt;
#pragma omp parallel for schedule(static)
    for (size_t k = 0; k < n; k++) {
        pa->sx[k] = pa->x[k];
        pa->sy[k] = pa->y[k];
        pa->svx[k] = pa->vx[k];
        pa->svy[k] = pa->vy[k];
        pa->srho[k] = pa->rho[k];
        if (pa->kind[k] == SPH2D_FLUID) {
            pa->x[k] += hdt * pa->vx[k];
            pa->y[k] += hdt * pa->vy[k];
            pa->vx[k] += hdt * pa->ax[k];
            pa->vy[k] += hdt * pa->ay[k];
            pa->rho[k] += hdt * pa->drho[k];
        } else {
            pa->rho[k] = clamp_boundary(s, pa->rho[k] + hdt * pa->drho[k]);
        }
    }
    sph2d_bodies_predict(s, dt, s->time + hdt);
    rc = evaluate(s, 1, err);
    if (rc != SPH2D_OK)
        return rc;
    s->e_visc -= dt * s->visc_power; /* the midpoint's powers over the step */
    s->e_contact -= dt * s->contact_power;
#pragma omp parallel for schedule(static)
    for (size_t k = 0; k < n; k++) {
        double eps = -pa->drho[k] / pa->rho[k] * dt;
        double rho = pa->srho[k] * (2.0 - eps) / (2.0 + eps);
        if (pa->kind[k] == SPH2D_FLUID) {
            pa->vx[k] = pa->svx[k] + dt * pa->ax[k];
            pa->vy[k] = pa->svy[k] + dt * pa->ay[k];
            pa->x[k] += hdt * pa->vx[k];
            pa->y[k] += hdt * pa->vy[k];
            pa->rho[k] = rho;
        } else {
            pa->rho[k] = clamp_boundary(s, rho);
        }
    }
    sph2d_bodies_correct(s, dt, s->time + dt);
    s->time += dt;
    return SPH2D_OK;
}

/* Verlet (Verlet 1967, the SPHYSICS form), one force evaluation:
 *   v^{n+1} = v^{n-1} + 2 dt F^n,  rho^{n+1} = rho^{n-1} + 2 dt D^n,
 *   x^{n+1} = x^n + dt v^n + dt^2/2 F^n;
 * every verlet_euler_every steps the Euler form v^{n+1} = v^n + dt F^n (likewise rho)
 * decouples the odd and even steps.  The saved arrays hold the state at n-1.  The bodies
 * take the same step (body_dynamics.c). */
static int step_verlet(sph2d_sim *s, sph2d_error *err)
{
    sph2d_particles *pa = &s->pa;
    const size_t n = pa->n;
    int rc = evaluate(s, 0, err);
    if (rc != SPH2D_OK)
        return rc;
    const double dt = sph2d_time_step(s);
    if ((rc = sph2d_time_step_plausible(s, dt, err)) != SPH2D_OK)
        return rc;
    s->dt = dt;
    const int euler = s->step == 0 || (s->step % s->prm.verlet_euler_every) == 0;
    const double w = euler ? dt : 2.0 * dt;
    s->e_visc -= dt * s->visc_power;
    s->e_contact -= dt * s->contact_power;
#pragma omp parallel for schedule(static)
    for (size_t k = 0; k < n; k++) {
        double vx_old = euler ? pa->vx[k] : pa->svx[k];
        double vy_old = euler ? pa->vy[k] : pa->svy[k];
        double rho_old = euler ? pa->rho[k] : pa->srho[k];
        pa->svx[k] = pa->vx[k];
        pa->svy[k] = pa->vy[k];
        pa->srho[k] = pa->rho[k];
        double rho = rho_old + w * pa->drho[k];
        if (pa->kind[k] == SPH2D_FLUID) {
            pa->x[k] += dt * pa->vx[k] + 0.5 * dt * dt * pa->ax[k];
            pa->y[k] += dt * pa->vy[k] + 0.5 * dt * dt * pa->ay[k];
            pa->vx[k] = vx_old + w * pa->ax[k];
            pa->vy[k] = vy_old + w * pa->ay[k];
            pa->rho[k] = rho;
        } else {
            pa->rho[k] = clamp_boundary(s, rho);
        }
    }
    sph2d_bodies_verlet(s, dt, euler, s->time + dt);
    s->time += dt;
    return SPH2D_OK;
}

int sph2d_state_check(const sph2d_sim *s, sph2d_error *err)
{
    const sph2d_particles *pa = &s->pa;
    const sph2d_params *p = &s->prm;
    long bad = LONG_MAX;
    /* the first bad particle in storage order: min is deterministic */
#pragma omp parallel for schedule(static) reduction(min : bad)
    for (size_t k = 0; k < pa->n; k++) {
        int ok = isfinite(pa->x[k]) && isfinite(pa->y[k]) && isfinite(pa->vx[k]) &&
                 isfinite(pa->vy[k]) && isfinite(pa->rho[k]) && pa->rho[k] > 0.0 &&
                 pa->x[k] >= p->domain_xmin && pa->x[k] <= p->domain_xmax &&
                 pa->y[k] >= p->domain_ymin && pa->y[k] <= p->domain_ymax;
        if (!ok && (long)k < bad)
            bad = (long)k;
    }
    if (bad == LONG_MAX)
        return SPH2D_OK;
    size_t k = (size_t)bad;
    const char *what = !(isfinite(pa->x[k]) && isfinite(pa->y[k]) && isfinite(pa->vx[k]) &&
                         isfinite(pa->vy[k]) && isfinite(pa->rho[k]))
                           ? "a non-finite value"
                       : !(pa->rho[k] > 0.0) ? "a non-positive density"
                                             : "left the domain";
    int32_t b = pa->body[k];
    if (b >= 0) { /* a body's particle: the body is what the user must hear about */
        const sph2d_rbody *bs = &s->bodies[b];
        return sph2d_error_set(err, SPH2D_ERR_UNSTABLE,
                               "instability at step %lld, t = %.9g s: body %d (%s) %s: its "
                               "particle %d is at x = %g, y = %g; G = (%g, %g), V = (%g, %g), "
                               "omega = %g",
                               (long long)s->step, s->time, (int)b,
                               bs->def.name ? bs->def.name : "unnamed", what, pa->id[k], pa->x[k],
                               pa->y[k], bs->gx, bs->gy, bs->vx, bs->vy, bs->omega);
    }
    return sph2d_error_set(err, SPH2D_ERR_UNSTABLE,
                           "instability at step %lld, t = %.9g s: particle %d (%s) %s: "
                           "x = %g, y = %g, vx = %g, vy = %g, rho = %g",
                           (long long)s->step, s->time, pa->id[k],
                           pa->kind[k] == SPH2D_FLUID ? "fluid" : "boundary", what, pa->x[k],
                           pa->y[k], pa->vx[k], pa->vy[k], pa->rho[k]);
}

int sph2d_eos_state_refused(const sph2d_sim *s, size_t k, sph2d_error *err)
{
    const sph2d_particles *pa = &s->pa;
    int32_t b = pa->body[k];
    char body[96] = "";
    if (b >= 0)
        snprintf(body, sizeof body, " of body %d (%s)", (int)b,
                 s->bodies[b].def.name ? s->bodies[b].def.name : "unnamed");
    return sph2d_error_set(err, SPH2D_ERR_UNSTABLE,
                           "instability at step %lld, t = %.9g s: particle %d (%s%s) has a "
                           "non-finite state from /plugins/eos (%s): rho = %g, p = %g, c = %g at "
                           "x = %g, y = %g",
                           (long long)s->step, s->time, pa->id[k],
                           pa->kind[k] == SPH2D_FLUID ? "fluid" : "boundary", body,
                           sph2d_instance_descriptor(s->eos)->id, pa->rho[k], pa->p[k], pa->c[k],
                           pa->x[k], pa->y[k]);
}

int sph2d_integrate_step(sph2d_sim *s, sph2d_error *err)
{
    if (s->step % s->prm.reorder_every == 0) {
        /* Sorting storage by cell keeps neighbours close in memory for the force loops. */
        sph2d_grid_build(&s->grid, s->pa.n, s->pa.x, s->pa.y);
        sph2d_particles_permute(&s->pa, s->grid.order, &s->scratch);
        sph2d_grid_sorted(&s->grid, s->pa.n, s->pa.x, s->pa.y);
        s->grid_fresh = 1; /* the step's first force evaluation needs no binning */
    }
    int rc = s->prm.integrator == SPH2D_INTEGRATOR_VERLET ? step_verlet(s, err)
                                                          : step_symplectic(s, err);
    if (rc == SPH2D_OK) /* an impulse law's corrections, on the state at the step's end */
        rc = sph2d_contacts_impulse(s, err);
    if (rc != SPH2D_OK)
        return rc;
    s->step++;
    rc = sph2d_state_check(s, err);
    if (rc != SPH2D_OK)
        return rc;
    if (s->prm.dt_fixed == 0.0 && s->dt < s->prm.dt_min)
        return sph2d_error_set(err, SPH2D_ERR_UNSTABLE,
                               "instability at step %lld, t = %.9g s: time step %g s below dt_min "
                               "= %g s",
                               (long long)s->step, s->time, s->dt, s->prm.dt_min);
    if (s->prm.shepard_every > 0 && s->step % s->prm.shepard_every == 0) {
        sph2d_grid_build(&s->grid, s->pa.n, s->pa.x, s->pa.y);
        sph2d_shepard_filter(s); /* a positive mean of positive densities */
    }
    s->state_checked = 1; /* the next step's first force evaluation need not check again */
    return SPH2D_OK;
}
