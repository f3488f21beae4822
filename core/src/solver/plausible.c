/* Physical plausibility: of the start state (refused before the first step, exit 2) and of
 * the time step during the run (a collapse stops it, exit 3): what a weakly compressible
 * run can take, beyond the reader's finite-and-in-the-domain checks. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "bodies.h"
#include "sim.h"

/* The shortest text that reads back as v: a message shows the value the file holds. */
static const char *num(char buf[40], double v)
{
    snprintf(buf, 40, "%.15g", v);
    if (isfinite(v) && strtod(buf, NULL) != v)
        snprintf(buf, 40, "%.17g", v);
    return buf;
}

/* "/plugins/eos/rho0, c0, gamma, p0 = 1000, 20, 7, 0 (tait)": the EOS's parameters as it
 * reads them (the defaults it took included), each named by the case file's path, so that a
 * message naming the EOS names the field to change. */
void sph2d_eos_describe(const sph2d_sim *s, char *buf, size_t len)
{
    const sph2d_paramset *ps = sph2d_instance_params(s->eos);
    size_t n = ps ? sph2d_paramset_count(ps) : 0, at = 0;
    if (n == 0) {
        snprintf(buf, len, "/plugins/eos (%s, no parameters)",
                 sph2d_instance_descriptor(s->eos)->id);
        return;
    }
    int w = snprintf(buf, len, "/plugins/eos/");
    for (size_t i = 0; i < n && w >= 0 && (at += (size_t)w) < len; i++)
        w = snprintf(buf + at, len - at, "%s%s", i ? ", " : "", sph2d_paramset_name(ps, i));
    for (size_t i = 0; i < n && w >= 0 && (at += (size_t)w) < len; i++) {
        char b[40];
        const char *sep = i ? ", " : " = ";
        int type = sph2d_paramset_type(ps, i);
        if (type == SPH2D_PARAM_STRING)
            w = snprintf(buf + at, len - at, "%s\"%s\"", sep, sph2d_paramset_get_string(ps, i));
        else if (type == SPH2D_PARAM_INT)
            w = snprintf(buf + at, len - at, "%s%lld", sep, (long long)sph2d_paramset_get_int(ps, i));
        else
            w = snprintf(buf + at, len - at, "%s%s", sep, num(b, sph2d_paramset_get_double(ps, i)));
    }
    if (w >= 0 && (at += (size_t)w) < len)
        snprintf(buf + at, len - at, " (%s)", sph2d_instance_descriptor(s->eos)->id);
}

static const char *eos_of(const sph2d_sim *s, char *buf, size_t len)
{
    sph2d_eos_describe(s, buf, len);
    return buf;
}

