/* Run output files (docs/case-format.md, "Output file") and their XDMF sidecar for ParaView. */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "gitrev.h"
#include <stddef.h>

#include "file_replace.h"
#include "h5io.h"
#include "layout.h"

#define N_DIAG 12

static const struct {
    const char *name, *units, *description;
} diag_cols[N_DIAG] = {
    {"time", "s", "simulated time of the sample"},
    {"step", "1", "time steps done"},
    {"dt", "s", "last time step"},
    {"ekin", "J m-1", "kinetic energy of the fluid, sum m v^2/2"},
    {"epot", "J m-1", "potential energy of the fluid, sum -m g.x"},
    {"eint", "J m-1", "internal (EOS) energy of the fluid, sum m e(rho)"},
    {"mass", "kg m-1", "total fluid mass"},
    {"vmax", "m s-1", "largest fluid speed"},
    {"px", "kg s-1", "momentum x of the fluid, sum m vx"},
    {"py", "kg s-1", "momentum y of the fluid, sum m vy"},
    {"edis", "J m-1", "work the pair terms (artificial viscosity, viscous laws) took since t = 0"},
    {"econtact", "J m-1", "work the contact law took from the bodies since t = 0"},
};

/* The bodies' series (/series/bodies): one 2-D dataset (samples x bodies) per field of
 * sph2d_body_sample, in its order. */
#define N_BODY 16
#define BODY_COL(f) offsetof(sph2d_body_sample, f)
static const struct {
    const char *name, *units, *description;
    size_t offset; /* of the field in sph2d_body_sample */
} body_cols[N_BODY] = {
    {"x", "m", "centre of gravity x", BODY_COL(x)},
    {"y", "m", "centre of gravity y", BODY_COL(y)},
    {"angle", "rad", "angle of the body frame", BODY_COL(angle)},
    {"vx", "m s-1", "velocity x of the centre of gravity", BODY_COL(vx)},
    {"vy", "m s-1", "velocity y of the centre of gravity", BODY_COL(vy)},
    {"omega", "rad s-1", "angular velocity", BODY_COL(omega)},
    {"fx", "N m-1", "force x of the fluid on the body's particles (last force evaluation)", BODY_COL(fx)},
    {"fy", "N m-1", "force y of the fluid on the body's particles (last force evaluation)", BODY_COL(fy)},
    {"torque", "N", "torque about G of the fluid on the body's particles", BODY_COL(torque)},
    {"fx_pressure", "N m-1", "force x of the MLS pressure on the outline, -integral p n dl (NaN without outline)",
     BODY_COL(fx_p)},
    {"fy_pressure", "N m-1", "force y of the MLS pressure on the outline, -integral p n dl (NaN without outline)",
     BODY_COL(fy_p)},
    {"torque_pressure", "N", "torque about G of the MLS pressure on the outline", BODY_COL(torque_p)},
    {"fx_contact", "N m-1", "force x of the contact law (force laws: last evaluation; impulse laws: "
     "momentum change of the last step / dt; 0 without contact)", BODY_COL(fx_c)},
    {"fy_contact", "N m-1", "force y of the contact law, likewise", BODY_COL(fy_c)},
    {"torque_contact", "N", "torque about G of the contact law, likewise", BODY_COL(torque_c)},
    {"contacts", "1", "contacts the law acted on (last evaluation or step)", BODY_COL(contacts)},
};

/* Rows of a 1-D series chunk: samples are small, so chunks hold many of them. */
#define SERIES_CHUNK 512
#define PROBE_CHUNK 64

struct sph2d_output {
    hid_t file, frames;
    hid_t diag[N_DIAG];
    hid_t ptime, ppressure, pheight;
    hid_t body[N_BODY];          /* the bodies' series, samples x n_bodies */
    size_t n_bodies;
    double *body_row;            /* one field of every body: a row of one of them */
    size_t n;                    /* particles per frame */
    size_t n_pressure, n_height; /* columns of the probe series */
    hsize_t rows;                /* samples written */
    size_t n_frames, cap_frames;
    double *frame_time;          /* for the XDMF rewrite */
    char *path, *xdmf, *h5ref;   /* h5ref: the XML-escaped basename XDMF refers to */
    char *keep;                  /* the case file, which no file of the output may replace */
    /* a new output is written beside path and renamed onto it at its first frame
     * (file_replace.h); a resumed one is written in place under lock_fd's lock */
    sph2d_replace rep;
    int replacing, overwrite, lock_fd;
};

/* Closes every handle and frees o; -1 when the file's final close failed (its data may
 * not all be on disk). */
static int release(sph2d_output *o)
{
    for (int k = 0; k < N_DIAG; k++)
        if (o->diag[k] >= 0)
            H5Dclose(o->diag[k]);
    hid_t ds[3] = {o->ptime, o->ppressure, o->pheight};
    for (int k = 0; k < 3; k++)
        if (ds[k] >= 0)
            H5Dclose(ds[k]);
    for (int k = 0; k < N_BODY; k++)
        if (o->body[k] >= 0)
            H5Dclose(o->body[k]);
    free(o->body_row);
    if (o->frames >= 0)
        H5Gclose(o->frames);
    int rc = 0;
    if (o->file >= 0 && H5Fclose(o->file) < 0)
        rc = -1;
    if (o->replacing)
        sph2d_replace_end(&o->rep); /* removes the new file unless it has replaced the target */
    if (o->lock_fd >= 0)
        close(o->lock_fd);
    free(o->keep);
    free(o->frame_time);
    free(o->path);
    free(o->xdmf);
    free(o->h5ref);
    free(o);
    return rc;
}

/* The reason is the system's when a write failed (errno is cleared when each entry point
 * starts, so it is this call's): "No space left on device", "Read-only file system". */
