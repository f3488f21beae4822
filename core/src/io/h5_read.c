/* The HDF5 read helpers of h5io.h: attributes, datasets and names, with status codes, never messages. */
#include <errno.h>
#include <fcntl.h>
#include <inttypes.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "h5io.h"

void sph2d_h5_quiet_begin(sph2d_h5_quiet *q)
{
    q->func = NULL;
    q->data = NULL;
    if (H5Eget_auto2(H5E_DEFAULT, &q->func, &q->data) < 0) {
        q->func = NULL;
        q->data = NULL;
    }
    H5Eset_auto2(H5E_DEFAULT, NULL, NULL);
}

void sph2d_h5_quiet_end(const sph2d_h5_quiet *q)
{
    H5Eset_auto2(H5E_DEFAULT, q->func, q->data);
}

/* What path is when it is not a regular file, or NULL; errno when it cannot be opened.
 * Opened without blocking: a FIFO's open would wait for a writer. */
static const char *not_regular(const char *path, int *error)
{
    *error = 0;
    int fd = open(path, O_RDONLY | O_NONBLOCK | O_CLOEXEC);
    struct stat st;
    if (fd < 0 || fstat(fd, &st) != 0) {
        *error = errno ? errno : EIO;
        if (fd >= 0)
            close(fd);
        return NULL;
    }
    close(fd);
    return S_ISREG(st.st_mode) ? NULL
           : S_ISDIR(st.st_mode) ? "a directory"
           : S_ISFIFO(st.st_mode) ? "a FIFO"
           : S_ISCHR(st.st_mode) || S_ISBLK(st.st_mode) ? "a device"
           : S_ISSOCK(st.st_mode) ? "a socket"
                                  : "not a regular file";
}

int sph2d_h5_open_read(const char *path, int unlocked, hid_t *file, sph2d_error *err)
{
    *file = H5I_INVALID_HID;
    /* opened first: HDF5's own failure would not tell a missing file from a damaged one */
    int error;
    const char *kind = not_regular(path, &error);
    if (error != 0)
        return sph2d_error_set(err, SPH2D_ERR_IO, "%s: cannot open: %s", path, strerror(error));
    if (kind != NULL)
        return sph2d_error_set(err, SPH2D_ERR_INPUT, "%s: is %s, not an HDF5 file", path, kind);
    if (H5Fis_hdf5(path) <= 0)
        return sph2d_error_set(err, SPH2D_ERR_INPUT, "%s: not an HDF5 file", path);
    hid_t fapl = H5Pcreate(H5P_FILE_ACCESS);
    if (fapl < 0)
        return sph2d_error_set(err, SPH2D_ERR_IO, "%s: cannot open (HDF5 refused)", path);
#if H5_VERSION_GE(1, 10, 7)
    if (unlocked)
        H5Pset_file_locking(fapl, 0, 1);
#else
    (void)unlocked;
#endif
    hid_t fid = H5Fopen(path, H5F_ACC_RDONLY, fapl);
    H5Pclose(fapl);
    if (fid < 0)
        return sph2d_error_set(err, SPH2D_ERR_INPUT,
                               "%s: cannot be read as HDF5 (truncated or damaged file?)", path);
    int rc = sph2d_h5_refuse_foreign(fid, path, err);
    if (rc != SPH2D_OK) {
        H5Fclose(fid);
        return rc;
    }
    *file = fid;
    return SPH2D_OK;
}

int sph2d_h5_refuse_foreign(hid_t file, const char *path, sph2d_error *err)
{
    char what[1200];
    int code = sph2d_h5_check_own(file, what, sizeof what);
    if (code == SPH2D_H5_OK)
        return SPH2D_OK;
    if (code != SPH2D_H5_FOREIGN)
        return sph2d_error_set(err, SPH2D_ERR_INPUT, "%s: %s cannot be read (damaged file?)", path,
                               what);
    return sph2d_error_set(err, SPH2D_ERR_INPUT,
                           "%s: %s: sph2d reads only objects stored in the file itself, each "
                           "under one name (the file's checksums cover its own bytes, not another "
                           "file's, which may change or be a FIFO that never ends; sph2d's writers "
                           "make no links to other objects or files)",
                           path, what);
}

