/* The bodies of a case: their release and their physical checks (/particles/body, /bodies). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include "bodies.h"
#include "case_check.h"

void sph2d_case_free_bodies(sph2d_case *c)
{
    for (size_t k = 0; c->bodies && k < c->n_bodies; k++) {
        sph2d_body *b = &c->bodies[k];
        free(b->name), free(b->t), free(b->svx), free(b->svy), free(b->somega);
        free(b->ox), free(b->oy);
    }
    free(c->bodies);
    c->bodies = NULL;
    c->n_bodies = 0;
}

/* The names messages give: the legacy files' /motions and /particles/motion, or /bodies. */
static const char *group(const sph2d_case *c) { return c->legacy_motions ? "/motions" : "/bodies"; }
static const char *index_field(const sph2d_case *c)
{
    return c->legacy_motions ? "/particles/motion" : "/particles/body";
}

static int check_index(const chk *k, const sph2d_case *c)
{
    for (size_t i = 0; c->body != NULL && i < c->n; i++) {
        int32_t m = c->body[i];
        if (m == -1)
            continue;
        if (m < -1 || (size_t)m >= c->n_bodies)
            return sph2d_error_set(k->err, SPH2D_ERR_INPUT,
                                   "%s: %s[%zu] = %d: must be -1 (fixed) or the index of a group of "
                                   "%s (the case has %zu)",
                                   k->where, index_field(c), i, (int)m, group(c), c->n_bodies);
        if (c->kind[i] != SPH2D_BOUNDARY)
            return sph2d_error_set(k->err, SPH2D_ERR_INPUT,
                                   "%s: %s[%zu] = %d: only boundary particles (kind 1) move, "
                                   "/particles/kind[%zu] = %u",
                                   k->where, index_field(c), i, (int)m, i, (unsigned)c->kind[i]);
    }
    return SPH2D_OK;
}

static int finite_attr(const chk *k, const char *gpath, const char *name, double v)
{
    char b[40];
    if (isfinite(v))
        return SPH2D_OK;
    return sph2d_error_set(k->err, SPH2D_ERR_INPUT, "%s: %s/%s = %s: must be finite", k->where,
                           gpath, name, sph2d_chk_num(b, v));
}

/* The imposed motion's series: finite, strictly increasing times, enough samples for the
 * interpolation, and covering the run (a legacy motion is held at its ends instead). */