static int io_fail(const sph2d_output *o, sph2d_error *err, const char *what)
{
    int e = errno;
    if (e == ENOMEM)
        return sph2d_error_set(err, SPH2D_ERR_NOMEM, "%s: out of memory writing %s", o->path, what);
    return sph2d_error_set(err, SPH2D_ERR_IO, "%s: cannot write %s%s%s", o->path, what,
                           e ? ": " : "", e ? strerror(e) : "");
}

/* ------------------------------------------------------------------ XDMF */

static char *xml_escape(const char *s)
{
    size_t len = 1;
    for (const char *p = s; *p; p++)
        len += (*p == '&' || *p == '<' || *p == '>' || *p == '"' || *p == '\'') ? 6 : 1;
    char *out = malloc(len), *q = out;
    if (out == NULL)
        return NULL;
    for (const char *p = s; *p; p++) {
        const char *rep = *p == '&'   ? "&amp;"
                          : *p == '<' ? "&lt;"
                          : *p == '>' ? "&gt;"
                          : *p == '"' ? "&quot;"
                          : *p == '\'' ? "&apos;"
                                       : NULL;
        if (rep) {
            memcpy(q, rep, strlen(rep));
            q += strlen(rep);
        } else {
            *q++ = *p;
        }
    }
    *q = '\0';
    return out;
}

/* The shortest text that reads back as v (0.1, not 0.10000000000000001). */
static const char *num(char buf[40], double v)
{
    snprintf(buf, 40, "%.15g", v);
    if (isfinite(v) && strtod(buf, NULL) != v)
        snprintf(buf, 40, "%.17g", v);
    return buf;
}

static void xdmf_item(FILE *f, const sph2d_output *o, size_t frame, const char *field, int is_kind)
{
    fprintf(f,
            "          <DataItem Dimensions=\"%zu\" NumberType=\"%s\" Precision=\"%d\" "
            "Format=\"HDF\">%s:/frames/%06zu/%s</DataItem>\n",
            o->n, is_kind ? "UInt" : "Float", is_kind ? 1 : 8, o->h5ref, frame, field);
}

/* Written beside the old one and renamed over it (file_replace.h), so that ParaView, which
 * may reload it at any time, never sees half a file. */
static int write_xdmf(const sph2d_output *o, sph2d_error *err)
{
    sph2d_replace rep;
    const char *keep[1] = {o->keep};
    int rc = sph2d_replace_begin(&rep, o->xdmf, 1, keep, 1, err);
    if (rc != SPH2D_OK)
        return rc;
    int fd = dup(rep.fd);
    FILE *f = fd >= 0 ? fdopen(fd, "w") : NULL;
    if (f == NULL) {
        rc = sph2d_error_set(err, SPH2D_ERR_IO, "%s: cannot write: %s", o->xdmf, strerror(errno));
        if (fd >= 0)
            close(fd);
        sph2d_replace_end(&rep);
        return rc;
    }
    fprintf(f, "<?xml version=\"1.0\" encoding=\"utf-8\"?>\n"
               "<Xdmf xmlns:xi=\"http://www.w3.org/2001/XInclude\" Version=\"3.0\">\n"
               "  <Domain>\n"
               "    <Grid Name=\"particles\" GridType=\"Collection\" CollectionType=\"Temporal\">\n");
    static const char *const fields[] = {"vx", "vy", "rho", "p", "kind"};
    for (size_t k = 0; k < o->n_frames; k++) {
        char tb[40];
        fprintf(f,
                "      <Grid Name=\"frame_%06zu\" GridType=\"Uniform\">\n"
                "        <Time Value=\"%s\"/>\n"
                "        <Topology TopologyType=\"Polyvertex\" NumberOfElements=\"%zu\" "
                "NodesPerElement=\"1\"/>\n"
                "        <Geometry GeometryType=\"X_Y\">\n",
                k, num(tb, o->frame_time[k]), o->n);
        xdmf_item(f, o, k, "x", 0);
        xdmf_item(f, o, k, "y", 0);
        fprintf(f, "        </Geometry>\n");
        for (int j = 0; j < 5; j++) {
            fprintf(f, "        <Attribute Name=\"%s\" AttributeType=\"Scalar\" Center=\"Node\">\n",
                    fields[j]);
            xdmf_item(f, o, k, fields[j], j == 4);
            fprintf(f, "        </Attribute>\n");
        }
        fprintf(f, "      </Grid>\n");
    }
    fprintf(f, "    </Grid>\n  </Domain>\n</Xdmf>\n");
    int bad = ferror(f);
    bad |= fclose(f) != 0;
    if (bad)
        rc = sph2d_error_set(err, SPH2D_ERR_IO, "%s: cannot write: %s", o->xdmf, strerror(errno));
    else
        rc = sph2d_replace_commit(&rep, 1, err);
    sph2d_replace_end(&rep);
    return rc;
}

/* ------------------------------------------------------------------ open */

static int describe(hid_t d, const char *units, const char *description)
{
    return sph2d_h5_write_attr_string(d, "units", units) < 0 ||
                   sph2d_h5_write_attr_string(d, "description", description) < 0
               ? -1
               : 0;
}

/* An empty, growable series: shape (0) or (0, ncol).  HDF5 wants chunk sizes > 0 and no
 * larger than a fixed dimension, so a 2-D series of 0 columns gets an unlimited width. */
