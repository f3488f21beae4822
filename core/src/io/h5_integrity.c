/* What makes a damaged file detectable before it is parsed (docs/case-format.md, "Checksums"):
 * the superblock version, read from the bytes, a walk of the links refusing whatever reads
 * another file, and a walk refusing any dataset without its Fletcher-32 checksum and any
 * variable-length string. */
#include <fcntl.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "h5io.h"

/* The superblock sits at byte 0, 512, 1024, 2048, ... (after a user block) and starts with
 * the 8-byte signature; its version is the next byte.  Versions 2 and 3 checksum it. */
int sph2d_h5_superblock_version(const char *path)
{
    static const unsigned char sig[8] = {0x89, 'H', 'D', 'F', '\r', '\n', 0x1a, '\n'};
    /* without blocking, and only a regular file: a FIFO would wait for a writer */
    int fd = open(path, O_RDONLY | O_NONBLOCK | O_CLOEXEC);
    struct stat st;
    if (fd >= 0 && (fstat(fd, &st) != 0 || !S_ISREG(st.st_mode))) {
        close(fd);
        fd = -1;
    }
    FILE *f = fd < 0 ? NULL : fdopen(fd, "rb");
    if (f == NULL) {
        if (fd >= 0)
            close(fd);
        return -1;
    }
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

/* ------------------------------------------------------------------ links */

/* HDF5 follows a soft or external link when an object is opened by a name that passes
 * through it, and opens an external link's file then (a FIFO there blocks the reader); a
 * virtual dataset or one with external storage reads other files when read.  None of these
 * is covered by the file's checksums, and sph2d's writers make none of them, nor a second
 * hard link to an object: so the whole file is walked link by link, none followed, before
 * anything is opened by name (H5Lvisit recurses through hard links to groups only). */

#if H5_VERSION_GE(1, 12, 0)
typedef H5L_info2_t link_info;
typedef H5O_info2_t obj_info;
#define LINK_VISIT(f, cb, w) H5Lvisit2(f, H5_INDEX_NAME, H5_ITER_INC, cb, w)
#define OBJ_INFO(loc, name, oi) H5Oget_info_by_name3(loc, name, oi, H5O_INFO_BASIC, H5P_DEFAULT)
#else
typedef H5L_info_t link_info;
typedef H5O_info_t obj_info;
#define LINK_VISIT(f, cb, w) H5Lvisit(f, H5_INDEX_NAME, H5_ITER_INC, cb, w)
#define OBJ_INFO(loc, name, oi) H5Oget_info_by_name2(loc, name, oi, H5O_INFO_BASIC, H5P_DEFAULT)
#endif

typedef struct lwalk {
    int code; /* SPH2D_H5_OK until something is refused */
    char *what;
    size_t size;
} lwalk;

/* A link that is not a hard one, described with its target (read from the link's value,
 * which does not traverse it). */
static int describe_link(hid_t g, const char *name, const link_info *info, lwalk *w)
{
    size_t vs = info->type == H5L_TYPE_HARD ? 0 : info->u.val_size;
    char *val = vs ? malloc(vs + 1) : NULL;
    int have = val != NULL && H5Lget_val(g, name, val, vs, H5P_DEFAULT) >= 0;
    if (have)
        val[vs] = '\0';
    const char *file = NULL, *obj = NULL;
    unsigned flags = 0;
    if (info->type == H5L_TYPE_SOFT)
        snprintf(w->what, w->size, "/%s is a soft link%s%s", name, have ? " to " : "",
                 have ? val : "");
    else if (info->type == H5L_TYPE_EXTERNAL && have &&
             H5Lunpack_elink_val(val, vs, &flags, &file, &obj) >= 0)
        snprintf(w->what, w->size, "/%s is an external link to %s in %s", name, obj, file);
    else if (info->type == H5L_TYPE_EXTERNAL)
        snprintf(w->what, w->size, "/%s is an external link", name);
    else
        snprintf(w->what, w->size, "/%s is a user-defined link (HDF5 link type %d)", name,
                 (int)info->type);
    free(val);
    return SPH2D_H5_FOREIGN;
}

/* A dataset's creation list says where its values are: a virtual dataset maps other
 * datasets (opening it does not read them; its extent or values would), external storage
 * keeps them in other files. */
static int dataset_in_file(hid_t g, const char *name, lwalk *w)
{
    hid_t d = H5Dopen2(g, name, H5P_DEFAULT);
    hid_t pl = d < 0 ? H5I_INVALID_HID : H5Dget_create_plist(d);
    H5D_layout_t layout = pl < 0 ? H5D_LAYOUT_ERROR : H5Pget_layout(pl);
    int next = pl < 0 ? -1 : H5Pget_external_count(pl);
    int code = layout == H5D_LAYOUT_ERROR || next < 0 ? SPH2D_H5_FAIL : SPH2D_H5_OK;
    char other[512] = "";
    if (layout == H5D_VIRTUAL) {
        code = SPH2D_H5_FOREIGN;
        size_t nmap = 0;
        if (H5Pget_virtual_count(pl, &nmap) >= 0 && nmap > 0 &&
            H5Pget_virtual_filename(pl, 0, other, sizeof other) < 0)
            other[0] = '\0';
        snprintf(w->what, w->size, "dataset /%s is a virtual dataset (its values are read from "
                 "%s%s)", name, other[0] ? other : "other files", nmap > 1 ? " and others" : "");
    } else if (next > 0) {
        code = SPH2D_H5_FOREIGN;
        off_t off;
        hsize_t bytes;
        if (H5Pget_external(pl, 0, sizeof other, other, &off, &bytes) < 0)
            other[0] = '\0';
        other[sizeof other - 1] = '\0';
        snprintf(w->what, w->size, "dataset /%s keeps its values in the external file%s %s%s", name,
                 next > 1 ? "s" : "", other[0] ? other : "(unnamed)", next > 1 ? " and others" : "");
    } else if (code == SPH2D_H5_FAIL)
        snprintf(w->what, w->size, "dataset /%s", name);
    if (pl >= 0)
        H5Pclose(pl);
    if (d >= 0)
        H5Dclose(d);
    return code;
}

static herr_t link_cb(hid_t g, const char *name, const link_info *info, void *data)
{
    lwalk *w = data;
    if (info->type != H5L_TYPE_HARD)
        w->code = describe_link(g, name, info, w);
    else {
        /* every link on the way here is a hard one: the visit stops at the first other */
        obj_info oi;
        if (OBJ_INFO(g, name, &oi) < 0) {
            w->code = SPH2D_H5_FAIL;
            snprintf(w->what, w->size, "/%s", name);
        } else if (oi.rc != 1) {
            w->code = SPH2D_H5_FOREIGN;
            snprintf(w->what, w->size, "/%s is one of the %u names (hard links) of one object",
                     name, oi.rc);
        } else if (oi.type == H5O_TYPE_DATASET)
            w->code = dataset_in_file(g, name, w);
    }
    return w->code == SPH2D_H5_OK ? 0 : 1;
}

int sph2d_h5_check_own(hid_t file, char *what, size_t size)
{
    lwalk w = {SPH2D_H5_OK, what, size};
    what[0] = '\0';
    herr_t st = LINK_VISIT(file, link_cb, &w);
    if (st < 0 && w.code == SPH2D_H5_OK) {
        w.code = SPH2D_H5_FAIL;
        snprintf(what, size, "the file's links");
    }
    return w.code;
}
