/* Writing of case files (docs/case-format.md, format version 2: checksummed). */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "file_replace.h"
#include "h5io.h"
#include "layout.h"

/* ================================================================== case writer */

typedef struct wr {
    const char *path;
    sph2d_error *err;
} wr;

static int wfail(const wr *w, const char *what)
{
    return sph2d_error_set(w->err, SPH2D_ERR_IO, "%s: cannot write %s", w->path, what);
}

static int write_particles(const wr *w, hid_t file, const sph2d_case *c)
{
    hid_t g = sph2d_h5_new_group(file, "particles");
    if (g < 0)
        return wfail(w, "/particles");
    const char *names[6] = {"x", "y", "vx", "vy", "rho", "mass"};
    const double *src[6] = {c->x, c->y, c->vx, c->vy, c->rho, c->mass};
    const char *units[6] = {"m", "m", "m s-1", "m s-1", "kg m-3", "kg m-1"};
    const char *desc[6] = {"position x", "position y", "velocity x", "velocity y", "density",
                           "mass (per metre of depth)"};
    int rc = SPH2D_OK;
    for (int k = 0; k < 6 && rc == SPH2D_OK; k++)
        if (sph2d_h5_write_dset(g, names[k], H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, c->n, src[k],
                                units[k], desc[k]) < 0) {
            char what[64];
            snprintf(what, sizeof what, "/particles/%s", names[k]);
            rc = wfail(w, what);
        }
    if (rc == SPH2D_OK && sph2d_h5_write_dset(g, "kind", H5T_STD_U8LE, H5T_NATIVE_UINT8, c->n,
                                              c->kind, "1", "0 fluid, 1 boundary") < 0)
        rc = wfail(w, "/particles/kind");
    /* body is optional in the format: written only when some particle belongs to one */
    int moving = 0;
    for (size_t i = 0; c->body != NULL && i < c->n && !moving; i++)
        moving = c->body[i] != -1;
    if (rc == SPH2D_OK && moving &&
        sph2d_h5_write_dset(g, c->legacy_motions ? "motion" : "body", H5T_STD_I32LE,
                            H5T_NATIVE_INT32, c->n, c->body, "1",
                            c->legacy_motions ? "index of the /motions group moving this particle, -1 fixed"
                                              : "index of the /bodies group this particle belongs to, -1 none") < 0)
        rc = wfail(w, c->legacy_motions ? "/particles/motion" : "/particles/body");
    if (rc == SPH2D_OK && c->nx != NULL && c->ny != NULL &&
        (sph2d_h5_write_dset(g, "normal_x", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, c->n, c->nx, "m",
                             "x of the boundary particle's vector to its wall surface") < 0 ||
         sph2d_h5_write_dset(g, "normal_y", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, c->n, c->ny, "m",
                             "y of the boundary particle's vector to its wall surface") < 0))
        rc = wfail(w, "/particles/normal_x, normal_y");
    H5Gclose(g);
    return rc;
}

int sph2d_h5_write_core_params(hid_t g, const sph2d_params *p, int with_units)
{
    size_t nrow;
    const sph2d_core_param *rows = sph2d_core_params(&nrow);
    for (size_t r = 0; r < nrow; r++) {
        const sph2d_core_param *row = &rows[r];
        const char *field = (const char *)p + row->offset;
        int st;
        if (row->spec.type == SPH2D_PARAM_DOUBLE) {
            double v;
            memcpy(&v, field, sizeof v);
            st = sph2d_h5_write_attr_double(g, row->spec.name, v);
        } else {
            int64_t v;
            memcpy(&v, field, sizeof v);
            if (row->choices != NULL) { /* a string enum stored as its index */
                const char *s = row->choices;
                for (int64_t k = 0; k < v && s != NULL; k++) {
                    s = strchr(s, '|');
                    s = s ? s + 1 : NULL;
                }
                if (v < 0 || s == NULL)
                    return -1;
                const char *e = strchr(s, '|');
                char buf[256];
                snprintf(buf, sizeof buf, "%.*s", (int)(e ? (size_t)(e - s) : strlen(s)), s);
                st = sph2d_h5_write_attr_string(g, row->spec.name, buf);
            } else {
                st = sph2d_h5_write_attr_int64(g, row->spec.name, v);
            }
        }
        if (st < 0)
            return -1;
        if (with_units) {
            char un[300];
            snprintf(un, sizeof un, "units:%s", row->spec.name);
            if (sph2d_h5_write_attr_string(g, un, row->spec.unit) < 0)
                return -1;
        }
    }
    return 0;
}