static int check_series(const chk *k, const sph2d_case *c, const sph2d_body *b, const char *gpath)
{
    char f[4][96];
    const char *names[4] = {"t", "vx", "vy", "omega"};
    for (int j = 0; j < 4; j++)
        snprintf(f[j], sizeof f[j], "%s/%s", gpath, names[j]);
    if (b->n < 1 || !b->t || !b->svx || !b->svy)
        return sph2d_error_set(k->err, SPH2D_ERR_INPUT,
                               "%s: %s has %zu values: a motion needs at least one sample", k->where,
                               f[0], b->n);
    int rc;
    if ((rc = sph2d_chk_array(k, f[0], b->t, b->n, 0)) || (rc = sph2d_chk_array(k, f[1], b->svx, b->n, 0)) ||
        (rc = sph2d_chk_array(k, f[2], b->svy, b->n, 0)) ||
        (b->somega && (rc = sph2d_chk_array(k, f[3], b->somega, b->n, 0))))
        return rc;
    char b1[40], b2[40];
    for (size_t i = 1; i < b->n; i++)
        if (!(b->t[i] > b->t[i - 1]))
            return sph2d_error_set(k->err, SPH2D_ERR_INPUT,
                                   "%s: %s[%zu] = %s: must be > t[%zu] = %s (times increase strictly)",
                                   k->where, f[0], i, sph2d_chk_num(b1, b->t[i]), i - 1,
                                   sph2d_chk_num(b2, b->t[i - 1]));
    if (b->interpolation != SPH2D_INTERP_LINEAR && b->interpolation != SPH2D_INTERP_CUBIC)
        return sph2d_error_set(k->err, SPH2D_ERR_INPUT, "%s: %s/interpolation = %d: not linear or cubic",
                               k->where, gpath, b->interpolation);
    if (b->interpolation == SPH2D_INTERP_CUBIC && b->n < 3)
        return sph2d_error_set(k->err, SPH2D_ERR_INPUT,
                               "%s: %s has %zu values: a cubic interpolation needs at least 3 (or "
                               "say interpolation = \"linear\")",
                               k->where, f[0], b->n);
    const double t_end = c->params.t_end;
    /* times near the run (the integral placing the body keeps its precision) and spaced no
     * finer than the shortest step a run may take (sph2d.h) */
    const double reach = SPH2D_SERIES_REACH * t_end, gap = t_end / SPH2D_STEP_BUDGET;
    char b3[40], b4[40];
    for (size_t i = 0; i < b->n; i++)
        if (!(fabs(b->t[i]) <= reach))
            return sph2d_error_set(k->err, SPH2D_ERR_INPUT,
                                   "%s: %s[%zu] = %s: the series' times must lie within %s s of "
                                   "t = 0 (%g t_end, t_end = %s s)",
                                   k->where, f[0], i, sph2d_chk_num(b1, b->t[i]),
                                   sph2d_chk_num(b2, reach), SPH2D_SERIES_REACH,
                                   sph2d_chk_num(b3, t_end));
    for (size_t i = 1; i < b->n; i++)
        if (!(b->t[i] - b->t[i - 1] >= gap))
            return sph2d_error_set(k->err, SPH2D_ERR_INPUT,
                                   "%s: %s[%zu] = %s: %s s after t[%zu] = %s; samples must be at "
                                   "least t_end / %g = %s s apart (the shortest step a run may take)",
                                   k->where, f[0], i, sph2d_chk_num(b1, b->t[i]),
                                   sph2d_chk_num(b4, b->t[i] - b->t[i - 1]), i - 1,
                                   sph2d_chk_num(b2, b->t[i - 1]), SPH2D_STEP_BUDGET,
                                   sph2d_chk_num(b3, gap));
    if (!b->hold && b->n >= 2 && !(b->t[0] <= 0.0 && b->t[b->n - 1] >= t_end))
        return sph2d_error_set(k->err, SPH2D_ERR_INPUT,
                               "%s: %s spans [%s, %s] s: it must cover the run, [0, t_end = %g] s "
                               "(a single sample is a constant velocity)",
                               k->where, f[0], sph2d_chk_num(b1, b->t[0]),
                               sph2d_chk_num(b2, b->t[b->n - 1]), t_end);
    return SPH2D_OK;
}

/* 1 when (x, y) is inside the polygon, or within tol of its edges (even-odd rule). */
static int inside_polygon(const double *px, const double *py, size_t n, double x, double y, double tol)
{
    int in = 0;
    for (size_t i = 0, j = n - 1; i < n; j = i++) {
        double ex = px[i] - px[j], ey = py[i] - py[j], l2 = ex * ex + ey * ey;
        double a = l2 > 0 ? ((x - px[j]) * ex + (y - py[j]) * ey) / l2 : 0.0;
        a = a < 0 ? 0 : a > 1 ? 1 : a;
        double dx = x - (px[j] + a * ex), dy = y - (py[j] + a * ey);
        if (dx * dx + dy * dy <= tol * tol)
            return 1;
        if ((py[i] > y) != (py[j] > y) && x < px[j] + (y - py[j]) * ex / ey)
            in = !in;
    }
    return in;
}

/* The outline: a closed polygon (3 vertices or more, non-zero area) enclosing every particle
 * of the body (within a thousandth of dx: a particle drawn on the outline counts). */
