/* Checkpoints (`sph2d run --resume`, docs/case-format.md "Restart file"): everything a step
 * reads, in storage order, so that a resumed run steps exactly as the run it continues.
 *
 * A step reads the particles' arrays (their storage order too: sums run in it), the bodies'
 * state, the time, the step count and the last time step, and the energy accumulators; the
 * grid, the kernel table, the plugins and the contact search are made again from the case.
 * The plugins' instances are made again from their parameters, so a plugin that keeps history
 * of its own across calls is not resumed bit for bit (no stock plugin does). */
#include <errno.h>
#include <inttypes.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "bodies.h"
#include "checkpoint.h"
#include "file_replace.h"
#include "h5io.h"
#include "sim.h"

#define CHECKPOINT_VERSION 1

/* Each double of sph2d_rbody a step carries over, in one row per body. */
#define BODY_DOUBLES(X)                                                                         \
    X(gx) X(gy) X(theta) X(vx) X(vy) X(omega) X(svx) X(svy) X(somega) X(fx) X(fy) X(torque)   \
        X(ax) X(ay) X(alpha) X(cfx) X(cfy) X(ctorque) X(cjx) X(cjy) X(cjt)
#define COUNT(f) +1
enum { N_BODY_DOUBLES = 0 BODY_DOUBLES(COUNT), N_BODY_COLS = N_BODY_DOUBLES + 1 };
#undef COUNT

char *sph2d_restart_path(const char *out_path)
{
    return sph2d_sidecar_path(out_path, ".restart.h5", ".restart");
}

/* FNV-1a, 64 bits, of a file's bytes: enough to tell that a case file changed. */
int sph2d_file_hash(const char *path, uint64_t *hash)
{
    FILE *f = fopen(path, "rb");
    if (f == NULL)
        return -1;
    uint64_t h = 1469598103934665603ULL;
    unsigned char buf[65536];
    size_t got;
    while ((got = fread(buf, 1, sizeof buf, f)) > 0)
        for (size_t k = 0; k < got; k++)
            h = (h ^ buf[k]) * 1099511628211ULL;
    int bad = ferror(f);
    fclose(f);
    *hash = h;
    return bad ? -1 : 0;
}

/* ------------------------------------------------------------------ write */