static int write_parameters(const wr *w, hid_t file, const sph2d_params *p)
{
    hid_t g = sph2d_h5_new_group(file, "parameters");
    if (g < 0)
        return wfail(w, "/parameters");
    int rc = SPH2D_OK;
    if (sph2d_h5_write_core_params(g, p, 0) < 0)
        rc = wfail(w, "/parameters (an integrator index out of range?)");
    H5Gclose(g);
    return rc;
}

static int write_plugins(const wr *w, hid_t file, const sph2d_case *c)
{
    hid_t g = sph2d_h5_new_group(file, "plugins");
    if (g < 0)
        return wfail(w, "/plugins");
    const sph2d_plugin_choice *ch[4] = {&c->kernel, &c->eos, &c->rheology, &c->contact};
    const char *kinds[4] = {"kernel", "eos", "rheology", "contact"};
    int rc = SPH2D_OK;
    for (int k = 0; k < 4 && rc == SPH2D_OK; k++) {
        if (k == 3 && ch[k]->id[0] == '\0')
            continue; /* contact is optional: no id, no group */
        char what[64];
        snprintf(what, sizeof what, "/plugins/%s", kinds[k]);
        hid_t pg = sph2d_h5_new_group(g, kinds[k]);
        if (pg < 0 || sph2d_h5_write_attr_string(pg, "id", ch[k]->id) < 0 ||
            (ch[k]->file && sph2d_h5_write_attr_string(pg, "file", ch[k]->file) < 0) ||
            sph2d_h5_write_paramset(pg, ch[k]->params) < 0)
            rc = wfail(w, what);
        if (pg >= 0)
            H5Gclose(pg);
    }
    H5Gclose(g);
    return rc;
}

/* An imposed motion's series: t, vx, vy and omega (zeros when the case has none). */
static int write_series(hid_t g, const sph2d_body *b)
{
    double *zeros = b->somega ? NULL : calloc(b->n ? b->n : 1, sizeof *zeros);
    int bad = (!b->somega && !zeros) ||
              sph2d_h5_write_dset(g, "t", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, b->n, b->t, "s",
                                  "sample times") < 0 ||
              sph2d_h5_write_dset(g, "vx", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, b->n, b->svx, "m s-1",
                                  "velocity x of G (the reference point)") < 0 ||
              sph2d_h5_write_dset(g, "vy", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, b->n, b->svy, "m s-1",
                                  "velocity y of G (the reference point)") < 0 ||
              sph2d_h5_write_dset(g, "omega", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, b->n,
                                  b->somega ? b->somega : zeros, "rad s-1", "angular velocity") < 0;
    free(zeros);
    return bad ? -1 : 0;
}

