/* Finding solid-solid contacts: the distance from a free body's outline to the walls' and
 * the other bodies' particles nearest it (cell list of the fixed walls, built once). */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "bodies.h"
#include "contact.h"
#include "sim.h"

/* The walls are binned in cells of at least this many spacings; the cells' count is kept
 * below SPH2D_CONTACT_MAX_CELLS by enlarging them (a far-flung domain). */
#define CELL_SPACINGS 2.0
#define SPH2D_CONTACT_MAX_CELLS 4000000.0

static int build_wall_cells(sph2d_contact_index *ix, double dx)
{
    double xmin = INFINITY, ymin = INFINITY, xmax = -INFINITY, ymax = -INFINITY;
    for (size_t k = 0; k < ix->n_wall; k++) {
        xmin = fmin(xmin, ix->wx[k]), xmax = fmax(xmax, ix->wx[k]);
        ymin = fmin(ymin, ix->wy[k]), ymax = fmax(ymax, ix->wy[k]);
    }
    if (ix->n_wall == 0)
        xmin = ymin = xmax = ymax = 0.0;
    double cell = CELL_SPACINGS * dx;
    while (((xmax - xmin) / cell + 1.0) * ((ymax - ymin) / cell + 1.0) > SPH2D_CONTACT_MAX_CELLS)
        cell *= 2.0;
    ix->x0 = xmin, ix->y0 = ymin, ix->cell = cell;
    ix->nx = (int32_t)((xmax - xmin) / cell) + 1;
    ix->ny = (int32_t)((ymax - ymin) / cell) + 1;
    size_t nc = (size_t)ix->nx * (size_t)ix->ny;
    ix->start = calloc(nc + 1, sizeof *ix->start);
    ix->idx = malloc((ix->n_wall ? ix->n_wall : 1) * sizeof *ix->idx);
    int32_t *cellof = malloc((ix->n_wall ? ix->n_wall : 1) * sizeof *cellof);
    if (!ix->start || !ix->idx || !cellof) {
        free(cellof);
        return SPH2D_ERR_NOMEM;
    }
    for (size_t k = 0; k < ix->n_wall; k++) {
        int32_t cx = (int32_t)((ix->wx[k] - xmin) / cell), cy = (int32_t)((ix->wy[k] - ymin) / cell);
        cellof[k] = cy * ix->nx + cx;
        ix->start[cellof[k] + 1]++;
    }
    for (size_t c = 0; c < nc; c++)
        ix->start[c + 1] += ix->start[c];
    /* counting sort, stable: a cell lists its particles in the case's order */
    int32_t *fill = malloc(nc * sizeof *fill);
    if (!fill) {
        free(cellof);
        return SPH2D_ERR_NOMEM;
    }
    memcpy(fill, ix->start, nc * sizeof *fill);
    for (size_t k = 0; k < ix->n_wall; k++)
        ix->idx[fill[cellof[k]]++] = (int32_t)k;
    free(fill);
    free(cellof);
    return SPH2D_OK;
}

