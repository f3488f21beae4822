/* The HDF5 write helpers of h5io.h: checksummed files, datasets and fixed-length strings
 * (docs/case-format.md, "Checksums"). */
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "h5io.h"

/* Case files take the 1.10 format (superblock 3, checksummed object headers, single-chunk
 * and extensible-array chunk indices, all checksummed): they are written once and closed.
 * Output files take the 1.8 format (superblock 2, checksummed object headers): a 1.10 file
 * left open by a killed run is marked "open for write" and every reader then refuses it,
 * while a 1.8 one opens with every frame flushed before the kill. */
/* Both layouts' object headers would record creation times: without them the same case
 * gives the same bytes. */
hid_t sph2d_h5_create(const char *path, unsigned flags, int layout)
{
    hid_t fapl = H5Pcreate(H5P_FILE_ACCESS), fcpl = H5Pcreate(H5P_FILE_CREATE);
    H5F_libver_t v = layout == SPH2D_H5_LAYOUT_CASE ? H5F_LIBVER_V110 : H5F_LIBVER_V18;
    hid_t f = H5I_INVALID_HID;
    if (fapl >= 0 && fcpl >= 0 && H5Pset_libver_bounds(fapl, v, v) >= 0 &&
        H5Pset_obj_track_times(fcpl, 0) >= 0)
        f = H5Fcreate(path, flags, fcpl, fapl);
    if (fapl >= 0)
        H5Pclose(fapl);
    if (fcpl >= 0)
        H5Pclose(fcpl);
    return f;
}

char *sph2d_sidecar_path(const char *path, const char *h5_ext, const char *other_ext)
{
    size_t len = strlen(path), extra = strlen(h5_ext) > strlen(other_ext) ? strlen(h5_ext) : strlen(other_ext);
    char *p = malloc(len + extra + 1);
    if (p == NULL)
        return NULL;
    if (len > 3 && strcmp(path + len - 3, ".h5") == 0)
        snprintf(p, len + extra + 1, "%.*s%s", (int)(len - 3), path, h5_ext);
    else
        snprintf(p, len + extra + 1, "%s%s", path, other_ext);
    return p;
}

hid_t sph2d_h5_new_group(hid_t loc, const char *name)
{
    hid_t pl = H5Pcreate(H5P_GROUP_CREATE);
    hid_t g = H5I_INVALID_HID;
    if (pl >= 0 && H5Pset_obj_track_times(pl, 0) >= 0)
        g = H5Gcreate2(loc, name, H5P_DEFAULT, pl, H5P_DEFAULT);
    if (pl >= 0)
        H5Pclose(pl);
    return g;
}

hid_t sph2d_h5_checked_dcpl(int rank, const hsize_t *chunk)
{
    hid_t pl = H5Pcreate(H5P_DATASET_CREATE);
    if (pl < 0)
        return pl;
    if (H5Pset_chunk(pl, rank, chunk) < 0 || H5Pset_fletcher32(pl) < 0 ||
        H5Pset_obj_track_times(pl, 0) < 0) {
        H5Pclose(pl);
        return H5I_INVALID_HID;
    }
    return pl;
}

/* Fixed-length UTF-8 of len bytes (at least 1), null-padded: no global heap to read
 * through, unlike variable-length strings, and the bytes sit in checksummed storage. */
static hid_t fstr_type(size_t len)
{
    hid_t t = H5Tcopy(H5T_C_S1);
    if (t < 0)
        return t;
    if (H5Tset_size(t, len ? len : 1) < 0 || H5Tset_strpad(t, H5T_STR_NULLPAD) < 0 ||
        H5Tset_cset(t, H5T_CSET_UTF8) < 0) {
        H5Tclose(t);
        return H5I_INVALID_HID;
    }
    return t;
}

/* Creates scalar attribute `name` (replacing an existing one) and writes *buf. */
static int write_attr(hid_t obj, const char *name, hid_t filetype, hid_t memtype, const void *buf)
{
    htri_t ex = H5Aexists(obj, name);
    if (ex < 0 || (ex > 0 && H5Adelete(obj, name) < 0))
        return -1;
    hid_t s = H5Screate(H5S_SCALAR);
    if (s < 0)
        return -1;
    hid_t a = H5Acreate2(obj, name, filetype, s, H5P_DEFAULT, H5P_DEFAULT);
    H5Sclose(s);
    if (a < 0)
        return -1;
    herr_t st = H5Awrite(a, memtype, buf);
    if (H5Aclose(a) < 0)
        st = -1;
    return st < 0 ? -1 : 0;
}

