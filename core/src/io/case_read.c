/* Reading and structural checking of case files (docs/case-format.md); the physical checks are
 * sph2d_case_check's (case.c), the bodies' groups case_read_bodies.c's. */
#include <inttypes.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "case_reader.h"
#include "layout.h"
#include "log.h"

/* ================================================================== the reader's helpers */

int rd_bad(const rd *r, const char *fmt, ...)
{
    /* formatted whole: sph2d_error_set shortens a long message in its middle, so that the
     * reason at its end is never lost */
    char small[512], *msg = small;
    va_list ap;
    va_start(ap, fmt);
    int len = vsnprintf(small, sizeof small, fmt, ap);
    va_end(ap);
    if (len >= (int)sizeof small && (msg = malloc((size_t)len + 1)) != NULL) {
        va_start(ap, fmt);
        vsnprintf(msg, (size_t)len + 1, fmt, ap);
        va_end(ap);
    }
    int rc = sph2d_error_set(r->err, SPH2D_ERR_INPUT, "%s: %s", r->path, msg ? msg : small);
    if (msg != small)
        free(msg);
    return rc;
}

int rd_nomem(const rd *r, const char *what)
{
    return sph2d_error_set(r->err, SPH2D_ERR_NOMEM, "%s: out of memory reading %s", r->path, what);
}

/* The message for a helper's failure on `what` ("/parameters/h"); `expect` says what
 * the field should be ("a number"). */
int rd_h5bad(const rd *r, int code, const char *kind, const char *what, const char *expect)
{
    switch (code) {
    case SPH2D_H5_MISSING: return rd_bad(r, "missing %s %s", kind, what);
    case SPH2D_H5_TYPE: return rd_bad(r, "%s has the wrong type: expected %s", what, expect);
    case SPH2D_H5_SHAPE: return rd_bad(r, "%s is not a single value: expected %s", what, expect);
    case SPH2D_H5_NOMEM: return rd_nomem(r, what);
    case SPH2D_H5_NUL: return rd_bad(r, "%s holds a NUL character inside its text: %s", what, RD_NUL_WHY);
    default: return rd_bad(r, "%s cannot be read (damaged file?)", what);
    }
}

int rd_attr_string(const rd *r, hid_t g, const char *what, const char *name, int required,
                   const char *expect, char **v)
{
    *v = NULL;
    char *s = NULL;
    size_t len = 0;
    int hr = sph2d_h5_attr_text(g, name, &s, &len);
    if (hr == SPH2D_H5_MISSING)
        return required ? rd_bad(r, "missing attribute %s (%s)", what, expect) : SPH2D_OK;
    if (hr != SPH2D_H5_OK)
        return rd_h5bad(r, hr, "attribute", what, expect);
    char q[RD_QUOTE];
    int rc = SPH2D_OK;
    if (strlen(s) != len)
        rc = rd_bad(r, "%s = %s holds a NUL character (byte %zu): %s", what,
                    sph2d_quote(q, sizeof q, s, len), strlen(s), RD_NUL_WHY);
    else if (required && len == 0)
        rc = rd_bad(r, "%s = \"\": a required string must not be empty (%s)", what, expect);
    if (rc == SPH2D_OK)
        *v = s;
    else
        free(s);
    return rc;
}

int rd_in_list(const char *name, const char *const *list)
{
    for (size_t k = 0; list[k] != NULL; k++)
        if (strcmp(name, list[k]) == 0)
            return 1;
    return 0;
}

void rd_join(char *buf, size_t size, const char *const *list)
{
    size_t len = 0;
    buf[0] = '\0';
    for (size_t k = 0; list[k] != NULL && len < size; k++) {
        int w = snprintf(buf + len, size - len, "%s%s", k ? ", " : "", list[k]);
        if (w < 0)
            break;
        len += (size_t)w;
    }
}

/* The names `list` gives for group gpath (released with sph2d_h5_names_free), or the
 * message of its failure (`expect` as for h5bad). */
int rd_group_names(const rd *r, hid_t g, const char *gpath, name_list_fn list,
                       const char *expect, char ***names, size_t *n)
{
    int hr = list(g, names, n);
    return hr == SPH2D_H5_OK ? SPH2D_OK : rd_h5bad(r, hr, "group", gpath, expect);
}

/* Refuses any name `list` gives for group `gpath` (a link or an attribute: `what`) not in
 * `known` (typos must not be silently ignored). */
int rd_refuse_unknown(const rd *r, hid_t g, const char *gpath, const char *const *known,
                          name_list_fn list, const char *what)
{
    char **names;
    size_t n;
    int rc = rd_group_names(r, g, gpath, list, "a group", &names, &n);
    if (rc != SPH2D_OK)
        return rc;
    for (size_t k = 0; k < n; k++)
        if (!rd_in_list(names[k], known)) {
            char joined[512];
            rd_join(joined, sizeof joined, known);
            rc = rd_bad(r, "unknown %s %s/%s (known: %s)", what, gpath, names[k], joined);
            break;
        }
    sph2d_h5_names_free(names, n);
    return rc;
}