/* One /bodies/<k> group (docs/case-format.md). */
static int write_body(hid_t g, const sph2d_body *b)
{
    const int is_free = b->motion == SPH2D_BODY_FREE;
    if ((b->name && sph2d_h5_write_attr_string(g, "name", b->name) < 0) ||
        sph2d_h5_write_attr_string(g, "motion", is_free ? "free" : "imposed") < 0 ||
        sph2d_h5_write_attr_double(g, "cx", b->cx) < 0 || sph2d_h5_write_attr_double(g, "cy", b->cy) < 0 ||
        sph2d_h5_write_attr_double(g, "angle", b->angle) < 0)
        return -1;
    if ((is_free || b->mass > 0) && sph2d_h5_write_attr_double(g, "mass", b->mass) < 0)
        return -1;
    if ((is_free || b->inertia > 0) && sph2d_h5_write_attr_double(g, "inertia", b->inertia) < 0)
        return -1;
    if (is_free) {
        const char *names[6] = {"vx", "vy", "omega", "force_x", "force_y", "torque"};
        const double v[6] = {b->vx, b->vy, b->omega, b->fx_ext, b->fy_ext, b->torque_ext};
        for (int k = 0; k < 6; k++)
            if (sph2d_h5_write_attr_double(g, names[k], v[k]) < 0)
                return -1;
        if (sph2d_h5_write_attr_int64(g, "fixed", b->fixed) < 0)
            return -1;
    } else if (sph2d_h5_write_attr_string(g, "interpolation",
                                          b->interpolation == SPH2D_INTERP_CUBIC ? "cubic" : "linear") < 0 ||
               write_series(g, b) < 0) {
        return -1;
    }
    if (b->n_outline > 0 &&
        (sph2d_h5_write_dset(g, "outline_x", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, b->n_outline, b->ox,
                             "m", "outline vertices u, body frame") < 0 ||
         sph2d_h5_write_dset(g, "outline_y", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, b->n_outline, b->oy,
                             "m", "outline vertices v, body frame") < 0 ||
         sph2d_h5_write_attr_double(g, "outline_support", b->outline_support) < 0 ||
         sph2d_h5_write_attr_double(g, "outline_inset", b->outline_inset) < 0))
        return -1;
    return 0;
}

/* /bodies, or for a case read from an earlier file (legacy_motions) the /motions it had, so
 * that a case reads back as it was written. */
static int write_bodies(const wr *w, hid_t file, const sph2d_case *c)
{
    if (c->n_bodies == 0)
        return SPH2D_OK;
    if (c->bodies == NULL)
        return sph2d_error_set(w->err, SPH2D_ERR_INPUT, "%s: n_bodies = %zu but no bodies",
                               w->path, c->n_bodies);
    const char *gname = c->legacy_motions ? "motions" : "bodies";
    hid_t g = sph2d_h5_new_group(file, gname);
    if (g < 0)
        return wfail(w, c->legacy_motions ? "/motions" : "/bodies");
    int rc = SPH2D_OK;
    for (size_t m = 0; m < c->n_bodies && rc == SPH2D_OK; m++) {
        const sph2d_body *b = &c->bodies[m];
        char name[32], what[64];
        snprintf(name, sizeof name, "%zu", m);
        snprintf(what, sizeof what, "/%s/%zu", gname, m);
        hid_t mg = sph2d_h5_new_group(g, name);
        int bad = mg < 0;
        if (!bad && c->legacy_motions)
            bad = write_series(mg, b) < 0 || sph2d_h5_write_attr_double(mg, "cx", b->cx) < 0 ||
                  sph2d_h5_write_attr_double(mg, "cy", b->cy) < 0;
        else if (!bad)
            bad = write_body(mg, b) < 0;
        if (bad)
            rc = wfail(w, what);
        if (mg >= 0)
            H5Gclose(mg);
    }
    H5Gclose(g);
    return rc;
}

