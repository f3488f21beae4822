/* Case lifetime (init, particle allocation, free) and the physical checks of a case (the
 * bodies' in case_bodies.c). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "case_check.h"
#include "layout.h"

int sph2d_case_init_sized(sph2d_case *c, size_t size)
{
    if (size != sizeof *c)
        return sph2d_layout_exact("sph2d_case", size, sizeof *c, NULL);
    memset(c, 0, sizeof *c);
    c->struct_size = sizeof *c;
    sph2d_params_defaults(&c->params);
    c->format_version = SPH2D_CASE_FORMAT_VERSION;
    sph2d_plugin_choice *ch[4] = {&c->kernel, &c->eos, &c->rheology, &c->contact};
    for (int k = 0; k < 4; k++) {
        ch[k]->params = sph2d_paramset_create();
        if (ch[k]->params == NULL) {
            sph2d_case_free(c);
            return SPH2D_ERR_NOMEM;
        }
    }
    return SPH2D_OK;
}

static void free_particles(sph2d_case *c)
{
    free(c->x);
    free(c->y);
    free(c->vx);
    free(c->vy);
    free(c->rho);
    free(c->mass);
    free(c->kind);
    free(c->body);
    free(c->nx);
    free(c->ny);
    c->x = c->y = c->vx = c->vy = c->rho = c->mass = c->nx = c->ny = NULL;
    c->kind = NULL;
    c->body = NULL;
    c->n = 0;
}

int sph2d_case_alloc_particles(sph2d_case *c, size_t n)
{
    free_particles(c); /* a second call replaces the arrays instead of leaking them */
    size_t m = n ? n : 1; /* calloc(0) may return NULL, which would look like a failure */
    c->x = calloc(m, sizeof *c->x);
    c->y = calloc(m, sizeof *c->y);
    c->vx = calloc(m, sizeof *c->vx);
    c->vy = calloc(m, sizeof *c->vy);
    c->rho = calloc(m, sizeof *c->rho);
    c->mass = calloc(m, sizeof *c->mass);
    c->kind = calloc(m, sizeof *c->kind);
    c->body = calloc(m, sizeof *c->body);
    if (!c->x || !c->y || !c->vx || !c->vy || !c->rho || !c->mass || !c->kind || !c->body) {
        free_particles(c);
        return SPH2D_ERR_NOMEM;
    }
    for (size_t i = 0; i < n; i++)
        c->body[i] = -1;
    c->n = n;
    return SPH2D_OK;
}

int sph2d_case_alloc_normals(sph2d_case *c)
{
    free(c->nx);
    free(c->ny);
    size_t m = c->n ? c->n : 1;
    c->nx = calloc(m, sizeof *c->nx);
    c->ny = calloc(m, sizeof *c->ny);
    if (c->nx == NULL || c->ny == NULL) {
        free(c->nx);
        free(c->ny);
        c->nx = c->ny = NULL;
        return SPH2D_ERR_NOMEM;
    }
    return SPH2D_OK;
}

static void free_choice(sph2d_plugin_choice *ch)
{
    free(ch->file);
    sph2d_paramset_free(ch->params);
}

static void free_names(char **names, size_t n)
{
    if (names == NULL)
        return;
    for (size_t k = 0; k < n; k++)
        free(names[k]);
    free(names);
}

void sph2d_case_free(sph2d_case *c)
{
    if (c == NULL)
        return;
    free_particles(c);
    free(c->title);
    free(c->source);
    free_choice(&c->kernel);
    free_choice(&c->eos);
    free_choice(&c->rheology);
    free_choice(&c->contact);
    sph2d_case_free_bodies(c);
    sph2d_probes *pr = &c->probes;
    free(pr->px);
    free(pr->py);
    free_names(pr->pname, pr->n_pressure);
    free(pr->psupport);
    free(pr->pbody);
    free(pr->hx);
    free(pr->hy0);
    free(pr->hy1);
    free_names(pr->hname, pr->n_height);
    /* zeroed, so that a second free (or a free after a failed read) is harmless */
    memset(c, 0, sizeof *c);
}

/* ------------------------------------------------------------------ checks */

/* The shortest text that reads back as v: messages show the value the file holds, so
 * 4.0000000001 must not print as 4 next to "outside [0, 4]". */
const char *sph2d_chk_num(char buf[40], double v)
{
    snprintf(buf, 40, "%.15g", v);
    if (isfinite(v) && strtod(buf, NULL) != v)
        snprintf(buf, 40, "%.17g", v);
    return buf;
}

int sph2d_chk_fail_num(const chk *k, const char *field, size_t i, double v, const char *why)
{
    char b[40];
    return sph2d_error_set(k->err, SPH2D_ERR_INPUT, "%s: %s[%zu] = %s: %s", k->where, field, i,
                           sph2d_chk_num(b, v), why);
}