/* Opens child group `name` of loc (path `gpath`).  *g stays invalid when the group is
 * absent and optional. */
int rd_open_group(const rd *r, hid_t loc, const char *name, const char *gpath, int required,
                      hid_t *g)
{
    *g = H5I_INVALID_HID;
    int lt = sph2d_h5_link_type(loc, name);
    if (lt < 0)
        return rd_bad(r, "%s cannot be read (damaged file?)", gpath);
    if (lt == SPH2D_H5_NONE)
        return required ? rd_bad(r, "missing group %s", gpath) : SPH2D_OK;
    if (lt != SPH2D_H5_GROUP)
        return rd_bad(r, "%s is not a group", gpath);
    *g = H5Gopen2(loc, name, H5P_DEFAULT);
    if (*g < 0)
        return rd_bad(r, "%s cannot be read (damaged file?)", gpath);
    return SPH2D_OK;
}

/* Checks dataset gpath/name: present (unless optional: then *present = 0), 1-D, of the
 * wanted class, and of length ref_n when ref is non-NULL (ref names the dataset that set
 * the length).  *n receives its length. */
int rd_vec_info(const rd *r, hid_t g, const char *gpath, const char *name, int required,
                    int want, const char *ref, size_t ref_n, size_t *n, int *present)
{
    char what[512];
    snprintf(what, sizeof what, "%s/%s", gpath, name);
    sph2d_h5_dset_info info;
    int rc = sph2d_h5_dset_info_get(g, name, &info);
    if (present)
        *present = rc == SPH2D_H5_OK;
    if (rc == SPH2D_H5_MISSING && !required)
        return SPH2D_OK;
    if (rc == SPH2D_H5_TYPE)
        return rd_bad(r, "%s is not a dataset", what);
    if (rc != SPH2D_H5_OK)
        return rd_h5bad(r, rc, "dataset", what, "");
    if (info.rank != 1) {
        char shape[128] = "";
        size_t len = 0;
        for (int k = 0; k < info.rank && k < 4 && len < sizeof shape; k++) {
            int w = snprintf(shape + len, sizeof shape - len, "%s%llu", k ? " x " : "",
                             (unsigned long long)info.dims[k]);
            len += w > 0 ? (size_t)w : 0;
        }
        return rd_bad(r, "%s has rank %d%s%s%s: must be 1-D", what, info.rank, info.rank ? " (shape " : "",
                   shape, info.rank ? ")" : " (a scalar)");
    }
    if (!sph2d_h5_class_ok(want, info.cls))
        return rd_bad(r, "%s has type %s: expected %s", what, sph2d_h5_class_name(info.cls),
                   want == WANT_NUMBER    ? "float64"
                   : want == WANT_INTEGER ? "an integer type"
                                          : "strings");
    if (info.dims[0] > (hsize_t)(SIZE_MAX / 16))
        return rd_bad(r, "%s has %llu values: too many", what, (unsigned long long)info.dims[0]);
    *n = (size_t)info.dims[0];
    if (ref != NULL && *n != ref_n)
        return rd_bad(r, "%s has %zu values, %s has %zu", what, *n, ref, ref_n);
    return SPH2D_OK;
}

/* Reads the checked numeric dataset gpath/name of n values into a new array (*out). */
int rd_vec_read_f64(const rd *r, hid_t g, const char *gpath, const char *name, size_t n,
                        double **out)
{
    char what[512];
    snprintf(what, sizeof what, "%s/%s", gpath, name);
    *out = calloc(n ? n : 1, sizeof **out);
    if (*out == NULL)
        return rd_nomem(r, what);
    if (n > 0 && sph2d_h5_dset_read(g, name, H5T_NATIVE_DOUBLE, *out) != SPH2D_H5_OK)
        return rd_bad(r, "%s cannot be read (damaged file?)", what);
    return SPH2D_OK;
}

