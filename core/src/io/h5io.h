/* Internal HDF5 helpers shared by the case reader/writer, the output writer and `info`. */
#ifndef SPH2D_H5IO_H
#define SPH2D_H5IO_H

#include <hdf5.h>

#include "sph2d/sph2d.h"

/* Results of the reading helpers: callers turn them into messages naming the field,
 * because only they know which file path and field the user should be told about. */
enum {
    SPH2D_H5_OK = 0,
    SPH2D_H5_MISSING = 1, /* no such link / attribute */
    SPH2D_H5_TYPE = 2,    /* wrong object kind or datatype class */
    SPH2D_H5_SHAPE = 3,   /* wrong number of values */
    SPH2D_H5_FAIL = 4,    /* HDF5 refused (damaged file) */
    SPH2D_H5_NOMEM = 5,
    SPH2D_H5_UNCHECKED = 6, /* a dataset stored without its Fletcher-32 checksum */
    SPH2D_H5_VARIABLE = 7,  /* variable-length data (strings), read through the global heap */
    SPH2D_H5_NUL = 8,       /* a string with a NUL inside its text (not only in its padding) */
    SPH2D_H5_FOREIGN = 9    /* a link other than a hard one, an object under two names, or a
                               dataset whose values are in other files */
};

/* HDF5 prints its error stack to stderr by default; the core reports its own messages,
 * so every entry point silences it and restores the caller's handler on return. */
typedef struct sph2d_h5_quiet {
    H5E_auto2_t func;
    void *data;
} sph2d_h5_quiet;
void sph2d_h5_quiet_begin(sph2d_h5_quiet *q);
void sph2d_h5_quiet_end(const sph2d_h5_quiet *q);

/* ---- reading (h5_read.c) */

/* The classes a field may have: a number (integer or float), an integer, a string. */
enum { WANT_NUMBER, WANT_INTEGER, WANT_STRING };

static inline int sph2d_h5_class_ok(int want, H5T_class_t cls)
{
    return want == WANT_NUMBER    ? (cls == H5T_FLOAT || cls == H5T_INTEGER)
           : want == WANT_INTEGER ? cls == H5T_INTEGER
                                  : cls == H5T_STRING;
}


/* Opens an existing file read-only: SPH2D_ERR_IO when it cannot be opened at all,
 * SPH2D_ERR_INPUT when it is not a regular file, not (or no longer) a readable HDF5 file, or
 * one that refers to other files or names an object twice (sph2d_h5_check_own, checked before
 * the file is returned, so before any object is opened by name).  `unlocked` skips HDF5's
 * file lock (where the library allows it) so that `info` can look at the output of a run
 * still writing it. */
int sph2d_h5_open_read(const char *path, int unlocked, hid_t *file, sph2d_error *err);
/* sph2d_h5_check_own's refusal as a message on `path` (SPH2D_ERR_INPUT), for a file opened
 * otherwise (an output reopened to continue it). */
int sph2d_h5_refuse_foreign(hid_t file, const char *path, sph2d_error *err);

/* What a link is. */
enum { SPH2D_H5_NONE = 0, SPH2D_H5_GROUP = 1, SPH2D_H5_DATASET = 2, SPH2D_H5_OTHER = 3 };
/* What `name` (one path component, no '/') is in loc: SPH2D_H5_NONE (absent or dangling),
 * _GROUP, _DATASET, _OTHER, or -1 when HDF5 fails. */
int sph2d_h5_link_type(hid_t loc, const char *name);

/* Names of the links of a group (or the attributes of an object), in name order.  The
 * array and strings are malloc'ed; free with sph2d_h5_names_free. */
int sph2d_h5_link_names(hid_t group, char ***names, size_t *n);
int sph2d_h5_attr_names(hid_t obj, char ***names, size_t *n);
void sph2d_h5_names_free(char **names, size_t n);

/* An attribute's datatype class and number of values. */
int sph2d_h5_attr_info(hid_t obj, const char *name, H5T_class_t *cls, hssize_t *npoints);
/* A scalar (one-value) attribute as a number: integer or float classes. */
int sph2d_h5_attr_double(hid_t obj, const char *name, double *v);
/* A scalar attribute of an integer class. */
int sph2d_h5_attr_int64(hid_t obj, const char *name, int64_t *v);
/* A scalar string attribute (fixed or variable length), malloc'ed: its text, without the
 * padding (the NUL and space bytes that end a fixed-length string).  SPH2D_H5_NUL (*v NULL)
 * when a NUL comes before the end of the text ("verlet\0junk"). */
int sph2d_h5_attr_string(hid_t obj, const char *name, char **v);
/* The same, the text as stored, NULs included: *len bytes (and a NUL after them). */
int sph2d_h5_attr_text(hid_t obj, const char *name, char **v, size_t *len);