int sph2d_chk_array(const chk *k, const char *field, const double *a, size_t n, int positive)
{
    for (size_t i = 0; i < n; i++) {
        if (!isfinite(a[i]))
            return sph2d_chk_fail_num(k, field, i, a[i], "must be finite");
        if (positive && !(a[i] > 0))
            return sph2d_chk_fail_num(k, field, i, a[i], "must be > 0");
    }
    return SPH2D_OK;
}

int sph2d_chk_inside(const chk *k, const char *field, const double *a, size_t n, double lo,
                     double hi, int is_x, size_t first)
{
    char b[40], bl[40], bh[40];
    for (size_t i = 0; i < n; i++)
        if (!(a[i] >= lo && a[i] <= hi))
            return sph2d_error_set(k->err, SPH2D_ERR_INPUT,
                                   "%s: %s[%zu] = %s: outside the domain, /parameters/%s = %s, %s",
                                   k->where, field, first + i, sph2d_chk_num(b, a[i]),
                                   is_x ? "domain_xmin, domain_xmax" : "domain_ymin, domain_ymax",
                                   sph2d_chk_num(bl, lo), sph2d_chk_num(bh, hi));
    return SPH2D_OK;
}

static size_t count_choices(const char *choices)
{
    size_t n = 1;
    for (const char *s = choices; *s; s++)
        n += *s == '|';
    return n;
}

/* The core parameter table's bounds, for a case built in memory (the reader checks them
 * too, but a builder may have set any value). */
static int check_params(const chk *k, const sph2d_params *p)
{
    char where[4200]; /* a path up to PATH_MAX */
    snprintf(where, sizeof where, "%s: /parameters", k->where);
    size_t nrow;
    const sph2d_core_param *rows = sph2d_core_params(&nrow);
    for (size_t r = 0; r < nrow; r++) {
        const sph2d_core_param *row = &rows[r];
        const char *field = (const char *)p + row->offset;
        int rc = SPH2D_OK;
        if (row->spec.type == SPH2D_PARAM_DOUBLE) {
            double v;
            memcpy(&v, field, sizeof v);
            rc = sph2d_param_check_value(&row->spec, v, where, k->err);
        } else {
            int64_t v;
            memcpy(&v, field, sizeof v);
            if (row->choices != NULL) {
                if (v < 0 || (uint64_t)v >= count_choices(row->choices))
                    rc = sph2d_error_set(k->err, SPH2D_ERR_INPUT,
                                         "%s/%s = %lld: not an index of %s", where,
                                         row->spec.name, (long long)v, row->choices);
            } else {
                rc = sph2d_param_check_value(&row->spec, (double)v, where, k->err);
            }
        }
        if (rc != SPH2D_OK)
            return rc;
    }
    struct {
        const char *lo, *hi;
        double a, b;
    } dom[2] = {{"domain_xmin", "domain_xmax", p->domain_xmin, p->domain_xmax},
                {"domain_ymin", "domain_ymax", p->domain_ymin, p->domain_ymax}};
    char b1[40], b2[40], b3[40];
    for (int d = 0; d < 2; d++)
        if (!(dom[d].a < dom[d].b))
            return sph2d_error_set(k->err, SPH2D_ERR_INPUT,
                                   "%s/%s, %s = %s, %s: the first must be < the second", where,
                                   dom[d].lo, dom[d].hi, sph2d_chk_num(b1, dom[d].a),
                                   sph2d_chk_num(b2, dom[d].b));
    /* the free surface of a hydrostatic start is in the tank: one far above it would press
     * every particle to a density no EOS holds */
    if (p->hydrostatic_init && !(p->hydrostatic_surface_y >= p->domain_ymin &&
                                 p->hydrostatic_surface_y <= p->domain_ymax))
        return sph2d_error_set(k->err, SPH2D_ERR_INPUT,
                               "%s/hydrostatic_surface_y = %s: outside the domain, "
                               "/parameters/domain_ymin, domain_ymax = %s, %s",
                               where, sph2d_chk_num(b1, p->hydrostatic_surface_y),
                               sph2d_chk_num(b2, p->domain_ymin), sph2d_chk_num(b3, p->domain_ymax));
    return SPH2D_OK;
}