static hid_t new_series(hid_t g, const char *name, hid_t ftype, int rank, size_t ncol,
                        const char *units, const char *description)
{
    hsize_t dims[2] = {0, ncol};
    hsize_t maxd[2] = {H5S_UNLIMITED, ncol ? ncol : H5S_UNLIMITED};
    hsize_t chunk[2] = {rank == 1 ? SERIES_CHUNK : PROBE_CHUNK, ncol ? ncol : 1};
    hid_t s = H5Screate_simple(rank, dims, maxd);
    hid_t pl = sph2d_h5_checked_dcpl(rank, chunk);
    hid_t d = H5I_INVALID_HID;
    if (s >= 0 && pl >= 0)
        d = H5Dcreate2(g, name, ftype, s, H5P_DEFAULT, pl, H5P_DEFAULT);
    if (s >= 0)
        H5Sclose(s);
    if (pl >= 0)
        H5Pclose(pl);
    if (d >= 0 && describe(d, units, description) < 0) {
        H5Dclose(d);
        d = H5I_INVALID_HID;
    }
    return d;
}

static void utc_now(char buf[32])
{
    time_t t = time(NULL);
    struct tm tm;
    if (gmtime_r(&t, &tm) == NULL || strftime(buf, 32, "%Y-%m-%dT%H:%M:%SZ", &tm) == 0)
        snprintf(buf, 32, "unknown");
}

static int write_provenance(sph2d_output *o, const sph2d_case *c, const sph2d_provenance *prov,
                            sph2d_error *err)
{
    hid_t g = sph2d_h5_new_group(o->file, "provenance");
    if (g < 0)
        return io_fail(o, err, "/provenance");
    char abi[32], started[32];
    snprintf(abi, sizeof abi, "%u.%u", SPH2D_ABI_MAJOR, SPH2D_ABI_MINOR);
    utc_now(started);
    int rc = SPH2D_OK;
    /* wall_time_s and steps are placeholders until close, so the attributes always exist */
    if (sph2d_h5_write_attr_string(g, "sph2d_version", SPH2D_VERSION) < 0 ||
        sph2d_h5_write_attr_string(g, "git_revision", SPH2D_GIT_REVISION) < 0 ||
        sph2d_h5_write_attr_string(g, "abi_version", abi) < 0 ||
        sph2d_h5_write_attr_string(g, "case_file", prov && prov->case_path ? prov->case_path : "") < 0 ||
        sph2d_h5_write_attr_int64(g, "threads", prov ? prov->threads : 0) < 0 ||
        sph2d_h5_write_attr_string(g, "pair_loop", sph2d_pair_loop_build()) < 0 ||
        sph2d_h5_write_attr_string(g, "started_utc", started) < 0 ||
        sph2d_h5_write_attr_double(g, "wall_time_s", 0.0) < 0 ||
        sph2d_h5_write_attr_int64(g, "steps", 0) < 0)
        rc = io_fail(o, err, "/provenance");
    hid_t pg = rc == SPH2D_OK ? sph2d_h5_new_group(g, "plugins") : H5I_INVALID_HID;
    if (rc == SPH2D_OK && pg < 0)
        rc = io_fail(o, err, "/provenance/plugins");
    size_t np = prov ? prov->n_plugins : 0;
    if (np > sizeof prov->plugins / sizeof prov->plugins[0])
        np = sizeof prov->plugins / sizeof prov->plugins[0];
    for (size_t k = 0; k < np && rc == SPH2D_OK; k++) {
        const sph2d_provenance_plugin *pp = &prov->plugins[k];
        if (pp->kind == NULL)
            continue;
        char what[128];
        snprintf(what, sizeof what, "/provenance/plugins/%s", pp->kind);
        hid_t kg = sph2d_h5_new_group(pg, pp->kind);
        if (kg < 0 || sph2d_h5_write_attr_string(kg, "id", pp->id) < 0 ||
            sph2d_h5_write_attr_string(kg, "version", pp->version) < 0 ||
            sph2d_h5_write_attr_string(kg, "file", pp->file) < 0 ||
            sph2d_h5_write_paramset(kg, pp->params) < 0)
            rc = io_fail(o, err, what);
        if (kg >= 0)
            H5Gclose(kg);
    }
    if (pg >= 0)
        H5Gclose(pg);
    hid_t parg = rc == SPH2D_OK ? sph2d_h5_new_group(g, "parameters") : H5I_INVALID_HID;
    if (rc == SPH2D_OK && (parg < 0 || sph2d_h5_write_core_params(parg, &c->params, 1) < 0))
        rc = io_fail(o, err, "/provenance/parameters");
    if (parg >= 0)
        H5Gclose(parg);
    H5Gclose(g);
    return rc;
}

/* The pressure probes' per-probe columns that the case may leave out: each one's reach in
 * kernel supports (1 where none is given) and the body it rides on (-1 fixed; pressure_x,
 * pressure_y of a riding probe are its body-frame coordinates). */
static int write_probe_columns(hid_t pg, const sph2d_probes *pr)
{
    size_t n = pr->n_pressure;
    double *v = malloc((n ? n : 1) * sizeof *v);
    int32_t *b = malloc((n ? n : 1) * sizeof *b);
    int rc = -1;
    if (v == NULL || b == NULL)
        errno = ENOMEM;
    if (v != NULL && b != NULL) {
        for (size_t k = 0; k < n; k++) {
            v[k] = sph2d_probe_support(pr, k);
            b[k] = pr->pbody ? pr->pbody[k] : -1;
        }
        rc = sph2d_h5_write_dset(pg, "pressure_support", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, n, v, "1",
                                 "pressure probe reach in kernel supports") < 0 ||
                     sph2d_h5_write_dset(pg, "pressure_body", H5T_STD_I32LE, H5T_NATIVE_INT32, n, b, "1",
                                         "the body a pressure probe moves with (-1 fixed)") < 0
                 ? -1
                 : 0;
    }
    free(v);
    free(b);
    return rc;
}