int sph2d_contacts_init(sph2d_sim *s, sph2d_error *err)
{
    sph2d_contacts *ct = &s->ct;
    memset(ct, 0, sizeof *ct);
    if (s->contact == NULL)
        return SPH2D_OK;
    ct->law = sph2d_instance_functions(s->contact);
    ct->state = sph2d_instance_state(s->contact);
    ct->id = sph2d_instance_descriptor(s->contact)->id;
    for (size_t k = 0; k < s->n_bodies; k++) {
        const sph2d_body *d = &s->bodies[k].def;
        if (d->motion == SPH2D_BODY_FREE && d->n_outline < 3)
            return sph2d_error_set(err, SPH2D_ERR_INPUT,
                                   "/bodies/%zu (%s): a free body needs an outline (/bodies/outline) "
                                   "when /plugins/contact names a law ('%s'): the contact is found "
                                   "on the body's surface",
                                   k, d->name ? d->name : "unnamed", ct->id);
    }
    sph2d_contact_index *ix = &ct->ix;
    const sph2d_particles *pa = &s->pa; /* still in the case's order */
    for (size_t i = 0; i < pa->n; i++)
        ix->n_wall += pa->kind[i] != SPH2D_FLUID && pa->body[i] < 0;
    size_t nb = s->n_bodies ? s->n_bodies : 1;
    ix->wx = malloc((ix->n_wall ? ix->n_wall : 1) * sizeof *ix->wx);
    ix->wy = malloc((ix->n_wall ? ix->n_wall : 1) * sizeof *ix->wy);
    ix->n_shell = calloc(nb, sizeof *ix->n_shell);
    ix->su = calloc(nb, sizeof *ix->su);
    ix->sv = calloc(nb, sizeof *ix->sv);
    ix->outline_reach = calloc(nb, sizeof *ix->outline_reach);
    if (!ix->wx || !ix->wy || !ix->n_shell || !ix->su || !ix->sv || !ix->outline_reach)
        goto nomem;
    size_t w = 0;
    for (size_t i = 0; i < pa->n; i++) {
        if (pa->kind[i] == SPH2D_FLUID)
            continue;
        if (pa->body[i] < 0)
            ix->wx[w] = pa->x[i], ix->wy[w++] = pa->y[i];
        else
            ix->n_shell[pa->body[i]]++;
    }
    for (size_t k = 0; k < s->n_bodies; k++) {
        ix->su[k] = malloc((ix->n_shell[k] ? ix->n_shell[k] : 1) * sizeof(double));
        ix->sv[k] = malloc((ix->n_shell[k] ? ix->n_shell[k] : 1) * sizeof(double));
        if (!ix->su[k] || !ix->sv[k])
            goto nomem;
        ix->n_shell[k] = 0;
        const sph2d_body *d = &s->bodies[k].def;
        for (size_t v = 0; v < d->n_outline; v++)
            ix->outline_reach[k] = fmax(ix->outline_reach[k], hypot(d->ox[v], d->oy[v]));
        ct->ocap = d->n_outline > ct->ocap ? d->n_outline : ct->ocap;
    }
    for (size_t i = 0; i < pa->n; i++) {
        int32_t b = pa->body[i];
        if (b >= 0 && pa->kind[i] != SPH2D_FLUID) {
            ix->su[b][ix->n_shell[b]] = pa->x0[i];
            ix->sv[b][ix->n_shell[b]++] = pa->y0[i];
        }
    }
    ct->ox = malloc((ct->ocap ? ct->ocap : 1) * sizeof *ct->ox);
    ct->oy = malloc((ct->ocap ? ct->ocap : 1) * sizeof *ct->oy);
    if (!ct->ox || !ct->oy || build_wall_cells(ix, s->prm.dx) != SPH2D_OK)
        goto nomem;
    return SPH2D_OK;
nomem:
    return sph2d_error_set(err, SPH2D_ERR_NOMEM, "out of memory setting up the contact search");
}

void sph2d_contacts_free(sph2d_sim *s)
{
    sph2d_contacts *ct = &s->ct;
    sph2d_contact_index *ix = &ct->ix;
    for (size_t k = 0; k < s->n_bodies; k++) { /* either array may be missing (out of memory) */
        if (ix->su)
            free(ix->su[k]);
        if (ix->sv)
            free(ix->sv[k]);
    }
    free(ix->su), free(ix->sv), free(ix->n_shell), free(ix->outline_reach);
    free(ix->wx), free(ix->wy), free(ix->start), free(ix->idx);
    free(ct->pairs), free(ct->sides), free(ct->out), free(ct->ox), free(ct->oy), free(ct->cand);
    memset(ct, 0, sizeof *ct);
}

/* The nearest point (qx, qy) to (x, y) on the closed polygon ox, oy of n vertices, its
 * distance (negative inside the polygon: crossing-number test) and the outward normal of
 * the edge it lies on (the polygon is counter-clockwise: case_bodies.c checks it). */