int sph2d_h5_link_type(hid_t loc, const char *name)
{
    htri_t ex = H5Lexists(loc, name, H5P_DEFAULT);
    if (ex < 0)
        return -1;
    if (ex == 0)
        return SPH2D_H5_NONE;
    ex = H5Oexists_by_name(loc, name, H5P_DEFAULT); /* a dangling soft link is no object */
    if (ex <= 0)
        return ex == 0 ? SPH2D_H5_NONE : -1;
    hid_t o = H5Oopen(loc, name, H5P_DEFAULT);
    if (o < 0)
        return -1;
    H5I_type_t t = H5Iget_type(o);
    H5Oclose(o);
    return t == H5I_GROUP ? SPH2D_H5_GROUP : t == H5I_DATASET ? SPH2D_H5_DATASET : SPH2D_H5_OTHER;
}

void sph2d_h5_names_free(char **names, size_t n)
{
    if (names == NULL)
        return;
    for (size_t k = 0; k < n; k++)
        free(names[k]);
    free(names);
}

int sph2d_h5_link_names(hid_t group, char ***names, size_t *n)
{
    *names = NULL;
    *n = 0;
    H5G_info_t gi;
    if (H5Gget_info(group, &gi) < 0)
        return SPH2D_H5_FAIL;
    char **v = calloc(gi.nlinks ? (size_t)gi.nlinks : 1, sizeof *v);
    if (v == NULL)
        return SPH2D_H5_NOMEM;
    for (hsize_t k = 0; k < gi.nlinks; k++) {
        ssize_t len = H5Lget_name_by_idx(group, ".", H5_INDEX_NAME, H5_ITER_INC, k, NULL, 0,
                                         H5P_DEFAULT);
        if (len < 0 || (v[k] = malloc((size_t)len + 1)) == NULL ||
            H5Lget_name_by_idx(group, ".", H5_INDEX_NAME, H5_ITER_INC, k, v[k], (size_t)len + 1,
                               H5P_DEFAULT) < 0) {
            sph2d_h5_names_free(v, (size_t)gi.nlinks);
            return len < 0 ? SPH2D_H5_FAIL : SPH2D_H5_NOMEM;
        }
    }
    *names = v;
    *n = (size_t)gi.nlinks;
    return SPH2D_H5_OK;
}

typedef struct namelist {
    char **v;
    size_t n, cap;
    int nomem;
} namelist;

static herr_t attr_name_cb(hid_t loc, const char *name, const H5A_info_t *info, void *data)
{
    (void)loc;
    (void)info;
    namelist *nl = data;
    if (nl->n == nl->cap) {
        size_t cap = nl->cap ? 2 * nl->cap : 16;
        char **nv = realloc(nl->v, cap * sizeof *nv);
        if (nv == NULL) {
            nl->nomem = 1;
            return -1;
        }
        nl->v = nv;
        nl->cap = cap;
    }
    if ((nl->v[nl->n] = strdup(name)) == NULL) {
        nl->nomem = 1;
        return -1;
    }
    nl->n++;
    return 0;
}

int sph2d_h5_attr_names(hid_t obj, char ***names, size_t *n)
{
    namelist nl = {NULL, 0, 0, 0};
    hsize_t idx = 0;
    herr_t st = H5Aiterate2(obj, H5_INDEX_NAME, H5_ITER_INC, &idx, attr_name_cb, &nl);
    if (st < 0) {
        sph2d_h5_names_free(nl.v, nl.n);
        *names = NULL;
        *n = 0;
        return nl.nomem ? SPH2D_H5_NOMEM : SPH2D_H5_FAIL;
    }
    *names = nl.v;
    *n = nl.n;
    return SPH2D_H5_OK;
}