/* /series/bodies: the names, then one growable series per field. */
static int write_body_series(sph2d_output *o, hid_t s, const sph2d_case *c, sph2d_error *err)
{
    hid_t bg = sph2d_h5_new_group(s, "bodies");
    if (bg < 0)
        return io_fail(o, err, "/series/bodies");
    int rc = SPH2D_OK;
    char **names = calloc(c->n_bodies ? c->n_bodies : 1, sizeof *names);
    if (names == NULL)
        rc = sph2d_error_set(err, SPH2D_ERR_NOMEM, "%s: out of memory", o->path);
    for (size_t k = 0; rc == SPH2D_OK && k < c->n_bodies; k++)
        names[k] = c->bodies[k].name ? c->bodies[k].name : "";
    if (rc == SPH2D_OK &&
        sph2d_h5_write_dset_strings(bg, "name", c->n_bodies, names, "body names") < 0)
        rc = io_fail(o, err, "/series/bodies/name");
    free(names);
    for (int k = 0; k < N_BODY && rc == SPH2D_OK; k++) {
        o->body[k] = new_series(bg, body_cols[k].name, H5T_IEEE_F64LE, 2, c->n_bodies,
                                body_cols[k].units, body_cols[k].description);
        if (o->body[k] < 0)
            rc = io_fail(o, err, "/series/bodies");
    }
    H5Gclose(bg);
    return rc;
}

static int write_series(sph2d_output *o, const sph2d_case *c, sph2d_error *err)
{
    hid_t s = sph2d_h5_new_group(o->file, "series");
    hid_t dg = s >= 0 ? sph2d_h5_new_group(s, "diagnostics") : H5I_INVALID_HID;
    hid_t pg = s >= 0 ? sph2d_h5_new_group(s, "probes") : H5I_INVALID_HID;
    int rc = SPH2D_OK;
    if (dg < 0 || pg < 0)
        rc = io_fail(o, err, "/series");
    for (int k = 0; k < N_DIAG && rc == SPH2D_OK; k++) {
        o->diag[k] = new_series(dg, diag_cols[k].name, k == 1 ? H5T_STD_I64LE : H5T_IEEE_F64LE, 1,
                                0, diag_cols[k].units, diag_cols[k].description);
        if (o->diag[k] < 0)
            rc = io_fail(o, err, "/series/diagnostics");
    }
    const sph2d_probes *pr = &c->probes;
    if (rc == SPH2D_OK) {
        o->ptime = new_series(pg, "time", H5T_IEEE_F64LE, 1, 0, "s", "simulated time of the sample");
        o->ppressure = new_series(pg, "pressure", H5T_IEEE_F64LE, 2, pr->n_pressure, "Pa",
                                  "pressure at each probe (samples x probes), NaN without fluid");
        o->pheight = new_series(pg, "height", H5T_IEEE_F64LE, 2, pr->n_height, "m",
                                "water height above y0 at each gauge (samples x gauges)");
        if (o->ptime < 0 || o->ppressure < 0 || o->pheight < 0)
            rc = io_fail(o, err, "/series/probes");
    }
    if (rc == SPH2D_OK &&
        (sph2d_h5_write_dset(pg, "pressure_x", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, pr->n_pressure,
                             pr->px, "m", "pressure probe x") < 0 ||
         sph2d_h5_write_dset(pg, "pressure_y", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, pr->n_pressure,
                             pr->py, "m", "pressure probe y") < 0 ||
         sph2d_h5_write_dset_strings(pg, "pressure_name", pr->n_pressure, pr->pname,
                                     "pressure probe names") < 0 ||
         write_probe_columns(pg, pr) < 0 ||
         sph2d_h5_write_dset(pg, "height_x", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, pr->n_height,
                             pr->hx, "m", "height gauge abscissa") < 0 ||
         sph2d_h5_write_dset(pg, "height_y0", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, pr->n_height,
                             pr->hy0, "m", "bottom of the gauge segment") < 0 ||
         sph2d_h5_write_dset(pg, "height_y1", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, pr->n_height,
                             pr->hy1, "m", "top of the gauge segment") < 0 ||
         sph2d_h5_write_dset_strings(pg, "height_name", pr->n_height, pr->hname,
                                     "height gauge names") < 0))
        rc = io_fail(o, err, "/series/probes");
    if (rc == SPH2D_OK)
        rc = write_body_series(o, s, c, err);
    if (pg >= 0)
        H5Gclose(pg);
    if (dg >= 0)
        H5Gclose(dg);
    if (s >= 0)
        H5Gclose(s);
    return rc;
}

/* A new output for the case's counts, every handle invalid, its names made (path, XDMF
 * sidecar, the base name XDMF refers to, the case file to keep); NULL when out of memory. */
static sph2d_output *output_new(const char *path, const sph2d_case *c, const char *keep)
{
    sph2d_output *o = calloc(1, sizeof *o);
    if (o == NULL)
        return NULL;
    o->file = o->frames = o->ptime = o->ppressure = o->pheight = H5I_INVALID_HID;
    for (int k = 0; k < N_DIAG; k++)
        o->diag[k] = H5I_INVALID_HID;
    for (int k = 0; k < N_BODY; k++)
        o->body[k] = H5I_INVALID_HID;
    o->rep.fd = o->rep.old_fd = o->lock_fd = -1;
    o->n_bodies = c->n_bodies;
    o->n = c->n;
    o->n_pressure = c->probes.n_pressure;
    o->n_height = c->probes.n_height;
    const char *base = strrchr(path, '/');
    o->path = strdup(path);
    o->xdmf = sph2d_sidecar_path(path, ".xdmf", ".xdmf");
    o->h5ref = xml_escape(base ? base + 1 : path);
    o->keep = keep && *keep ? strdup(keep) : NULL;
    o->body_row = malloc((c->n_bodies ? c->n_bodies : 1) * sizeof *o->body_row);
    if (o->path == NULL || o->xdmf == NULL || o->h5ref == NULL || o->body_row == NULL ||
        (keep && *keep && o->keep == NULL)) {
        release(o);
        return NULL;
    }
    return o;
}

