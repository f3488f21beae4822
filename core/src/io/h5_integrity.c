/* What makes a damaged file detectable before it is parsed (docs/case-format.md, "Checksums"):
 * the superblock version, read from the bytes, and a walk refusing any dataset without its
 * Fletcher-32 checksum and any variable-length string. */
#include <stdint.h>
#include <stdio.h>
#include <string.h>

#include "h5io.h"

/* The superblock sits at byte 0, 512, 1024, 2048, ... (after a user block) and starts with
 * the 8-byte signature; its version is the next byte.  Versions 2 and 3 checksum it. */
int sph2d_h5_superblock_version(const char *path)
{
    static const unsigned char sig[8] = {0x89, 'H', 'D', 'F', '\r', '\n', 0x1a, '\n'};
    FILE *f = fopen(path, "rb");
    if (f == NULL)
        return -1;
    int version = -1;
    for (long off = 0; off <= (1L << 30) && version < 0; off = off ? 2 * off : 512) {
        unsigned char b[9];
        if (fseek(f, off, SEEK_SET) != 0 || fread(b, 1, sizeof b, f) != sizeof b)
            break;
        if (memcmp(b, sig, sizeof sig) == 0)
            version = b[8];
    }
    fclose(f);
    return version;
}

/* Whether a datatype holds variable-length data anywhere (read through the global heap,
 * which carries no checksum). */
static int has_variable(hid_t t)
{
    switch (H5Tget_class(t)) {
    case H5T_STRING: return H5Tis_variable_str(t) != 0;
    case H5T_VLEN: return 1;
    case H5T_ARRAY: {
        hid_t b = H5Tget_super(t);
        int v = b < 0 || has_variable(b);
        if (b >= 0)
            H5Tclose(b);
        return v;
    }
    case H5T_COMPOUND: {
        int nm = H5Tget_nmembers(t), v = nm < 0;
        for (int k = 0; k < nm && !v; k++) {
            hid_t m = H5Tget_member_type(t, (unsigned)k);
            v = m < 0 || has_variable(m);
            if (m >= 0)
                H5Tclose(m);
        }
        return v;
    }
    case H5T_NO_CLASS: return 1;
    default: return 0;
    }
}

typedef struct walk {
    int code;           /* SPH2D_H5_OK until something is refused */
    char *what;         /* the refused object or attribute */
    size_t size;
    const char *object; /* the object whose attributes are being checked */
} walk;

static herr_t attr_cb(hid_t loc, const char *name, const H5A_info_t *info, void *data)
{
    (void)info;
    walk *w = data;
    hid_t a = H5Aopen(loc, name, H5P_DEFAULT);
    hid_t t = a < 0 ? H5I_INVALID_HID : H5Aget_type(a);
    int code = t < 0 ? SPH2D_H5_FAIL : has_variable(t) ? SPH2D_H5_VARIABLE : SPH2D_H5_OK;
    if (t >= 0)
        H5Tclose(t);
    if (a >= 0)
        H5Aclose(a);
    if (code == SPH2D_H5_OK)
        return 0;
    w->code = code;
    snprintf(w->what, w->size, "attribute %s of %s", name, w->object);
    return 1;
}

static int check_dataset(hid_t loc, const char *name)
{
    hid_t d = H5Dopen2(loc, name, H5P_DEFAULT);
    if (d < 0)
        return SPH2D_H5_FAIL;
    hid_t pl = H5Dget_create_plist(d), t = H5Dget_type(d);
    int code = pl < 0 || t < 0 ? SPH2D_H5_FAIL : SPH2D_H5_OK;
    if (code == SPH2D_H5_OK && has_variable(t))
        code = SPH2D_H5_VARIABLE;
    if (code == SPH2D_H5_OK) {
        unsigned flags = 0, cfg = 0;
        size_t nelem = 0;
        /* absent filter: an error, silenced by the caller's quiet block */
        if (H5Pget_filter_by_id2(pl, H5Z_FILTER_FLETCHER32, &flags, &nelem, NULL, 0, NULL, &cfg) < 0)
            code = SPH2D_H5_UNCHECKED;
    }
    if (t >= 0)
        H5Tclose(t);
    if (pl >= 0)
        H5Pclose(pl);
    H5Dclose(d);
    return code;
}

static int visit_one(hid_t obj, const char *name, H5O_type_t type, walk *w)
{
    char path[1024];
    snprintf(path, sizeof path, "/%s", strcmp(name, ".") == 0 ? "" : name);
    if (type == H5O_TYPE_DATASET) {
        int code = check_dataset(obj, name);
        if (code != SPH2D_H5_OK) {
            w->code = code;
            snprintf(w->what, w->size, "dataset %s", path);
            return 1;
        }
    }
    w->object = path;
    hsize_t idx = 0;
    herr_t st = H5Aiterate_by_name(obj, name, H5_INDEX_NAME, H5_ITER_INC, &idx, attr_cb, w,
                                   H5P_DEFAULT);
    w->object = NULL;
    if (st < 0 && w->code == SPH2D_H5_OK) {
        w->code = SPH2D_H5_FAIL;
        snprintf(w->what, w->size, "the attributes of %s", path);
    }
    return w->code != SPH2D_H5_OK;
}

#if H5_VERSION_GE(1, 12, 0)
static herr_t obj_cb(hid_t obj, const char *name, const H5O_info2_t *info, void *data)
{
    return visit_one(obj, name, info->type, data);
}
#define VISIT(f, w) H5Ovisit3(f, H5_INDEX_NAME, H5_ITER_INC, obj_cb, w, H5O_INFO_BASIC)
#else
static herr_t obj_cb(hid_t obj, const char *name, const H5O_info_t *info, void *data)
{
    return visit_one(obj, name, info->type, data);
}
#define VISIT(f, w) H5Ovisit2(f, H5_INDEX_NAME, H5_ITER_INC, obj_cb, w, H5O_INFO_BASIC)
#endif

int sph2d_h5_check_stored(hid_t file, char *what, size_t size)
{
    walk w = {SPH2D_H5_OK, what, size, NULL};
    what[0] = '\0';
    herr_t st = VISIT(file, &w);
    if (st < 0 && w.code == SPH2D_H5_OK) {
        w.code = SPH2D_H5_FAIL;
        snprintf(what, size, "the file's objects");
    }
    return w.code;
}