static int write_probes(const wr *w, hid_t file, const sph2d_probes *pr)
{
    if (pr->n_pressure == 0 && pr->n_height == 0)
        return SPH2D_OK;
    hid_t g = sph2d_h5_new_group(file, "probes");
    if (g < 0)
        return wfail(w, "/probes");
    int rc = SPH2D_OK;
    if (pr->n_pressure > 0) {
        hid_t sg = sph2d_h5_new_group(g, "pressure");
        if (sg < 0 ||
            sph2d_h5_write_dset(sg, "x", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, pr->n_pressure, pr->px,
                                "m", "pressure probe x") < 0 ||
            sph2d_h5_write_dset(sg, "y", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, pr->n_pressure, pr->py,
                                "m", "pressure probe y") < 0 ||
            sph2d_h5_write_dset_strings(sg, "name", pr->n_pressure, pr->pname,
                                        "pressure probe names") < 0 ||
            (pr->psupport &&
             sph2d_h5_write_dset(sg, "support", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, pr->n_pressure,
                                 pr->psupport, "1", "probe reach in kernel supports") < 0) ||
            (pr->pbody &&
             sph2d_h5_write_dset(sg, "body", H5T_STD_I32LE, H5T_NATIVE_INT32, pr->n_pressure,
                                 pr->pbody, "1", "the body a probe moves with, -1 fixed") < 0))
            rc = wfail(w, "/probes/pressure");
        if (sg >= 0)
            H5Gclose(sg);
    }
    if (rc == SPH2D_OK && pr->n_height > 0) {
        hid_t sg = sph2d_h5_new_group(g, "height");
        if (sg < 0 ||
            sph2d_h5_write_dset(sg, "x", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, pr->n_height, pr->hx,
                                "m", "height gauge abscissa") < 0 ||
            sph2d_h5_write_dset(sg, "y0", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, pr->n_height,
                                pr->hy0, "m", "bottom of the searched segment") < 0 ||
            sph2d_h5_write_dset(sg, "y1", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, pr->n_height,
                                pr->hy1, "m", "top of the searched segment") < 0 ||
            sph2d_h5_write_dset_strings(sg, "name", pr->n_height, pr->hname,
                                        "height gauge names") < 0)
            rc = wfail(w, "/probes/height");
        if (sg >= 0)
            H5Gclose(sg);
    }
    H5Gclose(g);
    return rc;
}

/* Writes c to path, replacing any existing file (this is the builders' API: they
 * regenerate cases at will; only run outputs are protected against overwriting).  The
 * case is not checked, so that tests can write bad cases for the reader to refuse; a
 * builder calls sph2d_case_check first.  A failed write leaves path as it was. */
int sph2d_case_write(const char *path, const sph2d_case *c, sph2d_error *err)
{
    if (path == NULL || c == NULL)
        return sph2d_error_set(err, SPH2D_ERR_INPUT, "sph2d_case_write: no %s",
                               path ? "case" : "path");
    if (sph2d_case_layout(c, path, err) != SPH2D_OK)
        return SPH2D_ERR_ABI;
    if (c->n > 0 && (!c->x || !c->y || !c->vx || !c->vy || !c->rho || !c->mass || !c->kind))
        return sph2d_error_set(err, SPH2D_ERR_INPUT, "%s: particle arrays not allocated", path);
    /* written beside path and renamed onto it once whole (file_replace.h) */
    sph2d_replace rep;
    int rc = sph2d_replace_begin(&rep, path, 1, NULL, 0, err);
    if (rc != SPH2D_OK)
        return rc;
    sph2d_h5_quiet q;
    sph2d_h5_quiet_begin(&q);
    wr w = {path, err};
    hid_t file = sph2d_h5_create(rep.tmp, H5F_ACC_TRUNC, SPH2D_H5_LAYOUT_CASE);
    if (file < 0) {
        rc = sph2d_error_set(err, SPH2D_ERR_IO, "%s: cannot create", path);
    } else {
        if (sph2d_h5_write_attr_int64(file, "format_version", c->format_version) < 0)
            rc = wfail(&w, "/format_version");
        else if (c->title && sph2d_h5_write_attr_string(file, "title", c->title) < 0)
            rc = wfail(&w, "/title");
        if (rc == SPH2D_OK && (rc = write_particles(&w, file, c)) == SPH2D_OK &&
            (rc = write_parameters(&w, file, &c->params)) == SPH2D_OK &&
            (rc = write_plugins(&w, file, c)) == SPH2D_OK &&
            (rc = write_bodies(&w, file, c)) == SPH2D_OK)
            rc = write_probes(&w, file, &c->probes);
        if (H5Fclose(file) < 0 && rc == SPH2D_OK)
            rc = sph2d_error_set(err, SPH2D_ERR_IO, "%s: cannot close (disk full?)", path);
        if (rc == SPH2D_OK)
            rc = sph2d_replace_commit(&rep, 1, err);
    }
    sph2d_replace_end(&rep); /* a failed write leaves path as it was */
    sph2d_h5_quiet_end(&q);
    return rc;
}