/* The output and the files named after it (its XDMF sidecar, its restart file) are regular
 * files or absent, and none of them is the case file. */
static int check_names(const char *path, const char *case_path, sph2d_error *err)
{
    const char *keep[1] = {case_path};
    char *xdmf = sph2d_sidecar_path(path, ".xdmf", ".xdmf");
    char *restart = sph2d_sidecar_path(path, ".restart.h5", ".restart");
    int rc = xdmf && restart ? SPH2D_OK : sph2d_error_set(err, SPH2D_ERR_NOMEM, "%s: out of memory", path);
    if (rc == SPH2D_OK)
        rc = sph2d_replace_check(path, keep, 1, err);
    if (rc == SPH2D_OK)
        rc = sph2d_replace_check(xdmf, keep, 1, err);
    if (rc == SPH2D_OK)
        rc = sph2d_replace_check(restart, keep, 1, err);
    free(xdmf);
    free(restart);
    return rc;
}

/* Makes the new file beside path (refused when path exists unless overwrite, so that a
 * finished run is never lost by a repeated command, and when another run writes it) with
 * status "running"; its first frame renames it onto path.  On failure path is untouched. */
int sph2d_output_open_sized(const char *path, int overwrite, const sph2d_case *c,
                            const sph2d_provenance *prov, size_t prov_size, sph2d_output **out,
                            sph2d_error *err)
{
    if (prov_size != sizeof *prov)
        return sph2d_layout_exact("sph2d_provenance", prov_size, sizeof *prov, err);
    errno = 0;
    if (out != NULL)
        *out = NULL;
    if (path == NULL || c == NULL || out == NULL)
        return sph2d_error_set(err, SPH2D_ERR_INPUT, "sph2d_output_open: missing %s",
                               path == NULL ? "path" : c == NULL ? "case" : "output pointer");
    if (sph2d_case_layout(c, path, err) != SPH2D_OK)
        return SPH2D_ERR_ABI;
    const char *case_path = prov && prov->case_path && *prov->case_path ? prov->case_path : NULL;
    int rc = check_names(path, case_path, err);
    if (rc != SPH2D_OK)
        return rc;
    sph2d_replace rep;
    const char *keep[1] = {case_path};
    if ((rc = sph2d_replace_begin(&rep, path, overwrite, keep, 1, err)) != SPH2D_OK)
        return rc;
    sph2d_output *o = output_new(rep.target, c, case_path);
    if (o == NULL) {
        sph2d_replace_end(&rep);
        return sph2d_error_set(err, SPH2D_ERR_NOMEM, "%s: out of memory", path);
    }
    o->rep = rep;
    o->replacing = 1;
    o->overwrite = overwrite;

    sph2d_h5_quiet q;
    sph2d_h5_quiet_begin(&q);
    /* the empty file that sph2d_replace_begin made, this process's own */
    o->file = sph2d_h5_create(o->rep.tmp, H5F_ACC_TRUNC, SPH2D_H5_LAYOUT_OUTPUT);
    if (o->file < 0) {
        int e = errno;
        rc = sph2d_error_set(err, SPH2D_ERR_IO, "%s: cannot create%s%s", path, e ? ": " : "",
                             e ? strerror(e) : "");
        release(o);
        sph2d_h5_quiet_end(&q);
        return rc;
    }
    if (sph2d_h5_write_attr_int64(o->file, "format_version", SPH2D_OUTPUT_FORMAT_VERSION) < 0 ||
        sph2d_h5_write_attr_string(o->file, "status", "running") < 0 ||
        sph2d_h5_write_attr_string(o->file, "message", "") < 0)
        rc = io_fail(o, err, "the root attributes");
    if (rc == SPH2D_OK)
        rc = write_provenance(o, c, prov, err);
    if (rc == SPH2D_OK && (o->frames = sph2d_h5_new_group(o->file, "frames")) < 0)
        rc = io_fail(o, err, "/frames");
    if (rc == SPH2D_OK)
        rc = write_series(o, c, err);
    if (rc == SPH2D_OK && H5Fflush(o->file, H5F_SCOPE_GLOBAL) < 0)
        rc = io_fail(o, err, "(flush)");
    if (rc != SPH2D_OK)
        release(o);
    else
        *out = o;
    sph2d_h5_quiet_end(&q);
    return rc;
}

/* Once the first frame is on disk: the new file takes the target's name, and the XDMF
 * sidecar (an empty collection until then) follows. */
static int commit(sph2d_output *o, sph2d_error *err)
{
    if (!o->replacing || o->rep.committed)
        return SPH2D_OK;
    return sph2d_replace_commit(&o->rep, o->overwrite, err);
}

/* ------------------------------------------------------------------ resume */

/* The series dataset `path` with `ncol` columns (0: 1-D), cut to `rows` rows. */
static hid_t reopen_series(hid_t file, const char *path, int rank, size_t ncol, hsize_t rows)
{
    hid_t d = H5Dopen2(file, path, H5P_DEFAULT);
    if (d < 0)
        return d;
    hid_t sp = H5Dget_space(d);
    hsize_t dims[2] = {0, 0};
    int ok = sp >= 0 && H5Sget_simple_extent_ndims(sp) == rank &&
             H5Sget_simple_extent_dims(sp, dims, NULL) >= 0 && dims[0] >= rows &&
             (rank == 1 || dims[1] == ncol);
    if (sp >= 0)
        H5Sclose(sp);
    hsize_t cut[2] = {rows, ncol};
    if (!ok || H5Dset_extent(d, cut) < 0) {
        H5Dclose(d);
        return H5I_INVALID_HID;
    }
    return d;
}