static double polygon_distance(const double *ox, const double *oy, size_t n, double x, double y,
                               double *qx, double *qy, double *ex, double *ey)
{
    double best = INFINITY;
    int inside = 0;
    for (size_t i = 0; i < n; i++) {
        size_t j = (i + 1) % n;
        double ax = ox[i], ay = oy[i], bx = ox[j] - ax, by = oy[j] - ay;
        double l2 = bx * bx + by * by;
        double t = l2 > 0.0 ? ((x - ax) * bx + (y - ay) * by) / l2 : 0.0;
        t = t < 0.0 ? 0.0 : t > 1.0 ? 1.0 : t;
        double px = ax + t * bx, py = ay + t * by;
        double d2 = (x - px) * (x - px) + (y - py) * (y - py);
        if (d2 < best) {
            double l = sqrt(l2);
            best = d2, *qx = px, *qy = py;
            *ex = l > 0.0 ? by / l : 0.0, *ey = l > 0.0 ? -bx / l : 0.0;
        }
        if ((ay > y) != (oy[j] > y) && x < ax + (y - ay) * bx / by)
            inside = !inside;
    }
    return inside ? -sqrt(best) : sqrt(best);
}

/* A candidate particle of the other side and its signed distance from the outline. */
typedef struct candidate {
    double x, y, d;
} candidate;

static int add_candidate(sph2d_contacts *ct, size_t nv, double x, double y)
{
    double qx, qy, ex, ey;
    if (ct->nc == ct->ccap) {
        size_t cap = ct->ccap ? 2 * ct->ccap : 256;
        candidate *c = realloc(ct->cand, cap * sizeof *c);
        if (c == NULL)
            return SPH2D_ERR_NOMEM;
        ct->cand = c, ct->ccap = cap;
    }
    ct->cand[ct->nc++] = (candidate){x, y, polygon_distance(ct->ox, ct->oy, nv, x, y, &qx, &qy, &ex, &ey)};
    return SPH2D_OK;
}

static void side_of_body(const sph2d_sim *s, int32_t k, sph2d_contact_side *sd)
{
    const sph2d_rbody *b = &s->bodies[k];
    const sph2d_body *d = &b->def;
    int movable = d->motion == SPH2D_BODY_FREE;
    /* material 0: the case has one material today */
    *sd = (sph2d_contact_side){SPH2D_HEADER(sph2d_contact_side), k, (uint32_t)movable, 0, 0,
                               b->gx, b->gy, b->vx, b->vy, b->omega,
                               movable ? 1.0 / d->mass : 0.0,
                               movable && !(d->fixed & SPH2D_DOF_ROTATION) ? 1.0 / d->inertia : 0.0,
                               0.0, 0.0, 0.0};
    if (movable) { /* the load without contact: fluid, gravity, external */
        sd->fx = b->fx + d->fx_ext + d->mass * s->prm.gravity_x;
        sd->fy = b->fy + d->fy_ext + d->mass * s->prm.gravity_y;
        sd->torque = b->torque + d->torque_ext;
    } else {
        sd->fx = b->fx, sd->fy = b->fy, sd->torque = b->torque;
    }
}

/* A particle's weight in the fit of the other side's surface: (1 - 2u)^2 for u = (d - d*)/dx
 * below 1/2, d its distance from the outline and d* the nearest one's, so the first layer
 * alone counts (the next is dx further) and the weights, hence the normal, change
 * continuously as the body moves along a wall of particles (a nearest-particle normal would
 * turn in jumps of one spacing: a facetted wall, each facet an inelastic impact). */
static double surface_weight(const candidate *c, double dmin, double dx)
{
    double u = (c->d - dmin) / dx;
    return u < 0.5 ? (1.0 - 2.0 * u) * (1.0 - 2.0 * u) : 0.0;
}

/* The contact of body a with the other side whose candidate particles are in ct->cand:
 *   - the other side's surface near the body: the weighted least-squares line through its
 *     particles nearest the outline (their weighted principal axis, weights above): n is its
 *     normal, towards the body's centre; one particle alone gives n from it to the outline;
 *   - that surface lies dx/2 beyond the line, so gap = min over the outline's vertices v of
 *     n.(v - c) - dx/2, c the particles' centroid; the contact point is that vertex (the mean
 *     of the vertices within 1e-6 dx of the minimum: the middle of a face lying flat).
 * Pushed when gap < dx. */