const char *sph2d_h5_class_name(H5T_class_t cls)
{
    switch (cls) {
    case H5T_INTEGER: return "integer";
    case H5T_FLOAT: return "float";
    case H5T_STRING: return "string";
    case H5T_TIME: return "time";
    case H5T_BITFIELD: return "bitfield";
    case H5T_OPAQUE: return "opaque";
    case H5T_COMPOUND: return "compound";
    case H5T_REFERENCE: return "reference";
    case H5T_ENUM: return "enum (boolean?)";
    case H5T_VLEN: return "variable-length sequence";
    case H5T_ARRAY: return "array";
    default: return "unknown";
    }
}

/* Opens attribute `name`, reporting its class and number of values. */
static int attr_open(hid_t obj, const char *name, hid_t *aid, H5T_class_t *cls, hssize_t *np)
{
    *aid = H5I_INVALID_HID;
    htri_t ex = H5Aexists(obj, name);
    if (ex <= 0)
        return ex == 0 ? SPH2D_H5_MISSING : SPH2D_H5_FAIL;
    hid_t a = H5Aopen(obj, name, H5P_DEFAULT);
    if (a < 0)
        return SPH2D_H5_FAIL;
    hid_t t = H5Aget_type(a);
    hid_t s = H5Aget_space(a);
    H5T_class_t c = t < 0 ? H5T_NO_CLASS : H5Tget_class(t);
    hssize_t n = s < 0 ? -1 : H5Sget_simple_extent_npoints(s);
    if (t >= 0)
        H5Tclose(t);
    if (s >= 0)
        H5Sclose(s);
    if (c == H5T_NO_CLASS || n < 0) {
        H5Aclose(a);
        return SPH2D_H5_FAIL;
    }
    *aid = a;
    *cls = c;
    *np = n;
    return SPH2D_H5_OK;
}

int sph2d_h5_attr_info(hid_t obj, const char *name, H5T_class_t *cls, hssize_t *npoints)
{
    hid_t a;
    int rc = attr_open(obj, name, &a, cls, npoints);
    if (rc == SPH2D_H5_OK)
        H5Aclose(a);
    return rc;
}

/* Opens attribute `name` when it is a single value of a class `want` accepts: SPH2D_H5_TYPE
 * for another class, then _SHAPE for another number of values (*aid is then closed). */
static int attr_open_scalar(hid_t obj, const char *name, int want, hid_t *aid)
{
    H5T_class_t c;
    hssize_t n;
    int rc = attr_open(obj, name, aid, &c, &n);
    if (rc != SPH2D_H5_OK)
        return rc;
    rc = !sph2d_h5_class_ok(want, c) ? SPH2D_H5_TYPE : n != 1 ? SPH2D_H5_SHAPE : SPH2D_H5_OK;
    if (rc != SPH2D_H5_OK) {
        H5Aclose(*aid);
        *aid = H5I_INVALID_HID;
    }
    return rc;
}

/* A scalar numeric attribute of a class `want` accepts, converted to memtype. */
static int attr_read_scalar(hid_t obj, const char *name, int want, hid_t memtype, void *v)
{
    hid_t a;
    int rc = attr_open_scalar(obj, name, want, &a);
    if (rc != SPH2D_H5_OK)
        return rc;
    if (H5Aread(a, memtype, v) < 0)
        rc = SPH2D_H5_FAIL;
    H5Aclose(a);
    return rc;
}

int sph2d_h5_attr_double(hid_t obj, const char *name, double *v)
{
    return attr_read_scalar(obj, name, WANT_NUMBER, H5T_NATIVE_DOUBLE, v);
}

int sph2d_h5_attr_int64(hid_t obj, const char *name, int64_t *v)
{
    return attr_read_scalar(obj, name, WANT_INTEGER, H5T_NATIVE_INT64, v);
}

/* The memory type a string is read with: for a fixed-length string the file's own type, so
 * that HDF5 copies the bytes as stored (a conversion to another padding would stop at the
 * first NUL and hide what follows it); a variable-length one as a C string of the file's
 * character set (HDF5 does not convert between ASCII and UTF-8). */