int sph2d_output_resume(const char *path, const sph2d_case *c, size_t frames, uint64_t rows,
                        sph2d_output **out, sph2d_error *err)
{
    errno = 0;
    *out = NULL;
    if (sph2d_h5_superblock_version(path) < 2)
        return sph2d_error_set(err, SPH2D_ERR_INPUT, "%s: not an output file of format %d", path,
                               SPH2D_OUTPUT_FORMAT_VERSION);
    sph2d_output *o = output_new(path, c, NULL);
    if (o != NULL) {
        o->rows = rows;
        o->cap_frames = frames + 64;
        if ((o->frame_time = malloc(o->cap_frames * sizeof *o->frame_time)) == NULL) {
            release(o);
            o = NULL;
        }
    }
    if (o == NULL)
        return sph2d_error_set(err, SPH2D_ERR_NOMEM, "%s: out of memory", path);
    /* written in place: under the lock another run's replacement of path checks */
    int rc = sph2d_lock_in_place(path, NULL, 0, &o->lock_fd, err);
    if (rc != SPH2D_OK) {
        release(o);
        return rc;
    }
    sph2d_h5_quiet q;
    sph2d_h5_quiet_begin(&q);
    hid_t fapl = H5Pcreate(H5P_FILE_ACCESS);
    if (fapl >= 0 && H5Pset_libver_bounds(fapl, H5F_LIBVER_V18, H5F_LIBVER_V18) >= 0)
        o->file = H5Fopen(path, H5F_ACC_RDWR, fapl);
    if (fapl >= 0)
        H5Pclose(fapl);
    int64_t version = 0;
    char *status = NULL;
    if (o->file < 0)
        rc = sph2d_error_set(err, SPH2D_ERR_IO, "%s: cannot open for writing", path);
    else if ((rc = sph2d_h5_refuse_foreign(o->file, path, err)) != SPH2D_OK)
        ; /* before any object is opened by name: a link to a FIFO would block */
    else if (sph2d_h5_attr_int64(o->file, "format_version", &version) != SPH2D_H5_OK ||
             version != SPH2D_OUTPUT_FORMAT_VERSION ||
             sph2d_h5_attr_string(o->file, "status", &status) != SPH2D_H5_OK)
        rc = sph2d_error_set(err, SPH2D_ERR_INPUT, "%s: not an output file of format %d", path,
                             SPH2D_OUTPUT_FORMAT_VERSION);
    else if (strcmp(status, "completed") == 0)
        rc = sph2d_error_set(err, SPH2D_ERR_INPUT, "%s: the run is completed: nothing to resume", path);
    free(status);
    if (rc == SPH2D_OK && (o->frames = H5Gopen2(o->file, "frames", H5P_DEFAULT)) < 0)
        rc = sph2d_error_set(err, SPH2D_ERR_INPUT, "%s: no /frames", path);
    /* frames [0, frames) stay: each must be whole; those after go (the run writes them again) */
    for (size_t k = 0; rc == SPH2D_OK && k < frames; k++) {
        char name[32];
        snprintf(name, sizeof name, "%06zu", k);
        hid_t g = H5Gopen2(o->frames, name, H5P_DEFAULT);
        sph2d_h5_dset_info info;
        if (g < 0 || sph2d_h5_attr_double(g, "time", &o->frame_time[k]) != SPH2D_H5_OK ||
            sph2d_h5_dset_info_get(g, "kind", &info) != SPH2D_H5_OK || info.dims[0] != o->n)
            rc = sph2d_error_set(err, SPH2D_ERR_INPUT, "%s: frame %s, written before the "
                                 "checkpoint, is missing or damaged", path, name);
        if (g >= 0)
            H5Gclose(g);
    }
    for (size_t k = frames; rc == SPH2D_OK; k++) {
        char name[32];
        snprintf(name, sizeof name, "%06zu", k);
        htri_t ex = H5Lexists(o->frames, name, H5P_DEFAULT);
        if (ex <= 0)
            break;
        if (H5Ldelete(o->frames, name, H5P_DEFAULT) < 0)
            rc = io_fail(o, err, "/frames (dropping the frames after the checkpoint)");
    }
    o->n_frames = frames;
    for (int k = 0; k < N_DIAG && rc == SPH2D_OK; k++) {
        char p[64];
        snprintf(p, sizeof p, "series/diagnostics/%s", diag_cols[k].name);
        if ((o->diag[k] = reopen_series(o->file, p, 1, 0, rows)) < 0)
            rc = sph2d_error_set(err, SPH2D_ERR_INPUT, "%s: /%s is missing or shorter than the "
                                 "checkpoint's %llu rows", path, p, (unsigned long long)rows);
    }
    if (rc == SPH2D_OK &&
        ((o->ptime = reopen_series(o->file, "series/probes/time", 1, 0, rows)) < 0 ||
         (o->ppressure = reopen_series(o->file, "series/probes/pressure", 2, o->n_pressure, rows)) < 0 ||
         (o->pheight = reopen_series(o->file, "series/probes/height", 2, o->n_height, rows)) < 0))
        rc = sph2d_error_set(err, SPH2D_ERR_INPUT, "%s: /series/probes do not match the case", path);
    for (int k = 0; k < N_BODY && rc == SPH2D_OK; k++) {
        char p[64];
        snprintf(p, sizeof p, "series/bodies/%s", body_cols[k].name);
        if ((o->body[k] = reopen_series(o->file, p, 2, o->n_bodies, rows)) < 0)
            rc = sph2d_error_set(err, SPH2D_ERR_INPUT, "%s: /%s does not match the case", path, p);
    }
    if (rc == SPH2D_OK && (sph2d_h5_write_attr_string(o->file, "status", "running") < 0 ||
                           sph2d_h5_write_attr_string(o->file, "message", "") < 0 ||
                           H5Fflush(o->file, H5F_SCOPE_GLOBAL) < 0))
        rc = io_fail(o, err, "/status");
    if (rc == SPH2D_OK)
        rc = write_xdmf(o, err);
    if (rc != SPH2D_OK)
        release(o);
    else
        *out = o;
    sph2d_h5_quiet_end(&q);
    return rc;
}