int rd_vec_read_strings(const rd *r, hid_t g, const char *gpath, const char *name, size_t n,
                            char ***out)
{
    char what[512];
    snprintf(what, sizeof what, "%s/%s", gpath, name);
    *out = calloc(n ? n : 1, sizeof **out);
    size_t *lens = calloc(n ? n : 1, sizeof *lens);
    if (*out == NULL || lens == NULL) {
        free(lens);
        return rd_nomem(r, what);
    }
    int rc = n > 0 ? sph2d_h5_dset_read_strings(g, name, n, *out, lens) : SPH2D_H5_OK;
    if (rc != SPH2D_H5_OK)
        rc = rd_h5bad(r, rc, "dataset", what, "strings");
    /* each one a name: non-empty, without a NUL inside */
    for (size_t i = 0; i < n && rc == SPH2D_OK; i++) {
        char q[RD_QUOTE];
        if (strlen((*out)[i]) != lens[i])
            rc = rd_bad(r, "%s[%zu] = %s holds a NUL character (byte %zu): %s", what, i,
                        sph2d_quote(q, sizeof q, (*out)[i], lens[i]), strlen((*out)[i]), RD_NUL_WHY);
        else if (lens[i] == 0)
            rc = rd_bad(r, "%s[%zu] = \"\": must not be empty (a name)", what, i);
    }
    if (rc != SPH2D_OK) /* the caller's count is not set yet: the strings are freed here */
        for (size_t i = 0; i < n; i++) {
            free((*out)[i]);
            (*out)[i] = NULL;
        }
    free(lens);
    return rc;
}

/* Reads the checked integer dataset gpath/name of n values into a new int32 array (*out),
 * each -1 or a non-negative index (range-checked wide, before narrowing). */
int rd_vec_read_index(const rd *r, hid_t g, const char *gpath, const char *name, size_t n,
                      const char *group, int32_t *out)
{
    int64_t *tmp = calloc(n ? n : 1, sizeof *tmp);
    int rc = SPH2D_OK;
    if (tmp == NULL)
        rc = rd_nomem(r, gpath);
    else if (n > 0 && sph2d_h5_dset_read(g, name, H5T_NATIVE_INT64, tmp) != SPH2D_H5_OK)
        rc = rd_bad(r, "%s/%s cannot be read (damaged file?)", gpath, name);
    /* range-checked wide, before narrowing: 2^32 + 1 must be refused, not wrapped to 1 */
    for (size_t i = 0; rc == SPH2D_OK && i < n; i++) {
        if (tmp[i] < -1 || tmp[i] > INT32_MAX)
            rc = rd_bad(r, "%s/%s[%zu] = %" PRId64 ": must be -1 (fixed) or the index of a group of %s",
                        gpath, name, i, tmp[i], group);
        else
            out[i] = (int32_t)tmp[i];
    }
    free(tmp);
    return rc;
}

long rd_group_index(const char *name, size_t n)
{
    size_t len = strlen(name);
    if (len == 0 || len > 9 || (len > 1 && name[0] == '0'))
        return -1;
    long v = 0;
    for (size_t k = 0; k < len; k++) {
        if (name[k] < '0' || name[k] > '9')
            return -1;
        v = 10 * v + (name[k] - '0');
    }
    return (size_t)v < n ? v : -1;
}

/* ------------------------------------------------------------------ root */

/* How a file of case format 1, or one without checksums, is made readable again. */
static int rd_convert_hint(const rd *r, const char *why)
{
    return rd_bad(r, "%s: case format %d checksums the file's metadata and datasets so that a "
                     "damaged file is refused before it is read; rewrite it with `sph2d convert "
                     "%s NEW.h5` (or build it again with sphval build)",
                  why, SPH2D_CASE_FORMAT_VERSION, r->path);
}

/* Before HDF5 parses anything: the superblock must be one that carries a checksum. */
static int check_superblock(const rd *r)
{
    int v = sph2d_h5_superblock_version(r->path);
    if (v < 0 || v >= 2)
        return SPH2D_OK; /* no signature: sph2d_h5_open_read says "not an HDF5 file" */
    char why[128];
    snprintf(why, sizeof why, "written without checksums (HDF5 superblock version %d)", v);
    return rd_convert_hint(r, why);
}

/* After opening: every dataset checksummed, no variable-length string anywhere. */
static int check_stored(const rd *r, hid_t file)
{
    char what[1100], why[1300];
    int code = sph2d_h5_check_stored(file, what, sizeof what);
    if (code == SPH2D_H5_OK)
        return SPH2D_OK;
    if (code == SPH2D_H5_UNCHECKED)
        snprintf(why, sizeof why, "%s is stored without its Fletcher-32 checksum", what);
    else if (code == SPH2D_H5_VARIABLE)
        snprintf(why, sizeof why, "%s holds a variable-length string (read through HDF5's "
                                  "global heap, which has no checksum)", what);
    else
        return rd_bad(r, "%s cannot be read (damaged file?)", what);
    return rd_convert_hint(r, why);
}