static hid_t str_memtype(hid_t ft, int *vlen, size_t *size)
{
    htri_t v = H5Tis_variable_str(ft);
    size_t sz = H5Tget_size(ft);
    H5T_cset_t cs = H5Tget_cset(ft);
    if (v < 0 || cs < 0 || (v == 0 && sz == 0))
        return H5I_INVALID_HID;
    *vlen = v > 0;
    *size = sz;
    if (!v)
        return H5Tcopy(ft);
    hid_t mt = H5Tcopy(H5T_C_S1);
    if (mt >= 0 && (H5Tset_size(mt, H5T_VARIABLE) < 0 || H5Tset_cset(mt, cs) < 0)) {
        H5Tclose(mt);
        return H5I_INVALID_HID;
    }
    return mt;
}

/* A fixed-length string element of `sz` bytes as a C string: its text is what comes before
 * the padding, the NUL and space bytes that end it.  *len is the text's length, NULs inside
 * it included (then *len > strlen).  NULL: no memory. */
static char *fixed_text(const char *p, size_t sz, size_t *len)
{
    size_t n = sz;
    while (n > 0 && (p[n - 1] == '\0' || p[n - 1] == ' '))
        n--;
    char *t = malloc(n + 1);
    if (t != NULL) {
        memcpy(t, p, n);
        t[n] = '\0';
    }
    *len = n;
    return t;
}

int sph2d_h5_attr_text(hid_t obj, const char *name, char **v, size_t *len)
{
    *v = NULL;
    *len = 0;
    hid_t a;
    int rc = attr_open_scalar(obj, name, WANT_STRING, &a);
    if (rc != SPH2D_H5_OK)
        return rc;
    hid_t ft = H5Aget_type(a);
    int vlen = 0;
    size_t sz = 0;
    hid_t mt = ft < 0 ? H5I_INVALID_HID : str_memtype(ft, &vlen, &sz);
    rc = SPH2D_H5_FAIL;
    if (mt >= 0) {
        if (vlen) {
            char *s = NULL;
            if (H5Aread(a, mt, &s) >= 0) {
                *v = strdup(s ? s : "");
                *len = *v ? strlen(*v) : 0;
                rc = *v ? SPH2D_H5_OK : SPH2D_H5_NOMEM;
                if (s)
                    H5free_memory(s);
            }
        } else {
            char *buf = calloc(sz + 1, 1);
            if (buf == NULL)
                rc = SPH2D_H5_NOMEM;
            else if (H5Aread(a, mt, buf) >= 0) {
                *v = fixed_text(buf, sz, len);
                rc = *v ? SPH2D_H5_OK : SPH2D_H5_NOMEM;
            }
            free(buf);
        }
        H5Tclose(mt);
    }
    if (ft >= 0)
        H5Tclose(ft);
    H5Aclose(a);
    return rc;
}

int sph2d_h5_attr_string(hid_t obj, const char *name, char **v)
{
    size_t len;
    int rc = sph2d_h5_attr_text(obj, name, v, &len);
    if (rc == SPH2D_H5_OK && strlen(*v) != len) {
        free(*v);
        *v = NULL;
        rc = SPH2D_H5_NUL;
    }
    return rc;
}