static int check_particles(const chk *k, const sph2d_case *c)
{
    if (c->n < 1)
        return sph2d_error_set(k->err, SPH2D_ERR_INPUT,
                               "%s: /particles has 0 particles: a case needs at least one",
                               k->where);
    if (!c->x || !c->y || !c->vx || !c->vy || !c->rho || !c->mass || !c->kind)
        return sph2d_error_set(k->err, SPH2D_ERR_INPUT,
                               "%s: /particles: particle arrays not allocated", k->where);
    const sph2d_params *p = &c->params;
    int rc;
    if ((rc = sph2d_chk_array(k, "/particles/x", c->x, c->n, 0)) ||
        (rc = sph2d_chk_array(k, "/particles/y", c->y, c->n, 0)) ||
        (rc = sph2d_chk_array(k, "/particles/vx", c->vx, c->n, 0)) ||
        (rc = sph2d_chk_array(k, "/particles/vy", c->vy, c->n, 0)) ||
        (rc = sph2d_chk_array(k, "/particles/rho", c->rho, c->n, 1)) ||
        (rc = sph2d_chk_array(k, "/particles/mass", c->mass, c->n, 1)))
        return rc;
    if ((c->nx == NULL) != (c->ny == NULL))
        return sph2d_error_set(k->err, SPH2D_ERR_INPUT,
                               "%s: /particles/normal_x and normal_y come together (one is missing)",
                               k->where);
    if (c->nx != NULL && ((rc = sph2d_chk_array(k, "/particles/normal_x", c->nx, c->n, 0)) ||
                          (rc = sph2d_chk_array(k, "/particles/normal_y", c->ny, c->n, 0))))
        return rc;
    if (p->boundary_model == SPH2D_BOUNDARY_MODEL_MDBC) {
        if (c->nx == NULL)
            return sph2d_error_set(k->err, SPH2D_ERR_INPUT,
                                   "%s: /parameters/boundary_model = mdbc needs /particles/normal_x "
                                   "and normal_y (each boundary particle's vector to the wall "
                                   "surface), which the case does not have",
                                   k->where);
        for (size_t i = 0; i < c->n; i++)
            if (c->kind[i] == SPH2D_BOUNDARY && !(c->nx[i] != 0.0 || c->ny[i] != 0.0))
                return sph2d_error_set(k->err, SPH2D_ERR_INPUT,
                                       "%s: /particles/normal_x[%zu] = normal_y[%zu] = 0: "
                                       "boundary_model = mdbc needs a boundary particle's vector "
                                       "to its wall surface",
                                       k->where, i, i);
    }
    for (size_t i = 0; i < c->n; i++)
        if (c->kind[i] != SPH2D_FLUID && c->kind[i] != SPH2D_BOUNDARY)
            return sph2d_error_set(k->err, SPH2D_ERR_INPUT,
                                   "%s: /particles/kind[%zu] = %u: must be 0 (fluid) or 1 (boundary)",
                                   k->where, i, (unsigned)c->kind[i]);
    if ((rc = sph2d_chk_inside(k, "/particles/x", c->x, c->n, p->domain_xmin, p->domain_xmax, 1, 0)) ||
        (rc = sph2d_chk_inside(k, "/particles/y", c->y, c->n, p->domain_ymin, p->domain_ymax, 0, 0)))
        return rc;
    return SPH2D_OK;
}

static int check_plugins(const chk *k, const sph2d_case *c)
{
    const sph2d_plugin_choice *ch[3] = {&c->kernel, &c->eos, &c->rheology};
    const char *kind[3] = {"kernel", "eos", "rheology"};
    for (int j = 0; j < 3; j++)
        if (ch[j]->id[0] == '\0')
            return sph2d_error_set(k->err, SPH2D_ERR_INPUT,
                                   "%s: /plugins/%s/id = \"\": a %s plugin id is required",
                                   k->where, kind[j], kind[j]);
    return SPH2D_OK;
}