int sph2d_params_plausible(const sph2d_sim *s, const char *src, sph2d_error *err)
{
    const sph2d_params *p = &s->prm;
    const double c0 = s->c0, rho0 = s->rho0, dx = p->dx, h = p->h;
    char eos[1024], b1[40], b2[40], b3[40], b4[40], b5[40], b6[40], b7[40];
    if (!(isfinite(c0) && c0 > 0.0 && isfinite(rho0) && rho0 > 0.0)) {
        sph2d_eos_describe(s, eos, sizeof eos);
        return sph2d_error_set(err, SPH2D_ERR_INPUT,
                               "%s: %s: its reference state c0 = %s m/s, rho0 = %s kg/m3 must be "
                               "finite and > 0",
                               src, eos, num(b1, c0), num(b2, rho0));
    }
    if (!(h >= SPH2D_H_OVER_DX_MIN * dx && h <= SPH2D_H_OVER_DX_MAX * dx))
        return sph2d_error_set(err, SPH2D_ERR_INPUT,
                               "%s: /parameters/h, dx = %s, %s m: h is %g dx; the smoothing length "
                               "must be %g to %g particle spacings",
                               src, num(b1, h), num(b2, dx), h / dx, SPH2D_H_OVER_DX_MIN,
                               SPH2D_H_OVER_DX_MAX);
    /* h against the domain: a kernel wider than the domain smooths nothing, and the
     * neighbour grid (cells about h wide) of a domain of more than SPH2D_DOMAIN_H2_MAX h^2
     * could not be held */
    const double wx = p->domain_xmax - p->domain_xmin, wy = p->domain_ymax - p->domain_ymin;
    if (!(h <= (wx > wy ? wx : wy) && (wx / h) * (wy / h) <= SPH2D_DOMAIN_H2_MAX))
        return sph2d_error_set(err, SPH2D_ERR_INPUT,
                               "%s: /parameters/h = %s m against the domain /parameters/domain_xmin, "
                               "domain_xmax, domain_ymin, domain_ymax = %s, %s, %s, %s m (%s x "
                               "%s m): h must be at most its larger side and the domain at most "
                               "%g h^2",
                               src, num(b1, h), num(b2, p->domain_xmin), num(b3, p->domain_xmax),
                               num(b4, p->domain_ymin), num(b5, p->domain_ymax), num(b6, wx),
                               num(b7, wy), SPH2D_DOMAIN_H2_MAX);
    /* the time step: the variable one is about the acoustic step at rest, cfl h / c0 (it
     * is cfl h / (c + |v| + mu), smaller once anything moves); either must finish the run
     * within SPH2D_STEP_BUDGET steps */
    const double ref = p->cfl * h / c0;
    if (p->dt_fixed > 0.0 && !(p->dt_fixed >= SPH2D_DT_COLLAPSE * ref)) {
        sph2d_eos_describe(s, eos, sizeof eos);
        return sph2d_error_set(err, SPH2D_ERR_INPUT,
                               "%s: /parameters/dt_fixed = %s s: below %g of the acoustic step "
                               "cfl h / c0 = %g s (cfl = %s, h = %s m, c0 = %s m/s of %s), what "
                               "a variable step calls a collapse",
                               src, num(b1, p->dt_fixed), SPH2D_DT_COLLAPSE, ref,
                               num(b3, p->cfl), num(b4, h), num(b5, c0), eos);
    }
    const double dt = p->dt_fixed > 0.0 ? p->dt_fixed : ref, steps = p->t_end / dt;
    if (!(steps <= SPH2D_STEP_BUDGET)) {
        if (p->dt_fixed > 0.0)
            return sph2d_error_set(err, SPH2D_ERR_INPUT,
                                   "%s: /parameters/dt_fixed = %s s: t_end = %s s would take %.3g "
                                   "steps, more than the %g a run may take",
                                   src, num(b1, p->dt_fixed), num(b2, p->t_end), steps,
                                   SPH2D_STEP_BUDGET);
        sph2d_eos_describe(s, eos, sizeof eos);
        return sph2d_error_set(err, SPH2D_ERR_INPUT,
                               "%s: /parameters/cfl = %s, h = %s m, t_end = %s s with c0 = %s m/s "
                               "of %s: the acoustic step cfl h / c0 = %g s would take %.3g steps "
                               "to t_end, more than the %g a run may take",
                               src, num(b1, p->cfl), num(b2, h), num(b3, p->t_end), num(b4, c0),
                               eos, ref, steps, SPH2D_STEP_BUDGET);
    }
    return SPH2D_OK;
}

/* A hydrostatic start the EOS could not make (a column no density holds, a pressure beyond
 * its range) comes from the case's parameters, not from the run: the surface height and the
 * EOS's parameters are named, the EOS's own words kept after them. */
int sph2d_hydrostatic_refused(const sph2d_sim *s, const char *src, sph2d_error *err)
{
    if (err == NULL)
        return SPH2D_ERR_INPUT;
    char eos[1024], why[sizeof err->message];
    snprintf(why, sizeof why, "%s", err->message);
    sph2d_eos_describe(s, eos, sizeof eos);
    sph2d_error_clear(err); /* this message replaces the EOS's, which it quotes */
    char b1[40], b2[40];
    return sph2d_error_set(err, SPH2D_ERR_INPUT,
                           "%s: /parameters/hydrostatic_surface_y = %s m, gravity_y = %s m s-2 "
                           "with %s: the hydrostatic start failed (%s)",
                           src, num(b1, s->prm.hydrostatic_surface_y), num(b2, s->prm.gravity_y),
                           eos, why);
}

/* A body's particles move with it: its own fields are what the file holds, so the body is
 * checked before its particles. */