int sph2d_output_completed(const char *path)
{
    if (sph2d_h5_superblock_version(path) < 2)
        return 0;
    sph2d_h5_quiet q;
    sph2d_h5_quiet_begin(&q);
    hid_t f;
    sph2d_error ignored = {0};
    char *status = NULL;
    int done = 0;
    if (sph2d_h5_open_read(path, 1, &f, &ignored) == SPH2D_OK) {
        done = sph2d_h5_attr_string(f, "status", &status) == SPH2D_H5_OK && strcmp(status, "completed") == 0;
        free(status);
        H5Fclose(f);
    }
    sph2d_h5_quiet_end(&q);
    return done;
}

uint64_t sph2d_output_rows(const sph2d_output *o) { return o ? (uint64_t)o->rows : 0; }

int sph2d_output_flush(sph2d_output *o, sph2d_error *err)
{
    errno = 0;
    sph2d_h5_quiet q;
    sph2d_h5_quiet_begin(&q);
    int rc = H5Fflush(o->file, H5F_SCOPE_GLOBAL) < 0 ? io_fail(o, err, "(flush)") : SPH2D_OK;
    sph2d_h5_quiet_end(&q);
    return rc;
}
size_t sph2d_output_frames(const sph2d_output *o) { return o ? o->n_frames : 0; }

/* ------------------------------------------------------------------ frames, samples */

int sph2d_output_frame(sph2d_output *o, double time, int64_t step, size_t n, const double *x,
                       const double *y, const double *vx, const double *vy, const double *rho,
                       const double *p, const uint8_t *kind, sph2d_error *err)
{
    errno = 0;
    if (o == NULL)
        return sph2d_error_set(err, SPH2D_ERR_INTERNAL, "sph2d_output_frame: no output");
    if (n != o->n)
        return sph2d_error_set(err, SPH2D_ERR_INTERNAL,
                               "%s: a frame of %zu particles, the case has %zu", o->path, n, o->n);
    if (!x || !y || !vx || !vy || !rho || !p || !kind)
        return sph2d_error_set(err, SPH2D_ERR_INTERNAL, "%s: a frame array is missing", o->path);
    if (o->n_frames == o->cap_frames) {
        size_t cap = o->cap_frames ? 2 * o->cap_frames : 64;
        double *nt = realloc(o->frame_time, cap * sizeof *nt);
        if (nt == NULL)
            return sph2d_error_set(err, SPH2D_ERR_NOMEM, "%s: out of memory", o->path);
        o->frame_time = nt;
        o->cap_frames = cap;
    }
    sph2d_h5_quiet q;
    sph2d_h5_quiet_begin(&q);
    char name[32], what[64];
    snprintf(name, sizeof name, "%06zu", o->n_frames);
    snprintf(what, sizeof what, "/frames/%s", name);
    const char *fields[6] = {"x", "y", "vx", "vy", "rho", "p"};
    const double *src[6] = {x, y, vx, vy, rho, p};
    const char *units[6] = {"m", "m", "m s-1", "m s-1", "kg m-3", "Pa"};
    const char *desc[6] = {"position x", "position y", "velocity x", "velocity y", "density",
                           "pressure"};
    int rc = SPH2D_OK;
    hid_t g = sph2d_h5_new_group(o->frames, name);
    if (g < 0 || sph2d_h5_write_attr_double(g, "time", time) < 0 ||
        sph2d_h5_write_attr_int64(g, "step", step) < 0)
        rc = io_fail(o, err, what);
    for (int k = 0; k < 6 && rc == SPH2D_OK; k++)
        if (sph2d_h5_write_dset(g, fields[k], H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, n, src[k],
                                units[k], desc[k]) < 0)
            rc = io_fail(o, err, what);
    if (rc == SPH2D_OK && sph2d_h5_write_dset(g, "kind", H5T_STD_U8LE, H5T_NATIVE_UINT8, n, kind,
                                              "1", "0 fluid, 1 boundary") < 0)
        rc = io_fail(o, err, what);
    if (g >= 0)
        H5Gclose(g);
    if (rc != SPH2D_OK) {
        /* a half-written frame must not look like a frame: readers count on complete ones */
        if (g >= 0)
            H5Ldelete(o->frames, name, H5P_DEFAULT);
        sph2d_h5_quiet_end(&q);
        return rc;
    }
    o->frame_time[o->n_frames++] = time;
    /* the flush makes every completed frame (and the samples before it) survive a kill */
    if (H5Fflush(o->file, H5F_SCOPE_GLOBAL) < 0)
        rc = io_fail(o, err, "(flush)");
    if (rc == SPH2D_OK)
        rc = commit(o, err);
    if (rc == SPH2D_OK)
        rc = write_xdmf(o, err);
    sph2d_h5_quiet_end(&q);
    return rc;
}

/* Grows dataset d to row + 1 rows and writes row `row` (ncol values for a 2-D series). */
static int append_row(hid_t d, int rank, hsize_t row, size_t ncol, hid_t memtype, const void *buf)
{
    hsize_t dims[2] = {row + 1, ncol};
    if (H5Dset_extent(d, dims) < 0)
        return -1;
    if (rank == 2 && ncol == 0)
        return 0;
    hsize_t start[2] = {row, 0}, count[2] = {1, ncol};
    hid_t fs = H5Dget_space(d);
    hid_t ms = H5Screate_simple(rank, count, NULL);
    int rc = -1;
    if (fs >= 0 && ms >= 0 && H5Sselect_hyperslab(fs, H5S_SELECT_SET, start, NULL, count, NULL) >= 0 &&
        H5Dwrite(d, memtype, ms, fs, H5P_DEFAULT, buf) >= 0)
        rc = 0;
    if (fs >= 0)
        H5Sclose(fs);
    if (ms >= 0)
        H5Sclose(ms);
    return rc;
}