static int read_root(const rd *r, hid_t file, sph2d_case *c)
{
    H5T_class_t cls;
    hssize_t np;
    int rc = sph2d_h5_attr_info(file, "format_version", &cls, &np);
    if (rc == SPH2D_H5_MISSING)
        return rd_bad(r, "missing attribute /format_version (must be %d): not an sph2d case file?",
                   SPH2D_CASE_FORMAT_VERSION);
    if (rc == SPH2D_H5_OK && cls != H5T_INTEGER)
        return rd_bad(r, "/format_version has type %s: must be the integer %d",
                   sph2d_h5_class_name(cls), SPH2D_CASE_FORMAT_VERSION);
    int64_t v = 0;
    if (rc == SPH2D_H5_OK)
        rc = sph2d_h5_attr_int64(file, "format_version", &v);
    if (rc != SPH2D_H5_OK)
        return rd_h5bad(r, rc, "attribute", "/format_version", "an integer");
    if (v == 1 && !r->legacy)
        return rd_convert_hint(r, "/format_version = 1");
    if (v != SPH2D_CASE_FORMAT_VERSION && !(v == 1 && r->legacy))
        return rd_bad(r, "/format_version = %" PRId64 ": this sph2d reads format version %d", v,
                   SPH2D_CASE_FORMAT_VERSION);
    c->format_version = SPH2D_CASE_FORMAT_VERSION; /* in memory, a case is of the current format */
    return rd_attr_string(r, file, "/title", "title", 0, "a string", &c->title);
}

/* ------------------------------------------------------------------ particles */

static int read_particles(const rd *r, hid_t file, sph2d_case *c)
{
    static const char *const known[] = {"x",    "y",      "vx",       "vy",       "rho",
                                        "mass", "kind",   "body",     "normal_x", "normal_y",
                                        "motion", NULL};
    hid_t g;
    int rc = rd_open_group(r, file, "particles", "/particles", 1, &g);
    if (rc != SPH2D_OK)
        return rc;
    int64_t *tmp = NULL;
    size_t n = 0, m = 0;
    int has_body = 0, has_motion = 0, has_nx = 0, has_ny = 0;
    if ((rc = rd_refuse_unknown(r, g, "/particles", known, sph2d_h5_link_names, "dataset")) ||
        (rc = rd_vec_info(r, g, "/particles", "x", 1, WANT_NUMBER, NULL, 0, &n, NULL)))
        goto done;
    if (n < 1) {
        rc = rd_bad(r, "/particles/x has 0 values: a case needs at least one particle");
        goto done;
    }
    for (int k = 1; k < 7 && rc == SPH2D_OK; k++)
        rc = rd_vec_info(r, g, "/particles", known[k], 1, k == 6 ? WANT_INTEGER : WANT_NUMBER,
                      "/particles/x", n, &m, NULL);
    if (rc == SPH2D_OK)
        rc = rd_vec_info(r, g, "/particles", "body", 0, WANT_INTEGER, "/particles/x", n, &m, &has_body);
    if (rc == SPH2D_OK) /* the imposed motions' index of earlier files */
        rc = rd_vec_info(r, g, "/particles", "motion", 0, WANT_INTEGER, "/particles/x", n, &m,
                      &has_motion);
    if (rc == SPH2D_OK && has_body && has_motion)
        rc = rd_bad(r, "/particles has both body and motion: motion is the earlier name of body "
                       "(with /motions for /bodies); give one");
    if (rc == SPH2D_OK)
        rc = rd_vec_info(r, g, "/particles", "normal_x", 0, WANT_NUMBER, "/particles/x", n, &m, &has_nx);
    if (rc == SPH2D_OK)
        rc = rd_vec_info(r, g, "/particles", "normal_y", 0, WANT_NUMBER, "/particles/x", n, &m, &has_ny);
    if (rc == SPH2D_OK && has_nx != has_ny)
        rc = rd_bad(r, "/particles/%s is missing: normal_x and normal_y come together",
                 has_nx ? "normal_y" : "normal_x");
    if (rc != SPH2D_OK)
        goto done;
    if (sph2d_case_alloc_particles(c, n) != SPH2D_OK || (tmp = calloc(n, sizeof *tmp)) == NULL) {
        rc = rd_nomem(r, "/particles");
        goto done;
    }
    double *dst[6] = {c->x, c->y, c->vx, c->vy, c->rho, c->mass};
    for (int k = 0; k < 6; k++)
        if (sph2d_h5_dset_read(g, known[k], H5T_NATIVE_DOUBLE, dst[k]) != SPH2D_H5_OK) {
            rc = rd_bad(r, "/particles/%s cannot be read (damaged file?)", known[k]);
            goto done;
        }
    /* integers are read wide and range-checked before narrowing: kind = 257 stored as
     * int32 must be refused, not wrapped to 1 */
    if (sph2d_h5_dset_read(g, "kind", H5T_NATIVE_INT64, tmp) != SPH2D_H5_OK) {
        rc = rd_bad(r, "/particles/kind cannot be read (damaged file?)");
        goto done;
    }
    for (size_t i = 0; i < n; i++) {
        if (tmp[i] != SPH2D_FLUID && tmp[i] != SPH2D_BOUNDARY) {
            rc = rd_bad(r, "/particles/kind[%zu] = %" PRId64 ": must be 0 (fluid) or 1 (boundary)", i,
                     tmp[i]);
            goto done;
        }
        c->kind[i] = (uint8_t)tmp[i];
    }
    c->legacy_motions = has_motion;
    if ((has_body || has_motion) &&
        (rc = rd_vec_read_index(r, g, "/particles", has_body ? "body" : "motion", n,
                                has_body ? "/bodies" : "/motions", c->body)))
        goto done;
    if (has_nx) {
        if (sph2d_case_alloc_normals(c) != SPH2D_OK) {
            rc = rd_nomem(r, "/particles/normal_x");
            goto done;
        }
        if (sph2d_h5_dset_read(g, "normal_x", H5T_NATIVE_DOUBLE, c->nx) != SPH2D_H5_OK ||
            sph2d_h5_dset_read(g, "normal_y", H5T_NATIVE_DOUBLE, c->ny) != SPH2D_H5_OK) {
            rc = rd_bad(r, "/particles/normal_x or normal_y cannot be read (damaged file?)");
            goto done;
        }
    }
done:
    free(tmp);
    H5Gclose(g);
    return rc;
}

