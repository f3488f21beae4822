/* Typed name -> value sets (plugin parameters) and their checking against spec lists. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "sph2d/sph2d.h"
#include "log.h"

typedef struct entry {
    char *name;
    int type;
    double d;
    int64_t i;
    char *s;
    int used;
} entry;

struct sph2d_paramset {
    entry *e;
    size_t n, cap;
};

sph2d_paramset *sph2d_paramset_create(void)
{
    return calloc(1, sizeof(sph2d_paramset));
}

void sph2d_paramset_free(sph2d_paramset *ps)
{
    if (ps == NULL)
        return;
    for (size_t k = 0; k < ps->n; k++) {
        free(ps->e[k].name);
        free(ps->e[k].s);
    }
    free(ps->e);
    free(ps);
}

static entry *slot(sph2d_paramset *ps, const char *name)
{
    long k = sph2d_paramset_find(ps, name);
    if (k >= 0) {
        entry *e = &ps->e[k];
        free(e->s);
        e->s = NULL;
        return e;
    }
    if (ps->n == ps->cap) {
        size_t cap = ps->cap ? 2 * ps->cap : 8;
        entry *ne = realloc(ps->e, cap * sizeof *ne);
        if (ne == NULL)
            return NULL;
        ps->e = ne;
        ps->cap = cap;
    }
    entry *e = &ps->e[ps->n];
    memset(e, 0, sizeof *e);
    e->name = strdup(name);
    if (e->name == NULL)
        return NULL;
    ps->n++;
    return e;
}

/* A numeric value of either type: the double mirror keeps INT promotion exact. */
static int set_number(sph2d_paramset *ps, const char *name, int type, double d, int64_t i)
{
    entry *e = slot(ps, name);
    if (e == NULL)
        return SPH2D_ERR_NOMEM;
    e->type = type;
    e->d = d;
    e->i = i;
    return SPH2D_OK;
}

int sph2d_paramset_set_double(sph2d_paramset *ps, const char *name, double v)
{
    return set_number(ps, name, SPH2D_PARAM_DOUBLE, v, 0);
}

int sph2d_paramset_set_int(sph2d_paramset *ps, const char *name, int64_t v)
{
    return set_number(ps, name, SPH2D_PARAM_INT, (double)v, v);
}

int sph2d_paramset_set_string(sph2d_paramset *ps, const char *name, const char *v)
{
    entry *e = slot(ps, name);
    if (e == NULL)
        return SPH2D_ERR_NOMEM;
    e->type = SPH2D_PARAM_STRING;
    e->s = strdup(v);
    return e->s ? SPH2D_OK : SPH2D_ERR_NOMEM;
}

sph2d_paramset *sph2d_paramset_copy(const sph2d_paramset *ps)
{
    sph2d_paramset *c = sph2d_paramset_create();
    if (c == NULL || ps == NULL)
        return c;
    for (size_t k = 0; k < ps->n; k++) {
        const entry *e = &ps->e[k];
        int rc = e->type == SPH2D_PARAM_STRING ? sph2d_paramset_set_string(c, e->name, e->s)
                 : e->type == SPH2D_PARAM_INT  ? sph2d_paramset_set_int(c, e->name, e->i)
                                               : sph2d_paramset_set_double(c, e->name, e->d);
        if (rc != SPH2D_OK) {
            sph2d_paramset_free(c);
            return NULL;
        }
    }
    return c;
}

size_t sph2d_paramset_count(const sph2d_paramset *ps) { return ps ? ps->n : 0; }
const char *sph2d_paramset_name(const sph2d_paramset *ps, size_t i) { return ps->e[i].name; }
int sph2d_paramset_type(const sph2d_paramset *ps, size_t i) { return ps->e[i].type; }
double sph2d_paramset_get_double(const sph2d_paramset *ps, size_t i) { return ps->e[i].d; }
int64_t sph2d_paramset_get_int(const sph2d_paramset *ps, size_t i) { return ps->e[i].i; }
const char *sph2d_paramset_get_string(const sph2d_paramset *ps, size_t i) { return ps->e[i].s; }
void sph2d_paramset_mark_used(sph2d_paramset *ps, size_t i) { ps->e[i].used = 1; }
int sph2d_paramset_used(const sph2d_paramset *ps, size_t i) { return ps->e[i].used; }

long sph2d_paramset_find(const sph2d_paramset *ps, const char *name)
{
    if (ps == NULL)
        return -1;
    for (size_t k = 0; k < ps->n; k++)
        if (strcmp(ps->e[k].name, name) == 0)
            return (long)k;
    return -1;
}