static int bodies_plausible(const sph2d_sim *s, const char *src, sph2d_error *err)
{
    const double c0 = s->c0;
    for (size_t k = 0; k < s->n_bodies; k++) {
        const sph2d_rbody *b = &s->bodies[k];
        /* a free body's constant external load alone, unresisted over the run (Newton-Euler,
         * dV/dt = F/M, d omega/dt = T/I_G), must not bring its particles to the sound
         * speed: the fluid and walls would stop it only through a collapse of the step */
        if (b->def.motion != SPH2D_BODY_IMPOSED && b->def.mass > 0.0 && b->def.inertia > 0.0) {
            const double te = s->prm.t_end;
            double vl = hypot(b->def.fx_ext, b->def.fy_ext) / b->def.mass * te +
                        fabs(b->def.torque_ext) / b->def.inertia * te * b->reach;
            if (!(vl < c0)) {
                char b1[40], b2[40], b3[40];
                return sph2d_error_set(err, SPH2D_ERR_INPUT,
                                       "%s: /bodies/%zu/force_x, force_y, torque = %s, %s, %s (%s, "
                                       "mass %g kg/m, inertia %g kg m): alone over t_end = %g s "
                                       "the load would bring its particles (up to %g m from G) "
                                       "to %g m/s, not below the sound speed c0 = %g m/s",
                                       src, k, num(b1, b->def.fx_ext), num(b2, b->def.fy_ext),
                                       num(b3, b->def.torque_ext),
                                       b->def.name ? b->def.name : "unnamed", b->def.mass,
                                       b->def.inertia, te, b->reach, vl, c0);
            }
        }
        double v = hypot(b->vx, b->vy) + fabs(b->omega) * b->reach;
        if (v < c0)
            continue;
        char b1[40], b2[40], b3[40], eos[1024];
        const char *name = b->def.name ? b->def.name : "unnamed";
        if (b->def.motion == SPH2D_BODY_IMPOSED)
            return sph2d_error_set(err, SPH2D_ERR_INPUT,
                                   "%s: /bodies/%zu (%s): its series /bodies/%zu/vx, vy, omega give "
                                   "vx = %s, vy = %s, omega = %s at t = 0: its particles (up to "
                                   "%g m from G) would start at %g m/s, not below the sound speed "
                                   "c0 = %g m/s of %s",
                                   src, k, name, k, num(b1, b->vx), num(b2, b->vy),
                                   num(b3, b->omega), b->reach, v, c0, eos_of(s, eos, sizeof eos));
        return sph2d_error_set(err, SPH2D_ERR_INPUT,
                               "%s: /bodies/%zu/vx, vy, omega = %s, %s, %s (%s): its particles "
                               "(up to %g m from G) would start at %g m/s, not below the sound "
                               "speed c0 = %g m/s of %s",
                               src, k, num(b1, b->vx), num(b2, b->vy), num(b3, b->omega), name,
                               b->reach, v, c0, eos_of(s, eos, sizeof eos));
    }
    return SPH2D_OK;
}

/* The EOS's state at every particle finite: an EOS whose parameters overflow (c0 = 1e300)
 * gives NaN pressures, which walls without fluid would carry to the end of a run. */
static int eos_state_finite(const sph2d_sim *s, const char *src, sph2d_error *err)
{
    const sph2d_particles *pa = &s->pa;
    for (size_t i = 0; i < pa->n; i++) {
        if (isfinite(pa->p[i]) && isfinite(pa->c[i]) && isfinite(pa->rho[i]))
            continue;
        char eos[1024], b1[40];
        sph2d_eos_describe(s, eos, sizeof eos);
        return sph2d_error_set(err, SPH2D_ERR_INPUT,
                               "%s: %s gives p = %g Pa, c = %g m/s at particle %zu (rho = %s "
                               "kg/m3%s): not finite, so its parameters are out of any physical "
                               "range",
                               src, eos, pa->p[i], pa->c[i], i, num(b1, pa->rho[i]),
                               s->prm.hydrostatic_init ? ", from the hydrostatic start" : "");
    }
    return SPH2D_OK;
}