static int push_pair(sph2d_sim *s, int32_t a, int32_t other, sph2d_error *err)
{
    sph2d_contacts *ct = &s->ct;
    const double dx = s->prm.dx;
    const sph2d_rbody *b = &s->bodies[a];
    size_t nv = b->def.n_outline, best = 0;
    if (ct->nc == 0)
        return SPH2D_OK;
    for (size_t q = 1; q < ct->nc; q++)
        if (ct->cand[q].d < ct->cand[best].d) /* strict: the first of equals in a fixed order */
            best = q;
    const candidate w = ct->cand[best];
    double cx = 0, cy = 0, m = 0, used = 0;
    for (size_t q = 0; q < ct->nc; q++) {
        double wt = surface_weight(&ct->cand[q], w.d, dx);
        cx += wt * ct->cand[q].x, cy += wt * ct->cand[q].y, m += wt, used += wt > 0.0;
    }
    cx /= m, cy /= m;
    double sxx = 0, sxy = 0, syy = 0;
    for (size_t q = 0; q < ct->nc; q++) {
        double wt = surface_weight(&ct->cand[q], w.d, dx);
        double ux = ct->cand[q].x - cx, uy = ct->cand[q].y - cy;
        sxx += wt * ux * ux, sxy += wt * ux * uy, syy += wt * uy * uy;
    }
    double nx, ny;
    if (used >= 2.0 && sxx + syy > 1e-6 * dx * dx * m) {
        double phi = 0.5 * atan2(2.0 * sxy, sxx - syy); /* the tangent's angle */
        nx = -sin(phi), ny = cos(phi);
    } else { /* one particle: from it to its nearest point of the outline */
        double qx, qy, ex, ey;
        double d = polygon_distance(ct->ox, ct->oy, nv, w.x, w.y, &qx, &qy, &ex, &ey);
        nx = qx - w.x, ny = qy - w.y;
        double l = hypot(nx, ny);
        if (d < 0.0)
            nx = -nx, ny = -ny;
        if (l > 1e-9 * dx)
            nx /= l, ny /= l;
        else
            nx = -ex, ny = -ey;
        cx = w.x, cy = w.y;
    }
    if (nx * (b->gx - cx) + ny * (b->gy - cy) < 0.0) /* towards the body */
        nx = -nx, ny = -ny;
    double lo = INFINITY;
    for (size_t v = 0; v < nv; v++)
        lo = fmin(lo, nx * (ct->ox[v] - cx) + ny * (ct->oy[v] - cy));
    double px = 0, py = 0, np = 0;
    for (size_t v = 0; v < nv; v++)
        if (nx * (ct->ox[v] - cx) + ny * (ct->oy[v] - cy) < lo + 1e-6 * dx)
            px += ct->ox[v], py += ct->oy[v], np += 1.0;
    double gap = lo - 0.5 * dx;
    if (!(gap < dx))
        return SPH2D_OK;
    if (ct->n == ct->cap) {
        size_t cap = ct->cap ? 2 * ct->cap : 8;
        sph2d_contact_pair *p = realloc(ct->pairs, cap * sizeof *p);
        if (p)
            ct->pairs = p;
        sph2d_contact_response *o = realloc(ct->out, cap * sizeof *o);
        if (o)
            ct->out = o;
        sph2d_contact_side *sd = realloc(ct->sides, 2 * cap * sizeof *sd);
        if (sd) { /* the pairs found so far point into the sides: again, where they moved */
            ct->sides = sd;
            for (size_t i = 0; i < ct->n; i++)
                ct->pairs[i].a = &sd[2 * i], ct->pairs[i].b = &sd[2 * i + 1];
        }
        if (!p || !o || !sd)
            return sph2d_error_set(err, SPH2D_ERR_NOMEM, "out of memory in the contact search");
        ct->cap = cap;
    }
    size_t i = ct->n++;
    sph2d_contact_pair *c = &ct->pairs[i];
    sph2d_contact_side *sa = &ct->sides[2 * i], *sb = &ct->sides[2 * i + 1];
    *c = (sph2d_contact_pair){SPH2D_HEADER(sph2d_contact_pair), px / np, py / np, nx, ny, gap,
                              sa, sb};
    side_of_body(s, a, sa);
    if (other >= 0)
        side_of_body(s, other, sb);
    else /* the walls' material: 0, that of every particle today */
        *sb = (sph2d_contact_side){SPH2D_HEADER(sph2d_contact_side), SPH2D_CONTACT_WALL, 0, 0, 0,
                                   c->px, c->py, 0, 0, 0, 0, 0, 0, 0, 0};
    return SPH2D_OK;
}