/* ------------------------------------------------------------------ parameters */

static size_t choice_index(const char *choices, const char *v)
{
    size_t idx = 0, len = strlen(v);
    for (const char *s = choices;; idx++) {
        const char *e = strchr(s, '|');
        size_t l = e ? (size_t)(e - s) : strlen(s);
        if (l == len && strncmp(s, v, len) == 0)
            return idx;
        if (e == NULL)
            return (size_t)-1;
        s = e + 1;
    }
}

static int read_param(const rd *r, hid_t g, const sph2d_core_param *row, sph2d_params *p)
{
    const sph2d_param_spec *sp = &row->spec;
    char what[256], where[4200]; /* a path up to PATH_MAX */
    snprintf(what, sizeof what, "/parameters/%s", sp->name);
    snprintf(where, sizeof where, "%s: /parameters", r->path);
    char *field = (char *)p + row->offset;
    H5T_class_t cls;
    hssize_t np;
    int rc = sph2d_h5_attr_info(g, sp->name, &cls, &np);
    if (rc != SPH2D_H5_OK)
        return rd_h5bad(r, rc, "attribute", what, "");
    if (np != 1)
        return rd_bad(r, "%s has %lld values: a parameter is a single value", what, (long long)np);
    if (sp->type == SPH2D_PARAM_STRING) {
        char ch[256]; /* "symplectic/verlet" reads better in a message than the table's '|' */
        snprintf(ch, sizeof ch, "%s", row->choices ? row->choices : "text");
        for (char *q = ch; *q; q++)
            if (*q == '|')
                *q = '/';
        if (cls != H5T_STRING)
            return rd_bad(r, "%s has type %s: expected a string (%s)", what, sph2d_h5_class_name(cls),
                       ch);
        char *s = NULL;
        if ((rc = rd_attr_string(r, g, what, sp->name, 1, "a string", &s)) != SPH2D_OK)
            return rc;
        size_t idx = row->choices ? choice_index(row->choices, s) : (size_t)-1;
        if (idx == (size_t)-1) {
            char q[RD_QUOTE];
            rc = rd_bad(r, "%s = %s: must be one of %s", what, sph2d_quote(q, sizeof q, s, strlen(s)), ch);
            free(s);
            return rc;
        }
        free(s);
        int64_t iv = (int64_t)idx;
        memcpy(field, &iv, sizeof iv);
        return SPH2D_OK;
    }
    if (cls != H5T_INTEGER && cls != H5T_FLOAT)
        return rd_bad(r, "%s has type %s: expected %s [%s]", what, sph2d_h5_class_name(cls),
                   sp->type == SPH2D_PARAM_INT ? "an integer" : "a number", sp->unit);
    if (sp->type == SPH2D_PARAM_INT) {
        if (cls != H5T_INTEGER) {
            double d = 0;
            sph2d_h5_attr_double(g, sp->name, &d);
            return rd_bad(r, "%s = %.17g has type float: expected an integer", what, d);
        }
        int64_t iv;
        if ((rc = sph2d_h5_attr_int64(g, sp->name, &iv)) != SPH2D_H5_OK)
            return rd_h5bad(r, rc, "attribute", what, "an integer");
        if ((rc = sph2d_param_check_value(sp, (double)iv, where, r->err)) != SPH2D_OK)
            return rc;
        memcpy(field, &iv, sizeof iv);
        return SPH2D_OK;
    }
    double d;
    if ((rc = sph2d_h5_attr_double(g, sp->name, &d)) != SPH2D_H5_OK)
        return rd_h5bad(r, rc, "attribute", what, "a number");
    if ((rc = sph2d_param_check_value(sp, d, where, r->err)) != SPH2D_OK)
        return rc;
    memcpy(field, &d, sizeof d);
    return SPH2D_OK;
}