int sph2d_h5_write_attr_string(hid_t obj, const char *name, const char *v)
{
    const char *s = v ? v : "";
    hid_t t = fstr_type(strlen(s)); /* "" is written as its one terminating byte */
    if (t < 0)
        return -1;
    int rc = write_attr(obj, name, t, t, s);
    H5Tclose(t);
    return rc;
}

int sph2d_h5_write_attr_double(hid_t obj, const char *name, double v)
{
    return write_attr(obj, name, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, &v);
}

int sph2d_h5_write_attr_int64(hid_t obj, const char *name, int64_t v)
{
    return write_attr(obj, name, H5T_STD_I64LE, H5T_NATIVE_INT64, &v);
}

int sph2d_h5_write_paramset(hid_t obj, const sph2d_paramset *ps)
{
    for (size_t k = 0; k < sph2d_paramset_count(ps); k++) {
        const char *nm = sph2d_paramset_name(ps, k);
        int rc;
        switch (sph2d_paramset_type(ps, k)) {
        case SPH2D_PARAM_INT: rc = sph2d_h5_write_attr_int64(obj, nm, sph2d_paramset_get_int(ps, k)); break;
        case SPH2D_PARAM_STRING:
            rc = sph2d_h5_write_attr_string(obj, nm, sph2d_paramset_get_string(ps, k));
            break;
        default: rc = sph2d_h5_write_attr_double(obj, nm, sph2d_paramset_get_double(ps, k)); break;
        }
        if (rc != 0)
            return -1;
    }
    return 0;
}

/* One chunk holding the whole dataset, with its Fletcher-32 checksum; an empty dataset
 * gets an unlimited extent, since a chunk must have at least one element. */
int sph2d_h5_write_dset(hid_t loc, const char *name, hid_t filetype, hid_t memtype, size_t n,
                        const void *buf, const char *units, const char *description)
{
    hsize_t dims[1] = {(hsize_t)n}, maxd[1] = {n ? (hsize_t)n : H5S_UNLIMITED};
    hsize_t chunk[1] = {n ? (hsize_t)n : 1};
    hid_t s = H5Screate_simple(1, dims, maxd);
    hid_t pl = sph2d_h5_checked_dcpl(1, chunk);
    hid_t d = H5I_INVALID_HID;
    if (s >= 0 && pl >= 0)
        d = H5Dcreate2(loc, name, filetype, s, H5P_DEFAULT, pl, H5P_DEFAULT);
    if (s >= 0)
        H5Sclose(s);
    if (pl >= 0)
        H5Pclose(pl);
    if (d < 0)
        return -1;
    int rc = 0;
    if (n > 0 && (buf == NULL || H5Dwrite(d, memtype, H5S_ALL, H5S_ALL, H5P_DEFAULT, buf) < 0))
        rc = -1;
    if (rc == 0 && units != NULL && sph2d_h5_write_attr_string(d, "units", units) < 0)
        rc = -1;
    if (rc == 0 && description != NULL && sph2d_h5_write_attr_string(d, "description", description) < 0)
        rc = -1;
    if (H5Dclose(d) < 0)
        rc = -1;
    return rc;
}

int sph2d_h5_write_dset_strings(hid_t loc, const char *name, size_t n, char *const *v,
                                const char *description)
{
    size_t width = 1;
    for (size_t i = 0; i < n; i++)
        if (v && v[i] && strlen(v[i]) > width)
            width = strlen(v[i]);
    hid_t t = fstr_type(width);
    if (t < 0)
        return -1;
    char *buf = (n == 0 || width <= SIZE_MAX / n) ? calloc(n ? n : 1, width) : NULL;
    int rc = -1;
    if (buf == NULL)
        errno = ENOMEM; /* the caller's message says "out of memory", not "cannot write" */
    if (buf != NULL) {
        for (size_t i = 0; i < n; i++)
            if (v && v[i])
                memcpy(buf + i * width, v[i], strlen(v[i]));
        rc = sph2d_h5_write_dset(loc, name, t, t, n, buf, "", description);
    }
    free(buf);
    H5Tclose(t);
    return rc;
}