static int check_outline(const chk *k, const sph2d_case *c, size_t m, const sph2d_body *b,
                         const char *gpath)
{
    char fx[96], fy[96], bn[40];
    snprintf(fx, sizeof fx, "%s/outline_x", gpath);
    snprintf(fy, sizeof fy, "%s/outline_y", gpath);
    if (b->n_outline == 0)
        return SPH2D_OK;
    int rc;
    if (b->n_outline < 3 || !b->ox || !b->oy)
        return sph2d_error_set(k->err, SPH2D_ERR_INPUT,
                               "%s: %s has %zu vertices: an outline is a closed polygon of 3 or more",
                               k->where, fx, b->n_outline);
    if ((rc = sph2d_chk_array(k, fx, b->ox, b->n_outline, 0)) ||
        (rc = sph2d_chk_array(k, fy, b->oy, b->n_outline, 0)))
        return rc;
    if (!(fabs(sph2d_polygon_area2(b->ox, b->oy, b->n_outline)) > 0.0))
        return sph2d_error_set(k->err, SPH2D_ERR_INPUT, "%s: %s, outline_y enclose no area",
                               k->where, fx);
    if (!(b->outline_support >= 1.0 && b->outline_support <= SPH2D_PROBE_SUPPORT_MAX))
        return sph2d_error_set(k->err, SPH2D_ERR_INPUT,
                               "%s: %s/outline_support = %s: must be in [1, %d] (kernel supports)",
                               k->where, gpath, sph2d_chk_num(bn, b->outline_support),
                               SPH2D_PROBE_SUPPORT_MAX);
    if (!(b->outline_inset >= 0.0 && isfinite(b->outline_inset)))
        return sph2d_error_set(k->err, SPH2D_ERR_INPUT, "%s: %s/outline_inset = %s: must be >= 0 [m]",
                               k->where, gpath, sph2d_chk_num(bn, b->outline_inset));
    /* wherever the body goes, a vertex farther from G than the domain's diagonal lies
     * outside the domain; and the samples every SPH2D_OUTLINE_DS_DX dx along the outline
     * (body_surface.c) must stay countable */
    const sph2d_params *p = &c->params;
    const double diag = hypot(p->domain_xmax - p->domain_xmin, p->domain_ymax - p->domain_ymin);
    const double ds = SPH2D_OUTLINE_DS_DX * p->dx;
    double samples = 0.0;
    for (size_t i = 0; i < b->n_outline; i++) {
        size_t j = (i + 1) % b->n_outline;
        if (!(hypot(b->ox[i], b->oy[i]) <= diag)) {
            char by[40];
            return sph2d_error_set(k->err, SPH2D_ERR_INPUT,
                                   "%s: %s[%zu] = %s, outline_y[%zu] = %s: the vertex is farther "
                                   "from G than the domain's diagonal, %g m (outside the domain "
                                   "wherever the body goes)",
                                   k->where, fx, i, sph2d_chk_num(bn, b->ox[i]), i,
                                   sph2d_chk_num(by, b->oy[i]), diag);
        }
        samples += ceil(hypot(b->ox[j] - b->ox[i], b->oy[j] - b->oy[i]) / ds);
    }
    if (!(samples <= SPH2D_OUTLINE_SAMPLES_MAX))
        return sph2d_error_set(k->err, SPH2D_ERR_INPUT,
                               "%s: %s, outline_y: %.0f pressure samples (one every %g dx = %g m, "
                               "/parameters/dx = %g m, along its %zu edges), more than %g",
                               k->where, fx, samples, SPH2D_OUTLINE_DS_DX, ds, c->params.dx,
                               b->n_outline, SPH2D_OUTLINE_SAMPLES_MAX);
    if (!(b->outline_inset <= diag))
        return sph2d_error_set(k->err, SPH2D_ERR_INPUT,
                               "%s: %s/outline_inset = %s: the samples would lie farther out than "
                               "the domain's diagonal, %g m",
                               k->where, gpath, sph2d_chk_num(bn, b->outline_inset), diag);
    double cs = cos(b->angle), sn = sin(b->angle), tol = 1e-3 * c->params.dx;
    for (size_t i = 0; i < c->n; i++) {
        if (c->body == NULL || c->body[i] != (int32_t)m)
            continue;
        double rx = c->x[i] - b->cx, ry = c->y[i] - b->cy;
        double u = cs * rx + sn * ry, v = -sn * rx + cs * ry; /* the body frame */
        if (!inside_polygon(b->ox, b->oy, b->n_outline, u, v, tol)) {
            char bx[40], by[40], gx[40], gy[40], ga[40];
            return sph2d_error_set(k->err, SPH2D_ERR_INPUT,
                                   "%s: %s, outline_y do not enclose the body's particle %zu "
                                   "(/particles/body[%zu] = %zu, x[%zu] = %s, y[%zu] = %s; u = "
                                   "%g, v = %g m in the frame of %s/cx, cy, angle = %s, %s, %s)",
                                   k->where, fx, i, i, m, i, sph2d_chk_num(bx, c->x[i]), i,
                                   sph2d_chk_num(by, c->y[i]), u, v, gpath,
                                   sph2d_chk_num(gx, b->cx), sph2d_chk_num(gy, b->cy),
                                   sph2d_chk_num(ga, b->angle));
        }
    }
    return SPH2D_OK;
}