static int read_parameters(const rd *r, hid_t file, sph2d_case *c)
{
    hid_t g;
    int rc = rd_open_group(r, file, "parameters", "/parameters", 1, &g);
    if (rc != SPH2D_OK)
        return rc;
    size_t nrow;
    const sph2d_core_param *rows = sph2d_core_params(&nrow);
    char **names = NULL;
    size_t nn = 0;
    if ((rc = rd_group_names(r, g, "/parameters", sph2d_h5_attr_names, "", &names, &nn)))
        goto done;
    for (size_t k = 0; k < nn && rc == SPH2D_OK; k++) {
        size_t j = 0;
        while (j < nrow && strcmp(rows[j].spec.name, names[k]) != 0)
            j++;
        if (j == nrow) {
            char known[1024];
            size_t len = 0;
            known[0] = '\0';
            for (size_t q = 0; q < nrow && len < sizeof known; q++) {
                int w = snprintf(known + len, sizeof known - len, "%s%s", q ? ", " : "",
                                 rows[q].spec.name);
                len += w > 0 ? (size_t)w : 0;
            }
            rc = rd_bad(r, "/parameters/%s: not a parameter of the format (known: %s)", names[k], known);
        } else {
            rc = read_param(r, g, &rows[j], &c->params);
        }
    }
    for (size_t j = 0; j < nrow && rc == SPH2D_OK; j++) {
        if (!(rows[j].spec.flags & SPH2D_PARAM_REQUIRED))
            continue;
        int found = 0;
        for (size_t k = 0; k < nn && !found; k++)
            found = strcmp(names[k], rows[j].spec.name) == 0;
        if (!found)
            rc = rd_bad(r, "/parameters/%s: missing, a required parameter [%s] (%s)",
                     rows[j].spec.name, rows[j].spec.unit, rows[j].spec.description);
    }
done:
    sph2d_h5_names_free(names, nn);
    H5Gclose(g);
    return rc;
}

/* ------------------------------------------------------------------ plugins */

static int read_choice(const rd *r, hid_t g, const char *gpath, sph2d_plugin_choice *ch)
{
    char what[256];
    snprintf(what, sizeof what, "%s/id", gpath);
    char *s = NULL;
    /* required and non-empty: the in-memory case's "" means "no plugin of this kind" */
    int rc = rd_attr_string(r, g, what, "id", 1, "the plugin id, a string", &s);
    if (rc != SPH2D_OK)
        return rc;
    if (strlen(s) >= sizeof ch->id) {
        char q[RD_QUOTE];
        rc = rd_bad(r, "%s = %s: longer than %zu characters", what, sph2d_quote(q, sizeof q, s, strlen(s)),
                    sizeof ch->id - 1);
        free(s);
        return rc;
    }
    memcpy(ch->id, s, strlen(s) + 1);
    free(s);
    snprintf(what, sizeof what, "%s/file", gpath);
    if ((rc = rd_attr_string(r, g, what, "file", 0, "a string (a shared object to load)", &s)) != SPH2D_OK)
        return rc;
    if (s != NULL) {
        if (s[0] != '\0')
            ch->file = s; /* "" means no explicit object, like an absent attribute */
        else
            free(s);
    }
    char **names = NULL;
    size_t nn = 0;
    if ((rc = rd_group_names(r, g, gpath, sph2d_h5_attr_names, "", &names, &nn)))
        return rc;
    for (size_t k = 0; k < nn && rc == SPH2D_OK; k++) {
        const char *nm = names[k];
        if (strcmp(nm, "id") == 0 || strcmp(nm, "file") == 0)
            continue;
        snprintf(what, sizeof what, "%s/%s", gpath, nm);
        H5T_class_t cls;
        hssize_t np;
        int hr = sph2d_h5_attr_info(g, nm, &cls, &np);
        if (hr != SPH2D_H5_OK) {
            rc = rd_h5bad(r, hr, "attribute", what, "");
            break;
        }
        if (np != 1) {
            rc = rd_bad(r, "%s has %lld values: a plugin parameter is a single value", what,
                     (long long)np);
            break;
        }
        int st = SPH2D_OK;
        if (cls == H5T_INTEGER) {
            int64_t v;
            if ((hr = sph2d_h5_attr_int64(g, nm, &v)) == SPH2D_H5_OK)
                st = sph2d_paramset_set_int(ch->params, nm, v);
        } else if (cls == H5T_FLOAT) {
            double v;
            if ((hr = sph2d_h5_attr_double(g, nm, &v)) == SPH2D_H5_OK)
                st = sph2d_paramset_set_double(ch->params, nm, v);
        } else if (cls == H5T_STRING) {
            char *v = NULL;
            if ((rc = rd_attr_string(r, g, what, nm, 0, "a string", &v)) != SPH2D_OK)
                break;
            st = sph2d_paramset_set_string(ch->params, nm, v);
            free(v);
        } else {
            rc = rd_bad(r, "%s has type %s: a plugin parameter is a number or a string", what,
                     sph2d_h5_class_name(cls));
            break;
        }
        if (hr != SPH2D_H5_OK)
            rc = rd_h5bad(r, hr, "attribute", what, "a number or a string");
        else if (st != SPH2D_OK)
            rc = rd_nomem(r, what);
    }
    sph2d_h5_names_free(names, nn);
    return rc;
}