int sph2d_start_plausible(const sph2d_sim *s, const char *src, sph2d_error *err)
{
    const sph2d_particles *pa = &s->pa; /* still in the case's order: pa->id[i] == i */
    const sph2d_params *p = &s->prm;
    const double c0 = s->c0, rho0 = s->rho0, dx = p->dx;
    int rc;
    if ((rc = eos_state_finite(s, src, err)) != SPH2D_OK || (rc = bodies_plausible(s, src, err)) != SPH2D_OK)
        return rc;
    const double m0 = rho0 * dx * dx;
    for (size_t i = 0; i < pa->n; i++) {
        double v = hypot(pa->vx[i], pa->vy[i]);
        if (!(v < c0)) {
            char b1[40], b2[40], eos[1024];
            return sph2d_error_set(err, SPH2D_ERR_INPUT,
                                   "%s: /particles/vx[%zu] = %s, vy[%zu] = %s: the speed %g m/s is "
                                   "not below the sound speed c0 = %g m/s of %s (a weakly "
                                   "compressible flow runs at a tenth of it)",
                                   src, i, num(b1, pa->vx[i]), i, num(b2, pa->vy[i]), v, c0,
                                   eos_of(s, eos, sizeof eos));
        }
        if (!(pa->c[i] >= 0.5 * c0 && pa->c[i] <= 2.0 * c0)) {
            char eos[1024], b1[40];
            sph2d_eos_describe(s, eos, sizeof eos);
            if (p->hydrostatic_init && pa->y[i] < p->hydrostatic_surface_y)
                return sph2d_error_set(err, SPH2D_ERR_INPUT,
                                       "%s: /parameters/hydrostatic_surface_y = %s m: the "
                                       "hydrostatic start gives particle %zu, %g m below it, rho = "
                                       "%g kg/m3, where the sound speed of %s, %g m/s, is not "
                                       "within a factor 2 of c0 = %g m/s",
                                       src, num(b1, p->hydrostatic_surface_y), i,
                                       p->hydrostatic_surface_y - pa->y[i], pa->rho[i], eos,
                                       pa->c[i], c0);
            return sph2d_error_set(err, SPH2D_ERR_INPUT,
                                   "%s: /particles/rho[%zu] = %s kg/m3 (rho0 = %g): the sound "
                                   "speed of %s there, %g m/s, is not within a factor 2 of c0 = "
                                   "%g m/s: a weakly compressible start is within a few per cent "
                                   "of rho0",
                                   src, i, num(b1, pa->rho[i]), rho0, eos, pa->c[i], c0);
        }
        if (!(pa->mass[i] >= SPH2D_MASS_FACTOR_MIN * m0 && pa->mass[i] <= SPH2D_MASS_FACTOR_MAX * m0)) {
            char eos[1024];
            return sph2d_error_set(err, SPH2D_ERR_INPUT,
                                   "%s: /particles/mass[%zu] = %g kg/m: not within %g to %g times "
                                   "rho0 dx^2 = %g kg/m, with rho0 = %g kg/m3 of %s and "
                                   "/parameters/dx = %g m (a particle stands for about dx^2 of its "
                                   "phase)",
                                   src, i, pa->mass[i], SPH2D_MASS_FACTOR_MIN, SPH2D_MASS_FACTOR_MAX, m0,
                                   rho0, eos_of(s, eos, sizeof eos), dx);
        }
    }
    return SPH2D_OK;
}

int sph2d_time_step_plausible(const sph2d_sim *s, double dt, sph2d_error *err)
{
    if (s->prm.dt_fixed > 0.0)
        return SPH2D_OK;
    const double ref = s->prm.cfl * s->prm.h / s->c0; /* the acoustic step at rest */
    if (dt >= SPH2D_DT_COLLAPSE * ref && s->time + dt > s->time)
        return SPH2D_OK;
    /* the particle that set it: the largest acceleration when the force limit is the
     * smaller, else the largest c + |v| + mu (storage order breaks ties: deterministic) */
    const sph2d_particles *pa = &s->pa;
    const double h = s->prm.h;
    const int by_force = s->amax > 0.0 && sqrt(h / s->amax) < h / (s->cmax + s->vmax + s->mumax);
    size_t worst = 0;
    double top = -1.0;
    for (size_t k = 0; k < pa->n; k++) {
        double q = by_force ? hypot(pa->ax[k], pa->ay[k])
                            : pa->c[k] + hypot(pa->vx[k], pa->vy[k]) + pa->mumax[k];
        if (by_force && pa->kind[k] != SPH2D_FLUID) /* walls' reactions set no limit */
            continue;
        if (isnan(q)) { /* a NaN set it: that particle */
            top = q, worst = k;
            break;
        }
        if (q > top)
            top = q, worst = k;
    }
    return sph2d_error_set(err, SPH2D_ERR_UNSTABLE,
                           "instability at step %lld, t = %.9g s: the time step collapsed to %g s "
                           "(%g of the acoustic step cfl h / c0 = %g s%s), set by particle %d (%s) "
                           "with %s = %g: x = %g, y = %g, vx = %g, vy = %g, rho = %g",
                           (long long)s->step, s->time, dt, dt / ref, ref,
                           s->time + dt > s->time ? "" : "; t no longer advances", pa->id[worst],
                           pa->kind[worst] == SPH2D_FLUID ? "fluid" : "boundary",
                           by_force ? "|a|" : "c + |v| + mu", top, pa->x[worst], pa->y[worst],
                           pa->vx[worst], pa->vy[worst], pa->rho[worst]);
}