static int check_probes(const chk *k, const sph2d_case *c)
{
    const sph2d_probes *pr = &c->probes;
    const sph2d_params *p = &c->params;
    int rc;
    if (pr->n_pressure > 0) {
        if (!pr->px || !pr->py)
            return sph2d_error_set(k->err, SPH2D_ERR_INPUT, "%s: /probes/pressure: not allocated",
                                   k->where);
        if ((rc = sph2d_chk_array(k, "/probes/pressure/x", pr->px, pr->n_pressure, 0)) ||
            (rc = sph2d_chk_array(k, "/probes/pressure/y", pr->py, pr->n_pressure, 0)))
            return rc;
        /* a probe fixed in space must be inside the domain; one on a body is where its body
         * takes it (body-frame coordinates), and the body's own checks hold for it */
        for (size_t i = 0; i < pr->n_pressure; i++) {
            int32_t b = pr->pbody ? pr->pbody[i] : -1;
            if (b < -1 || (b >= 0 && (size_t)b >= c->n_bodies))
                return sph2d_error_set(k->err, SPH2D_ERR_INPUT,
                                       "%s: /probes/pressure/body[%zu] = %d: must be -1 (fixed) or "
                                       "the index of a group of /bodies (the case has %zu)",
                                       k->where, i, (int)b, c->n_bodies);
            const double diag = hypot(p->domain_xmax - p->domain_xmin, p->domain_ymax - p->domain_ymin);
            if (b >= 0 && !(hypot(pr->px[i], pr->py[i]) <= diag)) {
                char bx[40], by[40];
                return sph2d_error_set(k->err, SPH2D_ERR_INPUT,
                                       "%s: /probes/pressure/x[%zu] = %s, y[%zu] = %s: on body %d, "
                                       "farther from its G than the domain's diagonal, %g m "
                                       "(outside the domain wherever the body goes)",
                                       k->where, i, sph2d_chk_num(bx, pr->px[i]), i,
                                       sph2d_chk_num(by, pr->py[i]), (int)b, diag);
            }
            if (b == -1 &&
                ((rc = sph2d_chk_inside(k, "/probes/pressure/x", pr->px + i, 1, p->domain_xmin,
                                        p->domain_xmax, 1, i)) ||
                 (rc = sph2d_chk_inside(k, "/probes/pressure/y", pr->py + i, 1, p->domain_ymin,
                                        p->domain_ymax, 0, i))))
                return rc;
        }
        for (size_t i = 0; pr->psupport && i < pr->n_pressure; i++)
            if (!(pr->psupport[i] >= 1.0 && pr->psupport[i] <= SPH2D_PROBE_SUPPORT_MAX)) {
                char b[40], bh[40];
                return sph2d_error_set(k->err, SPH2D_ERR_INPUT,
                                       "%s: /probes/pressure/support[%zu] = %s: must be in [1, %s] "
                                       "(kernel supports)",
                                       k->where, i, sph2d_chk_num(b, pr->psupport[i]),
                                       sph2d_chk_num(bh, SPH2D_PROBE_SUPPORT_MAX));
            }
    }
    if (pr->n_height > 0) {
        if (!pr->hx || !pr->hy0 || !pr->hy1)
            return sph2d_error_set(k->err, SPH2D_ERR_INPUT, "%s: /probes/height: not allocated",
                                   k->where);
        if ((rc = sph2d_chk_array(k, "/probes/height/x", pr->hx, pr->n_height, 0)) ||
            (rc = sph2d_chk_array(k, "/probes/height/y0", pr->hy0, pr->n_height, 0)) ||
            (rc = sph2d_chk_array(k, "/probes/height/y1", pr->hy1, pr->n_height, 0)))
            return rc;
        for (size_t i = 0; i < pr->n_height; i++)
            if (!(pr->hy0[i] < pr->hy1[i])) {
                char b1[40], b2[40];
                return sph2d_error_set(k->err, SPH2D_ERR_INPUT,
                                       "%s: /probes/height/y0[%zu], y1[%zu] = %s, %s: y0 must be < y1",
                                       k->where, i, i, sph2d_chk_num(b1, pr->hy0[i]),
                                       sph2d_chk_num(b2, pr->hy1[i]));
            }
        if ((rc = sph2d_chk_inside(k, "/probes/height/x", pr->hx, pr->n_height, p->domain_xmin,
                               p->domain_xmax, 1, 0)) ||
            (rc = sph2d_chk_inside(k, "/probes/height/y0", pr->hy0, pr->n_height, p->domain_ymin,
                               p->domain_ymax, 0, 0)) ||
            (rc = sph2d_chk_inside(k, "/probes/height/y1", pr->hy1, pr->n_height, p->domain_ymin,
                               p->domain_ymax, 0, 0)))
            return rc;
    }
    return SPH2D_OK;
}

int sph2d_case_check(const sph2d_case *c, const char *where, sph2d_error *err)
{
    chk k = {where ? where : "case", err};
    if (c == NULL)
        return sph2d_error_set(err, SPH2D_ERR_INPUT, "%s: no case", k.where);
    if (sph2d_case_layout(c, k.where, err) != SPH2D_OK)
        return SPH2D_ERR_ABI;
    if (c->format_version != SPH2D_CASE_FORMAT_VERSION)
        return sph2d_error_set(err, SPH2D_ERR_INPUT,
                               "%s: /format_version = %d: this sph2d reads format version %d",
                               k.where, c->format_version, SPH2D_CASE_FORMAT_VERSION);
    int rc;
    /* parameters first: the domain they define is what particles and probes are checked
     * against */
    if ((rc = check_params(&k, &c->params)) || (rc = check_particles(&k, c)) ||
        (rc = check_plugins(&k, c)) || (rc = sph2d_chk_bodies(&k, c)) || (rc = check_probes(&k, c)))
        return rc;
    return SPH2D_OK;
}