static int read_plugins(const rd *r, hid_t file, sph2d_case *c)
{
    static const char *const kinds[] = {"kernel", "eos", "rheology", "contact", NULL};
    sph2d_plugin_choice *ch[4] = {&c->kernel, &c->eos, &c->rheology, &c->contact};
    hid_t g;
    int rc = rd_open_group(r, file, "plugins", "/plugins", 1, &g);
    if (rc != SPH2D_OK)
        return rc;
    rc = rd_refuse_unknown(r, g, "/plugins", kinds, sph2d_h5_link_names, "plugin kind");
    for (int k = 0; k < 4 && rc == SPH2D_OK; k++) {
        char gpath[64];
        snprintf(gpath, sizeof gpath, "/plugins/%s", kinds[k]);
        hid_t pg;
        rc = rd_open_group(r, g, kinds[k], gpath, k < 3, &pg);
        if (rc == SPH2D_OK && pg >= 0) {
            rc = read_choice(r, pg, gpath, ch[k]);
            H5Gclose(pg);
        }
    }
    H5Gclose(g);
    return rc;
}

/* ------------------------------------------------------------------ probes */

/* One kind of probe: group `gpath` holds the numeric datasets cols[0..ncol), all as long as
 * cols[0], the string dataset cols[ncol] (the names) and, if `opt` is set, the optional
 * numeric dataset cols[ncol + 1] of the same length, and if `opt_int` is set, the optional
 * integer dataset cols[ncol + 2].  They are read into *val[k], *names, *opt and *opt_int
 * (left NULL when absent), their length into *n. */
typedef struct probe_kind {
    const char *name, *gpath;
    const char *const *cols; /* NULL-terminated */
    size_t ncol;
    double **val[3];
    char ***names;
    size_t *n;
    double **opt;
    int32_t **opt_int;
} probe_kind;

static int read_probe_kind(const rd *r, hid_t g, const probe_kind *pk)
{
    const char *gp = pk->gpath;
    char ref[128];
    snprintf(ref, sizeof ref, "%s/%s", gp, pk->cols[0]);
    size_t n = 0, m = 0;
    int rc = rd_refuse_unknown(r, g, gp, pk->cols, sph2d_h5_link_names, "dataset");
    for (size_t k = 0; k <= pk->ncol && rc == SPH2D_OK; k++)
        rc = rd_vec_info(r, g, gp, pk->cols[k], 1, k < pk->ncol ? WANT_NUMBER : WANT_STRING,
                      k ? ref : NULL, n, k ? &m : &n, NULL);
    if (rc != SPH2D_OK || n == 0)
        return rc;
    /* names first: the count is set once the names exist, so a partial read frees cleanly */
    if ((rc = rd_vec_read_strings(r, g, gp, pk->cols[pk->ncol], n, pk->names)))
        return rc;
    *pk->n = n;
    for (size_t k = 0; k < pk->ncol && rc == SPH2D_OK; k++)
        rc = rd_vec_read_f64(r, g, gp, pk->cols[k], n, pk->val[k]);
    if (rc == SPH2D_OK && pk->opt) {
        const char *oc = pk->cols[pk->ncol + 1];
        int present = 0;
        rc = rd_vec_info(r, g, gp, oc, 0, WANT_NUMBER, ref, n, &m, &present);
        if (rc == SPH2D_OK && present)
            rc = rd_vec_read_f64(r, g, gp, oc, n, pk->opt);
    }
    if (rc == SPH2D_OK && pk->opt_int) {
        const char *oc = pk->cols[pk->ncol + 2];
        int present = 0;
        rc = rd_vec_info(r, g, gp, oc, 0, WANT_INTEGER, ref, n, &m, &present);
        if (rc == SPH2D_OK && present && (*pk->opt_int = calloc(n, sizeof **pk->opt_int)) == NULL)
            rc = rd_nomem(r, gp);
        if (rc == SPH2D_OK && present)
            rc = rd_vec_read_index(r, g, gp, oc, n, "/bodies", *pk->opt_int);
    }
    return rc;
}