int sph2d_h5_dset_info_get(hid_t loc, const char *name, sph2d_h5_dset_info *info)
{
    memset(info, 0, sizeof *info);
    int lt = sph2d_h5_link_type(loc, name);
    if (lt < 0)
        return SPH2D_H5_FAIL;
    if (lt == SPH2D_H5_NONE)
        return SPH2D_H5_MISSING;
    if (lt != SPH2D_H5_DATASET)
        return SPH2D_H5_TYPE;
    hid_t d = H5Dopen2(loc, name, H5P_DEFAULT);
    if (d < 0)
        return SPH2D_H5_FAIL;
    int rc = SPH2D_H5_FAIL;
    hid_t s = H5Dget_space(d);
    hid_t t = H5Dget_type(d);
    if (s >= 0 && t >= 0) {
        int rank = H5Sget_simple_extent_ndims(s);
        hssize_t np = H5Sget_simple_extent_npoints(s);
        H5T_class_t c = H5Tget_class(t);
        if (rank >= 0 && rank <= H5S_MAX_RANK && np >= 0 && c != H5T_NO_CLASS &&
            H5Sget_simple_extent_dims(s, info->dims, NULL) >= 0) {
            info->rank = rank;
            info->npoints = np;
            info->cls = c;
            rc = SPH2D_H5_OK;
        }
    }
    if (s >= 0)
        H5Sclose(s);
    if (t >= 0)
        H5Tclose(t);
    H5Dclose(d);
    return rc;
}

int sph2d_h5_dset_read(hid_t loc, const char *name, hid_t memtype, void *buf)
{
    hid_t d = H5Dopen2(loc, name, H5P_DEFAULT);
    if (d < 0)
        return SPH2D_H5_FAIL;
    herr_t st = H5Dread(d, memtype, H5S_ALL, H5S_ALL, H5P_DEFAULT, buf);
    H5Dclose(d);
    return st < 0 ? SPH2D_H5_FAIL : SPH2D_H5_OK;
}

int sph2d_h5_dset_read_strings(hid_t loc, const char *name, size_t n, char **out, size_t *lens)
{
    for (size_t i = 0; i < n; i++)
        out[i] = NULL;
    hid_t d = H5Dopen2(loc, name, H5P_DEFAULT);
    if (d < 0)
        return SPH2D_H5_FAIL;
    hid_t ft = H5Dget_type(d);
    int rc = SPH2D_H5_FAIL;
    int vlen = 0;
    size_t sz = 0;
    hid_t mt = H5I_INVALID_HID;
    if (ft >= 0 && H5Tget_class(ft) != H5T_STRING)
        rc = SPH2D_H5_TYPE;
    else if (ft >= 0 && (mt = str_memtype(ft, &vlen, &sz)) >= 0) {
        if (vlen) {
            char **tmp = calloc(n ? n : 1, sizeof *tmp);
            if (tmp == NULL)
                rc = SPH2D_H5_NOMEM;
            else if (H5Dread(d, mt, H5S_ALL, H5S_ALL, H5P_DEFAULT, tmp) >= 0) {
                rc = SPH2D_H5_OK;
                for (size_t i = 0; i < n; i++) {
                    if ((out[i] = strdup(tmp[i] ? tmp[i] : "")) == NULL)
                        rc = SPH2D_H5_NOMEM;
                    if (lens)
                        lens[i] = out[i] ? strlen(out[i]) : 0;
                    if (tmp[i])
                        H5free_memory(tmp[i]);
                }
            }
            free(tmp);
        } else {
            char *buf = (n && sz <= SIZE_MAX / n) ? calloc(n, sz) : NULL;
            if (buf == NULL)
                rc = SPH2D_H5_NOMEM;
            else if (H5Dread(d, mt, H5S_ALL, H5S_ALL, H5P_DEFAULT, buf) >= 0) {
                rc = SPH2D_H5_OK;
                for (size_t i = 0; i < n && rc == SPH2D_H5_OK; i++) {
                    size_t len;
                    if ((out[i] = fixed_text(buf + i * sz, sz, &len)) == NULL)
                        rc = SPH2D_H5_NOMEM;
                    else if (lens)
                        lens[i] = len;
                    else if (strlen(out[i]) != len)
                        rc = SPH2D_H5_NUL;
                }
            }
            free(buf);
        }
    }
    if (mt >= 0)
        H5Tclose(mt);
    if (ft >= 0)
        H5Tclose(ft);
    H5Dclose(d);
    if (rc != SPH2D_H5_OK)
        for (size_t i = 0; i < n; i++) {
            free(out[i]);
            out[i] = NULL;
        }
    return rc;
}