/* Rows go to HDF5's cache and reach the disk at the next frame or at close: flushing every
 * sample would cost more than the samples themselves.  A failed sample leaves o->rows
 * unchanged, so the next one rewrites the same row and the series stay the same length. */
int sph2d_output_sample_sized(sph2d_output *o, const sph2d_diagnostics *d, size_t d_size,
                              const double *pressure, const double *height,
                              const sph2d_body_sample *bodies, size_t body_size, sph2d_error *err)
{
    int rc = sph2d_layout_exact("sph2d_diagnostics", d_size, sizeof *d, err);
    if (rc != SPH2D_OK || (rc = sph2d_layout_exact("sph2d_body_sample", body_size,
                                                   sizeof *bodies, err)) != SPH2D_OK)
        return rc;
    errno = 0;
    if (o == NULL || d == NULL)
        return sph2d_error_set(err, SPH2D_ERR_INTERNAL, "sph2d_output_sample: no %s",
                               o ? "diagnostics" : "output");
    double *nan_row = NULL;
    size_t wide = o->n_pressure > o->n_height ? o->n_pressure : o->n_height;
    if ((!pressure && o->n_pressure) || (!height && o->n_height)) {
        nan_row = malloc(wide * sizeof *nan_row);
        if (nan_row == NULL)
            return sph2d_error_set(err, SPH2D_ERR_NOMEM, "%s: out of memory", o->path);
        for (size_t k = 0; k < wide; k++)
            nan_row[k] = NAN;
    }
    sph2d_h5_quiet q;
    sph2d_h5_quiet_begin(&q);
    const double vals[N_DIAG] = {d->time, 0,       d->dt, d->ekin, d->epot, d->eint,
                                 d->mass, d->vmax, d->px, d->py,   d->edis, d->econtact};
    hsize_t r = o->rows;
    int bad = 0;
    for (int k = 0; k < N_DIAG && !bad; k++)
        bad = k == 1 ? append_row(o->diag[k], 1, r, 1, H5T_NATIVE_INT64, &d->step)
                     : append_row(o->diag[k], 1, r, 1, H5T_NATIVE_DOUBLE, &vals[k]);
    if (!bad)
        bad = append_row(o->ptime, 1, r, 1, H5T_NATIVE_DOUBLE, &d->time) ||
              append_row(o->ppressure, 2, r, o->n_pressure, H5T_NATIVE_DOUBLE,
                         pressure ? pressure : nan_row) ||
              append_row(o->pheight, 2, r, o->n_height, H5T_NATIVE_DOUBLE, height ? height : nan_row);
    for (int k = 0; k < N_BODY && !bad; k++) {
        for (size_t b = 0; b < o->n_bodies; b++) {
            o->body_row[b] = NAN;
            if (bodies)
                memcpy(&o->body_row[b], (const char *)&bodies[b] + body_cols[k].offset, sizeof(double));
        }
        bad = append_row(o->body[k], 2, r, o->n_bodies, H5T_NATIVE_DOUBLE, o->body_row);
    }
    free(nan_row);
    sph2d_h5_quiet_end(&q);
    if (bad)
        return io_fail(o, err, "/series");
    o->rows = r + 1;
    return SPH2D_OK;
}

/* ------------------------------------------------------------------ close */

static const char *status_word(int status)
{
    switch (status) {
    case SPH2D_OK: return "completed";
    case SPH2D_ERR_UNSTABLE: return "unstable";
    case SPH2D_ERR_INTERRUPTED: return "interrupted";
    default: return "failed";
    }
}

int sph2d_output_close(sph2d_output *o, int status, const char *message, int64_t steps,
                       double wall_time_s, sph2d_error *err)
{
    errno = 0;
    if (o == NULL)
        return SPH2D_OK;
    sph2d_h5_quiet q;
    sph2d_h5_quiet_begin(&q);
    int rc = SPH2D_OK;
    if (sph2d_h5_write_attr_string(o->file, "status", status_word(status)) < 0 ||
        sph2d_h5_write_attr_string(o->file, "message", message ? message : "") < 0)
        rc = io_fail(o, err, "/status");
    hid_t g = H5Gopen2(o->file, "provenance", H5P_DEFAULT);
    if (g < 0 || sph2d_h5_write_attr_double(g, "wall_time_s", wall_time_s) < 0 ||
        sph2d_h5_write_attr_int64(g, "steps", steps) < 0) {
        if (rc == SPH2D_OK)
            rc = io_fail(o, err, "/provenance");
    }
    if (g >= 0)
        H5Gclose(g);
    /* the flush writes the samples taken since the last frame */
    if (H5Fflush(o->file, H5F_SCOPE_GLOBAL) < 0 && rc == SPH2D_OK)
        rc = io_fail(o, err, "(flush)");
    /* A run that fails before its first frame leaves a target that existed as it was
     * (release removes the new file), and one that did not exist with the failed run's
     * record (status, message), never replacing a file made since; a run that completes
     * without a frame still replaces it. */
    if (status == SPH2D_OK && rc == SPH2D_OK) {
        rc = commit(o, err);
    } else if (o->replacing && !o->rep.replaces && rc == SPH2D_OK) {
        sph2d_error ignored = {0};
        sph2d_replace_commit(&o->rep, 0, &ignored);
    }
    char *path = strdup(o->path);
    if (release(o) < 0 && rc == SPH2D_OK)
        rc = sph2d_error_set(err, SPH2D_ERR_IO, "%s: cannot close%s%s",
                             path ? path : "output file", errno ? ": " : " (disk full?)",
                             errno ? strerror(errno) : "");
    free(path);
    sph2d_h5_quiet_end(&q);
    return rc;
}