int sph2d_contacts_detect(sph2d_sim *s, sph2d_error *err)
{
    sph2d_contacts *ct = &s->ct;
    const sph2d_contact_index *ix = &ct->ix;
    const double dx = s->prm.dx, reach = 1.5 * dx; /* gap < dx: particle within 1.5 dx */
    ct->n = 0;
    for (size_t k = 0; k < s->n_bodies; k++) {
        const sph2d_rbody *b = &s->bodies[k];
        const sph2d_body *d = &b->def;
        if (d->motion != SPH2D_BODY_FREE)
            continue;
        size_t nv = d->n_outline;
        for (size_t v = 0; v < nv; v++)
            sph2d_body_to_world(b, d->ox[v], d->oy[v], &ct->ox[v], &ct->oy[v]);
        double R = ix->outline_reach[k] + reach;
        /* the walls, through their cells */
        ct->nc = 0;
        int32_t cx0 = (int32_t)floor((b->gx - R - ix->x0) / ix->cell);
        int32_t cx1 = (int32_t)floor((b->gx + R - ix->x0) / ix->cell);
        int32_t cy0 = (int32_t)floor((b->gy - R - ix->y0) / ix->cell);
        int32_t cy1 = (int32_t)floor((b->gy + R - ix->y0) / ix->cell);
        cx0 = cx0 < 0 ? 0 : cx0, cy0 = cy0 < 0 ? 0 : cy0;
        cx1 = cx1 >= ix->nx ? ix->nx - 1 : cx1, cy1 = cy1 >= ix->ny ? ix->ny - 1 : cy1;
        for (int32_t cy = cy0; cy <= cy1; cy++)
            for (int32_t cx = cx0; cx <= cx1; cx++) {
                int32_t c = cy * ix->nx + cx;
                for (int32_t q = ix->start[c]; q < ix->start[c + 1]; q++) {
                    double x = ix->wx[ix->idx[q]], y = ix->wy[ix->idx[q]];
                    if (hypot(x - b->gx, y - b->gy) <= R && add_candidate(ct, nv, x, y) != SPH2D_OK)
                        goto nomem;
                }
            }
        int rc = push_pair(s, (int32_t)k, SPH2D_CONTACT_WALL, err);
        if (rc != SPH2D_OK)
            return rc;
        /* the other bodies: imposed ones, and free ones of a higher index (a pair once) */
        for (size_t j = 0; j < s->n_bodies; j++) {
            const sph2d_rbody *o = &s->bodies[j];
            if (j == k || (o->def.motion == SPH2D_BODY_FREE && j < k))
                continue;
            if (hypot(o->gx - b->gx, o->gy - b->gy) > R + o->reach)
                continue;
            ct->nc = 0;
            for (size_t q = 0; q < ix->n_shell[j]; q++) {
                double x, y;
                sph2d_body_to_world(o, ix->su[j][q], ix->sv[j][q], &x, &y);
                if (hypot(x - b->gx, y - b->gy) <= R && add_candidate(ct, nv, x, y) != SPH2D_OK)
                    goto nomem;
            }
            rc = push_pair(s, (int32_t)k, (int32_t)j, err);
            if (rc != SPH2D_OK)
                return rc;
        }
    }
    return SPH2D_OK;
nomem:
    return sph2d_error_set(err, SPH2D_ERR_NOMEM, "out of memory in the contact search");
}