static int read_probes(const rd *r, hid_t file, sph2d_case *c)
{
    static const char *const known[] = {"pressure", "height", NULL};
    static const char *const pressure_cols[] = {"x", "y", "name", "support", "body", NULL};
    static const char *const height_cols[] = {"x", "y0", "y1", "name", NULL};
    sph2d_probes *pr = &c->probes;
    const probe_kind kinds[2] = {
        {"pressure", "/probes/pressure", pressure_cols, 2, {&pr->px, &pr->py}, &pr->pname,
         &pr->n_pressure, &pr->psupport, &pr->pbody},
        {"height", "/probes/height", height_cols, 3, {&pr->hx, &pr->hy0, &pr->hy1}, &pr->hname,
         &pr->n_height, NULL, NULL}};
    hid_t g;
    int rc = rd_open_group(r, file, "probes", "/probes", 0, &g);
    if (rc != SPH2D_OK || g < 0)
        return rc;
    rc = rd_refuse_unknown(r, g, "/probes", known, sph2d_h5_link_names, "group");
    for (int k = 0; k < 2 && rc == SPH2D_OK; k++) {
        hid_t sg;
        rc = rd_open_group(r, g, kinds[k].name, kinds[k].gpath, 0, &sg);
        if (rc == SPH2D_OK && sg >= 0) {
            rc = read_probe_kind(r, sg, &kinds[k]);
            H5Gclose(sg);
        }
    }
    H5Gclose(g);
    return rc;
}

/* ------------------------------------------------------------------ entry point */

static int read_case(const char *path, sph2d_case *c, int legacy, sph2d_error *err)
{
    sph2d_h5_quiet q;
    sph2d_h5_quiet_begin(&q);
    rd r = {path ? path : "(null)", err, legacy};
    hid_t file = H5I_INVALID_HID;
    int rc = sph2d_case_init(c);
    if (rc != SPH2D_OK)
        rc = rd_nomem(&r, "the case");
    else if (path == NULL)
        rc = sph2d_error_set(err, SPH2D_ERR_IO, "no case file given");
    else if ((rc = legacy ? SPH2D_OK : check_superblock(&r)) == SPH2D_OK)
        rc = sph2d_h5_open_read(path, 0, &file, err);
    if (rc == SPH2D_OK) {
        /* the checksums first, then the version: a file of another version may differ in
         * everything else */
        if ((legacy || (rc = check_stored(&r, file)) == SPH2D_OK) &&
            (rc = read_root(&r, file, c)) == SPH2D_OK && (rc = read_particles(&r, file, c)) == SPH2D_OK &&
            (rc = read_parameters(&r, file, c)) == SPH2D_OK && (rc = read_plugins(&r, file, c)) == SPH2D_OK &&
            (rc = rd_bodies(&r, file, c)) == SPH2D_OK)
            rc = read_probes(&r, file, c);
        if (H5Fclose(file) < 0 && rc == SPH2D_OK)
            rc = sph2d_error_set(err, SPH2D_ERR_IO, "%s: cannot close", path);
    }
    if (rc == SPH2D_OK)
        rc = sph2d_case_check(c, path, err);
    if (rc == SPH2D_OK && (c->source = strdup(path)) == NULL)
        rc = rd_nomem(&r, "the case");
    if (rc != SPH2D_OK)
        sph2d_case_free(c);
    sph2d_h5_quiet_end(&q);
    return rc;
}

/* Reads a case file into c (which need not be initialised: it is overwritten, so a case
 * holding data must be freed first).  The file must carry its checksums (case format 2);
 * structural problems (missing, unknown or mistyped fields, parameter bounds) are found here,
 * the physical ones by sph2d_case_check, called last.  On success the caller owns c and
 * releases it with sph2d_case_free; on any error c is left freed (zeroed), so the caller need
 * not clean up. */
int sph2d_case_read_sized(const char *path, sph2d_case *c, size_t size, sph2d_error *err)
{
    if (size != sizeof *c)
        return sph2d_layout_exact("sph2d_case", size, sizeof *c, err);
    return read_case(path, c, 0, err);
}

/* Reads a case file of format 1 or 2, with or without checksums, and writes it to `out` in
 * the current format (refusing to replace `in` itself). */
int sph2d_case_convert(const char *in, const char *out, sph2d_error *err)
{
    if (in == NULL || out == NULL)
        return sph2d_error_set(err, SPH2D_ERR_INPUT, "sph2d_case_convert: no %s file",
                               in ? "output" : "input");
    char *a = realpath(in, NULL), *b = realpath(out, NULL);
    int same = a && b && strcmp(a, b) == 0;
    free(a);
    free(b);
    if (same)
        return sph2d_error_set(err, SPH2D_ERR_INPUT, "%s: converting a file onto itself: give "
                               "another output file", out);
    sph2d_case c;
    int rc = read_case(in, &c, 1, err);
    if (rc != SPH2D_OK)
        return rc;
    c.format_version = SPH2D_CASE_FORMAT_VERSION;
    rc = sph2d_case_write(out, &c, err);
    sph2d_case_free(&c);
    return rc;
}