static const char *type_name(int type)
{
    switch (type) {
    case SPH2D_PARAM_DOUBLE: return "a number";
    case SPH2D_PARAM_INT: return "an integer";
    case SPH2D_PARAM_STRING: return "a string";
    default: return "an unknown type";
    }
}

const char *sph2d_field_name(const char *where, const char *what, const char *name, char *buf,
                             size_t len)
{
    /* a group path follows the file's name and ": " ("case.h5: /parameters"); a where
     * without it is a file name alone, absolute or not ("/lib/eos.so") */
    const char *tail = NULL;
    for (const char *q = strstr(where, ": "); q != NULL; q = strstr(q + 1, ": "))
        tail = q + 2;
    if (tail != NULL && *tail == '/')
        snprintf(buf, len, "%s%s%s", where, tail[strlen(tail) - 1] == '/' ? "" : "/", name);
    else
        snprintf(buf, len, "%s: %s '%s'", where, what, name);
    return buf;
}

static const char *field_of(const char *where, const char *name, char *buf, size_t len)
{
    return sph2d_field_name(where, "parameter", name, buf, len);
}

int sph2d_param_check_value(const sph2d_param_spec *spec, double v, const char *where,
                            sph2d_error *err)
{
    char f[1200];
    field_of(where, spec->name, f, sizeof f);
    if (!isfinite(v))
        return sph2d_error_set(err, SPH2D_ERR_INPUT, "%s = %g: must be finite", f, v);
    if (spec->flags & SPH2D_PARAM_HAS_MIN) {
        int excl = (spec->flags & SPH2D_PARAM_MIN_EXCLUSIVE) != 0;
        if (excl ? !(v > spec->min) : !(v >= spec->min))
            return sph2d_error_set(err, SPH2D_ERR_INPUT, "%s = %.17g: must be %s %g [%s]", f, v,
                                   excl ? ">" : ">=", spec->min, spec->unit);
    }
    if ((spec->flags & SPH2D_PARAM_HAS_MAX) && !(v <= spec->max))
        return sph2d_error_set(err, SPH2D_ERR_INPUT, "%s = %.17g: must be <= %g [%s]", f, v,
                               spec->max, spec->unit);
    return SPH2D_OK;
}

static const sph2d_param_spec *spec_find(const sph2d_param_spec *const *specs, const char *name)
{
    for (size_t k = 0; specs != NULL && specs[k] != NULL; k++)
        if (strcmp(specs[k]->name, name) == 0)
            return specs[k];
    return NULL;
}

int sph2d_params_check(const sph2d_paramset *ps, const sph2d_param_spec *const *specs,
                       const char *where, const char *owner, sph2d_error *err)
{
    char of[300] = "";
    if (owner != NULL && owner[0] != '\0')
        snprintf(of, sizeof of, " of %s", owner);
    char f[1200];
    for (size_t k = 0; k < sph2d_paramset_count(ps); k++) {
        const entry *e = &ps->e[k];
        const sph2d_param_spec *sp = spec_find(specs, e->name);
        field_of(where, e->name, f, sizeof f);
        if (sp == NULL) {
            char known[512] = "";
            size_t len = 0;
            for (size_t j = 0; specs != NULL && specs[j] != NULL && len + 2 < sizeof known; j++) {
                int w = snprintf(known + len, sizeof known - len, "%s%s", j ? ", " : "",
                                 specs[j]->name);
                len = w < 0 ? len : len + (size_t)w;
            }
            if (len >= sizeof known)
                len = sizeof known - 1;
            return sph2d_error_set(err, SPH2D_ERR_INPUT, "%s: not a parameter%s (known: %s)", f,
                                   of, len ? known : "none");
        }
        int ok_type = e->type == (int)sp->type ||
                      (sp->type == SPH2D_PARAM_DOUBLE && e->type == SPH2D_PARAM_INT);
        if (!ok_type)
            return sph2d_error_set(err, SPH2D_ERR_INPUT, "%s is %s, expected %s", f,
                                   type_name(e->type), type_name((int)sp->type));
        if (sp->type != SPH2D_PARAM_STRING) {
            int rc = sph2d_param_check_value(sp, e->d, where, err);
            if (rc != SPH2D_OK)
                return rc;
        }
    }
    for (size_t j = 0; specs != NULL && specs[j] != NULL; j++)
        if ((specs[j]->flags & SPH2D_PARAM_REQUIRED) && sph2d_paramset_find(ps, specs[j]->name) < 0)
            return sph2d_error_set(err, SPH2D_ERR_INPUT, "%s: missing, a required parameter%s [%s]",
                                   field_of(where, specs[j]->name, f, sizeof f), of,
                                   specs[j]->unit);
    return SPH2D_OK;
}