/* Shape and datatype class of a dataset (SPH2D_H5_MISSING when absent, _TYPE when the
 * link is not a dataset).  A scalar dataspace has rank 0 and one point. */
typedef struct sph2d_h5_dset_info {
    int rank;
    hsize_t dims[H5S_MAX_RANK];
    hssize_t npoints;
    H5T_class_t cls;
} sph2d_h5_dset_info;
int sph2d_h5_dset_info_get(hid_t loc, const char *name, sph2d_h5_dset_info *info);
/* Reads a whole dataset converted to memtype into buf (which holds every value). */
int sph2d_h5_dset_read(hid_t loc, const char *name, hid_t memtype, void *buf);
/* Reads a whole string dataset of n values into out[n] (malloc'ed strings, their padding
 * removed).  With lens NULL, a string with a NUL inside its text makes it SPH2D_H5_NUL (out[]
 * all NULL); otherwise each text is as stored, NULs included, of lens[i] bytes. */
int sph2d_h5_dset_read_strings(hid_t loc, const char *name, size_t n, char **out, size_t *lens);
/* A printable name of a datatype class ("integer", "float", "string", ...). */
const char *sph2d_h5_class_name(H5T_class_t cls);

/* ---- integrity (h5_integrity.c) */

/* The HDF5 superblock version of the file at path, read from its bytes without HDF5 (so
 * that nothing of a damaged file is parsed): 2 and 3 carry a checksum; -1 when the file
 * cannot be read or has no HDF5 signature. */
int sph2d_h5_superblock_version(const char *path);
/* Walks every object of an open file: SPH2D_H5_OK when every dataset carries a Fletcher-32
 * checksum and no dataset or attribute holds variable-length data; else SPH2D_H5_UNCHECKED,
 * SPH2D_H5_VARIABLE or SPH2D_H5_FAIL with `what` naming the object ("dataset /particles/x",
 * "attribute title of /"). */
int sph2d_h5_check_stored(hid_t file, char *what, size_t size);
/* Walks every link of an open file without following any: SPH2D_H5_OK when each is a hard
 * link to an object no other link names, and no dataset keeps its values in other files
 * (external storage, a virtual dataset); else SPH2D_H5_FOREIGN with `what` saying which and
 * what it is ("/particles/x is an external link to /x in other.h5"), or SPH2D_H5_FAIL. */
int sph2d_h5_check_own(hid_t file, char *what, size_t size);

/* ---- writing (h5_write.c); 0 or -1 */

/* The two layouts of sph2d_h5_create (h5_write.c says why they differ). */
enum { SPH2D_H5_LAYOUT_CASE = 0, SPH2D_H5_LAYOUT_OUTPUT = 1 };
/* H5Fcreate (flags H5F_ACC_TRUNC or _EXCL) in the checksummed format of `layout`. */
hid_t sph2d_h5_create(const char *path, unsigned flags, int layout);
/* A file beside output `path`: its name with ".h5" replaced by h5_ext, or other_ext appended
 * to a name not ending in ".h5" (OUT.xdmf, OUT.restart.h5); malloc'ed, NULL: no memory. */
char *sph2d_sidecar_path(const char *path, const char *h5_ext, const char *other_ext);
/* A group, without the creation time a 1.8 or 1.10 object header would record. */
hid_t sph2d_h5_new_group(hid_t loc, const char *name);
/* A dataset creation list: chunks of `chunk` with the Fletcher-32 filter, no times. */
hid_t sph2d_h5_checked_dcpl(int rank, const hsize_t *chunk);

/* Creates or replaces a scalar attribute (strings: fixed-length UTF-8). */
int sph2d_h5_write_attr_string(hid_t obj, const char *name, const char *v);
int sph2d_h5_write_attr_double(hid_t obj, const char *name, double v);
int sph2d_h5_write_attr_int64(hid_t obj, const char *name, int64_t v);
/* One typed attribute per entry of a parameter set. */
int sph2d_h5_write_paramset(hid_t obj, const sph2d_paramset *ps);
/* Every core parameter as a typed attribute (string enums by name), and with with_units
 * a `units:<name>` string attribute each; -1 also for an enum index out of range. */
int sph2d_h5_write_core_params(hid_t g, const sph2d_params *p, int with_units);
/* A 1-D dataset of n values, one checksummed chunk, with `units` (and `description` when
 * non-NULL). */
int sph2d_h5_write_dset(hid_t loc, const char *name, hid_t filetype, hid_t memtype, size_t n,
                        const void *buf, const char *units, const char *description);
/* A 1-D dataset of n fixed-length UTF-8 strings, as wide as the longest (NULL entries
 * written as ""). */
int sph2d_h5_write_dset_strings(hid_t loc, const char *name, size_t n, char *const *v,
                                const char *description);

#endif