static int write_state(hid_t f, const sph2d_sim *s, const sph2d_checkpoint *ck)
{
    const sph2d_particles *pa = &s->pa;
    const size_t n = pa->n;
    char hash[24];
    snprintf(hash, sizeof hash, "%016" PRIx64, ck->case_hash);
    int bad = sph2d_h5_write_attr_int64(f, "checkpoint_version", CHECKPOINT_VERSION) < 0 ||
              sph2d_h5_write_attr_string(f, "case_file", ck->case_path) < 0 ||
              sph2d_h5_write_attr_string(f, "case_hash", hash) < 0 ||
              sph2d_h5_write_attr_int64(f, "frame", ck->frame) < 0 ||
              sph2d_h5_write_attr_int64(f, "rows", (int64_t)ck->rows) < 0 ||
              sph2d_h5_write_attr_double(f, "next_frame", ck->next_frame) < 0 ||
              sph2d_h5_write_attr_double(f, "next_sample", ck->next_sample) < 0 ||
              sph2d_h5_write_attr_double(f, "time", s->time) < 0 ||
              sph2d_h5_write_attr_double(f, "dt", s->dt) < 0 ||
              sph2d_h5_write_attr_int64(f, "step", s->step) < 0 ||
              sph2d_h5_write_attr_double(f, "e_visc", s->e_visc) < 0 ||
              sph2d_h5_write_attr_double(f, "e_contact", s->e_contact) < 0;
    hid_t g = bad ? H5I_INVALID_HID : sph2d_h5_new_group(f, "particles");
    bad |= g < 0;
#define PUT(fld)                                                                                \
    if (!bad && pa->fld != NULL)                                                                \
        bad = sph2d_h5_write_dset(g, #fld, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, n, pa->fld, NULL, NULL) < 0;
    SPH2D_PARTICLE_DOUBLES(PUT)
    SPH2D_PARTICLE_NORMALS(PUT)
#undef PUT
    if (!bad)
        bad = sph2d_h5_write_dset(g, "id", H5T_STD_I32LE, H5T_NATIVE_INT32, n, pa->id, NULL, NULL) < 0 ||
              sph2d_h5_write_dset(g, "body", H5T_STD_I32LE, H5T_NATIVE_INT32, n, pa->body, NULL, NULL) < 0 ||
              sph2d_h5_write_dset(g, "kind", H5T_STD_U8LE, H5T_NATIVE_UINT8, n, pa->kind, NULL, NULL) < 0;
    if (g >= 0)
        H5Gclose(g);
    size_t nb = s->n_bodies, ncell = nb * N_BODY_COLS;
    double *rows = calloc(ncell ? ncell : 1, sizeof *rows);
    if (rows == NULL)
        errno = ENOMEM;
    bad |= rows == NULL;
    for (size_t b = 0; !bad && b < nb; b++) {
        const sph2d_rbody *r = &s->bodies[b];
        double *row = rows + b * N_BODY_COLS;
        int c = 0;
#define ROW(fld) row[c++] = r->fld;
        BODY_DOUBLES(ROW)
#undef ROW
        row[c] = (double)r->n_contacts;
    }
    if (!bad)
        bad = sph2d_h5_write_dset(f, "bodies", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, ncell, rows, NULL,
                                  "per body: gx gy theta vx vy omega svx svy somega fx fy torque "
                                  "ax ay alpha cfx cfy ctorque cjx cjy cjt n_contacts") < 0;
    free(rows);
    return bad ? -1 : 0;
}

/* Beside the old one and renamed over it (file_replace.h): the restart file on disk is
 * always a whole one, the previous one until the new one is complete. */
int sph2d_checkpoint_save(const sph2d_sim *s, const char *path, const sph2d_checkpoint *ck,
                          sph2d_error *err)
{
    sph2d_replace rep;
    const char *keep[1] = {ck->case_path};
    int rc = sph2d_replace_begin(&rep, path, 1, keep, 1, err);
    if (rc != SPH2D_OK)
        return rc;
    sph2d_h5_quiet q;
    sph2d_h5_quiet_begin(&q);
    errno = 0;
    hid_t f = sph2d_h5_create(rep.tmp, H5F_ACC_TRUNC, SPH2D_H5_LAYOUT_CASE);
    if (f < 0) {
        rc = sph2d_error_set(err, SPH2D_ERR_IO, "%s: cannot create: %s", path, strerror(errno));
    } else {
        int bad = write_state(f, s, ck);
        int e = errno;
        bad |= H5Fclose(f) < 0;
        e = e ? e : errno;
        if (bad && e == ENOMEM)
            rc = sph2d_error_set(err, SPH2D_ERR_NOMEM, "%s: out of memory writing it", path);
        else if (bad)
            rc = sph2d_error_set(err, SPH2D_ERR_IO, "%s: cannot write%s%s", path, e ? ": " : "",
                                 e ? strerror(e) : " (disk full?)");
        else
            rc = sph2d_replace_commit(&rep, 1, err);
    }
    sph2d_replace_end(&rep);
    sph2d_h5_quiet_end(&q);
    return rc;
}

/* ------------------------------------------------------------------ read */

typedef struct ck_reader {
    const char *path;
    sph2d_error *err;
} ck_reader;

static int ck_bad(const ck_reader *r, const char *what)
{
    return sph2d_error_set(r->err, SPH2D_ERR_INPUT, "%s: %s (a damaged or foreign restart file)",
                           r->path, what);
}

static int open_checkpoint(const ck_reader *r, hid_t *f)
{
    *f = H5I_INVALID_HID;
    if (access(r->path, F_OK) != 0)
        return sph2d_error_set(r->err, SPH2D_ERR_INPUT,
                               "%s: no restart file: the run left no checkpoint to resume from "
                               "(killed before its first frame?); run it again from the start",
                               r->path);
    int v = sph2d_h5_superblock_version(r->path);
    if (v < 2)
        return ck_bad(r, "not a checksummed HDF5 file");
    int rc = sph2d_h5_open_read(r->path, 0, f, r->err);
    if (rc != SPH2D_OK)
        return rc;
    char what[1100];
    if (sph2d_h5_check_stored(*f, what, sizeof what) != SPH2D_H5_OK) {
        H5Fclose(*f);
        *f = H5I_INVALID_HID;
        return ck_bad(r, what);
    }
    return SPH2D_OK;
}

int sph2d_checkpoint_header(const char *path, sph2d_checkpoint *ck, sph2d_error *err)
{
    memset(ck, 0, sizeof *ck);
    ck_reader r = {path, err};
    sph2d_h5_quiet q;
    sph2d_h5_quiet_begin(&q);
    hid_t f;
    int rc = open_checkpoint(&r, &f);
    if (rc == SPH2D_OK) {
        int64_t version = 0, frame = -1, rows = -1;
        char *hash = NULL;
        if (sph2d_h5_attr_int64(f, "checkpoint_version", &version) != SPH2D_H5_OK ||
            version != CHECKPOINT_VERSION)
            rc = ck_bad(&r, "no checkpoint_version 1");
        else if (sph2d_h5_attr_string(f, "case_file", &ck->case_path) != SPH2D_H5_OK ||
                 sph2d_h5_attr_string(f, "case_hash", &hash) != SPH2D_H5_OK ||
                 sph2d_h5_attr_int64(f, "frame", &frame) != SPH2D_H5_OK ||
                 sph2d_h5_attr_int64(f, "rows", &rows) != SPH2D_H5_OK ||
                 sph2d_h5_attr_double(f, "next_frame", &ck->next_frame) != SPH2D_H5_OK ||
                 sph2d_h5_attr_double(f, "next_sample", &ck->next_sample) != SPH2D_H5_OK ||
                 frame < 0 || rows < 1)
            rc = ck_bad(&r, "its frame, rows or case cannot be read");
        else if (sscanf(hash, "%" SCNx64, &ck->case_hash) != 1)
            rc = ck_bad(&r, "case_hash is no number");
        ck->frame = frame;
        ck->rows = (uint64_t)rows;
        free(hash);
        H5Fclose(f);
    }
    if (rc != SPH2D_OK) {
        free(ck->case_path);
        ck->case_path = NULL;
    }
    sph2d_h5_quiet_end(&q);
    return rc;
}

void sph2d_checkpoint_clear(sph2d_checkpoint *ck)
{
    free(ck->case_path);
    memset(ck, 0, sizeof *ck);
}

/* Dataset `name` of n values of memtype into buf, after checking its length. */
static int read_array(const ck_reader *r, hid_t g, const char *name, hid_t memtype, size_t n,
                      void *buf)
{
    sph2d_h5_dset_info info;
    char what[128];
    if (sph2d_h5_dset_info_get(g, name, &info) != SPH2D_H5_OK || info.rank != 1 ||
        info.dims[0] != (hsize_t)n) {
        snprintf(what, sizeof what, "%s is missing or not of %zu values", name, n);
        return ck_bad(r, what);
    }
    if (n > 0 && sph2d_h5_dset_read(g, name, memtype, buf) != SPH2D_H5_OK) {
        snprintf(what, sizeof what, "%s cannot be read", name);
        return ck_bad(r, what);
    }
    return SPH2D_OK;
}

int sph2d_checkpoint_restore(sph2d_sim *s, const char *path, sph2d_error *err)
{
    ck_reader r = {path, err};
    sph2d_h5_quiet q;
    sph2d_h5_quiet_begin(&q);
    hid_t f;
    int rc = open_checkpoint(&r, &f);
    if (rc != SPH2D_OK) {
        sph2d_h5_quiet_end(&q);
        return rc;
    }
    sph2d_particles *pa = &s->pa;
    const size_t n = pa->n;
    hid_t g = H5Gopen2(f, "particles", H5P_DEFAULT);
    if (g < 0)
        rc = ck_bad(&r, "no /particles");
#define GET(fld)                                                                                \
    if (rc == SPH2D_OK)                                                                         \
        rc = read_array(&r, g, #fld, H5T_NATIVE_DOUBLE, n, pa->fld);
    SPH2D_PARTICLE_DOUBLES(GET)
#undef GET
    /* the normals: in the checkpoint exactly when the case has them */
#define GET_NORMAL(fld)                                                                         \
    if (rc == SPH2D_OK && (pa->fld != NULL) != (sph2d_h5_link_type(g, #fld) == SPH2D_H5_DATASET)) \
        rc = ck_bad(&r, "its wall normals do not match the case's");                           \
    if (rc == SPH2D_OK && pa->fld != NULL)                                                      \
        rc = read_array(&r, g, #fld, H5T_NATIVE_DOUBLE, n, pa->fld);
    SPH2D_PARTICLE_NORMALS(GET_NORMAL)
#undef GET_NORMAL
    if (rc == SPH2D_OK)
        rc = read_array(&r, g, "id", H5T_NATIVE_INT32, n, pa->id);
    if (rc == SPH2D_OK)
        rc = read_array(&r, g, "body", H5T_NATIVE_INT32, n, pa->body);
    if (rc == SPH2D_OK)
        rc = read_array(&r, g, "kind", H5T_NATIVE_UINT8, n, pa->kind);
    if (g >= 0)
        H5Gclose(g);
    /* the ids must be a permutation (the frames are written through them) */
    unsigned char *seen = rc == SPH2D_OK ? calloc(n ? n : 1, 1) : NULL;
    if (rc == SPH2D_OK && seen == NULL)
        rc = sph2d_error_set(err, SPH2D_ERR_NOMEM, "%s: out of memory", path);
    for (size_t k = 0; rc == SPH2D_OK && k < n; k++) {
        int32_t id = pa->id[k], b = pa->body[k];
        if (id < 0 || (size_t)id >= n || seen[id] || b < -1 || (b >= 0 && (size_t)b >= s->n_bodies) ||
            pa->kind[k] > SPH2D_BOUNDARY)
            rc = ck_bad(&r, "its particle ids, bodies or kinds are not those of the case");
        else
            seen[id] = 1;
    }
    free(seen);
    size_t nb = s->n_bodies, ncell = nb * N_BODY_COLS;
    double *rows = rc == SPH2D_OK ? calloc(ncell ? ncell : 1, sizeof *rows) : NULL;
    if (rc == SPH2D_OK && rows == NULL)
        rc = sph2d_error_set(err, SPH2D_ERR_NOMEM, "%s: out of memory", path);
    if (rc == SPH2D_OK)
        rc = read_array(&r, f, "bodies", H5T_NATIVE_DOUBLE, ncell, rows);
    for (size_t b = 0; rc == SPH2D_OK && b < nb; b++) {
        sph2d_rbody *rb = &s->bodies[b];
        const double *row = rows + b * N_BODY_COLS;
        int c = 0;
#define ROW(fld) rb->fld = row[c++];
        BODY_DOUBLES(ROW)
#undef ROW
        rb->n_contacts = (int)row[c];
    }
    free(rows);
    int64_t step = 0;
    if (rc == SPH2D_OK &&
        (sph2d_h5_attr_double(f, "time", &s->time) != SPH2D_H5_OK ||
         sph2d_h5_attr_double(f, "dt", &s->dt) != SPH2D_H5_OK ||
         sph2d_h5_attr_int64(f, "step", &step) != SPH2D_H5_OK ||
         sph2d_h5_attr_double(f, "e_visc", &s->e_visc) != SPH2D_H5_OK ||
         sph2d_h5_attr_double(f, "e_contact", &s->e_contact) != SPH2D_H5_OK || step < 0))
        rc = ck_bad(&r, "its time or step cannot be read");
    s->step = step;
    s->state_checked = 0; /* the first evaluation checks the restored state */
    s->grid_fresh = 0;
    H5Fclose(f);
    sph2d_h5_quiet_end(&q);
    return rc;
}