static int check_body(const chk *k, const sph2d_case *c, size_t m)
{
    const sph2d_body *b = &c->bodies[m];
    char gpath[64], bv[40];
    snprintf(gpath, sizeof gpath, "%s/%zu", group(c), m);
    size_t np = 0;
    for (size_t i = 0; c->body != NULL && i < c->n; i++)
        np += c->body[i] == (int32_t)m;
    if (np == 0)
        return sph2d_error_set(k->err, SPH2D_ERR_INPUT,
                               "%s: %s has no particles: no %s entry is %zu", k->where, gpath,
                               index_field(c), m);
    const char *an[9] = {"cx", "cy", "angle", "vx", "vy", "omega", "force_x", "force_y", "torque"};
    const double av[9] = {b->cx, b->cy, b->angle, b->vx, b->vy, b->omega, b->fx_ext, b->fy_ext, b->torque_ext};
    int rc;
    for (int j = 0; j < 9; j++)
        if ((rc = finite_attr(k, gpath, an[j], av[j])))
            return rc;
    if (b->motion != SPH2D_BODY_FREE && b->motion != SPH2D_BODY_IMPOSED)
        return sph2d_error_set(k->err, SPH2D_ERR_INPUT, "%s: %s/motion = %d: not free or imposed",
                               k->where, gpath, b->motion);
    const char *mn[2] = {"mass", "inertia"};
    const double mv[2] = {b->mass, b->inertia};
    for (int j = 0; j < 2; j++) {
        int ok = b->motion == SPH2D_BODY_FREE ? mv[j] > 0 && isfinite(mv[j]) : mv[j] >= 0 && isfinite(mv[j]);
        if (!ok)
            return sph2d_error_set(k->err, SPH2D_ERR_INPUT, "%s: %s/%s = %s: must be %s", k->where,
                                   gpath, mn[j], sph2d_chk_num(bv, mv[j]),
                                   b->motion == SPH2D_BODY_FREE ? "> 0 for a free body"
                                                                : ">= 0 (0: not given)");
    }
    if (b->fixed < 0 || b->fixed > (SPH2D_DOF_X | SPH2D_DOF_Y | SPH2D_DOF_ROTATION))
        return sph2d_error_set(k->err, SPH2D_ERR_INPUT,
                               "%s: %s/fixed = %d: a mask of 1 (x), 2 (y) and 4 (rotation)", k->where,
                               gpath, b->fixed);
    if (b->motion == SPH2D_BODY_IMPOSED && (rc = check_series(k, c, b, gpath)))
        return rc;
    if (b->motion == SPH2D_BODY_FREE && b->n > 0)
        return sph2d_error_set(k->err, SPH2D_ERR_INPUT,
                               "%s: %s/t: a free body has no motion series (motion = \"free\")",
                               k->where, gpath);
    const sph2d_params *p = &c->params;
    if (!(b->cx >= p->domain_xmin && b->cx <= p->domain_xmax && b->cy >= p->domain_ymin &&
          b->cy <= p->domain_ymax) && !c->legacy_motions) {
        char by[40];
        return sph2d_error_set(k->err, SPH2D_ERR_INPUT, "%s: %s/cx, cy = %s, %s: outside the domain",
                               k->where, gpath, sph2d_chk_num(bv, b->cx), sph2d_chk_num(by, b->cy));
    }
    return check_outline(k, c, m, b, gpath);
}

int sph2d_chk_bodies(const chk *k, const sph2d_case *c)
{
    if (c->n_bodies > 0 && c->bodies == NULL)
        return sph2d_error_set(k->err, SPH2D_ERR_INPUT, "%s: %s: not allocated", k->where, group(c));
    int rc = check_index(k, c);
    for (size_t m = 0; m < c->n_bodies && rc == SPH2D_OK; m++)
        rc = check_body(k, c, m);
    return rc;
}
