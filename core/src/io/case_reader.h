/* The case reader's helpers, shared by its modules (case_read.c, case_read_bodies.c): every
 * failure becomes one message naming the file and the field.  Internal, not exported. */
#ifndef SPH2D_CASE_READER_H
#define SPH2D_CASE_READER_H

#include "h5io.h"

#ifndef SPH2D_HIDDEN
#define SPH2D_HIDDEN __attribute__((visibility("hidden")))
#endif

typedef struct rd {
    const char *path; /* prefixes every message */
    sph2d_error *err;
    int legacy;       /* sph2d_case_convert: format 1 and files without checksums are read */
} rd;

/* SPH2D_ERR_INPUT with "path: message". */
SPH2D_HIDDEN int rd_bad(const rd *r, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
/* Why a NUL inside a string is refused (messages end with it), and the size of a quoted value
 * in a message (sph2d_quote: longer ones are shown elided in their middle, with their length). */
#define RD_NUL_WHY "a string's text ends at its padding (NULs or spaces), so nothing but padding may follow a NUL"
#define RD_QUOTE 512
/* SPH2D_ERR_NOMEM naming what was being read. */
SPH2D_HIDDEN int rd_nomem(const rd *r, const char *what);
/* The message for an h5io helper's failure code on `what` ("/parameters/h"); `expect` says
 * what the field should be ("a number"). */
SPH2D_HIDDEN int rd_h5bad(const rd *r, int code, const char *kind, const char *what, const char *expect);
/* String attribute `name` of g (the field `what`, "/plugins/eos/id") into *v, malloc'ed; NULL
 * when absent and not `required`.  Refused with a message: absent or "" when required (a
 * required string is non-empty; `expect` says what it is), a NUL inside its text, and what
 * rd_h5bad refuses. */
SPH2D_HIDDEN int rd_attr_string(const rd *r, hid_t g, const char *what, const char *name, int required,
                                const char *expect, char **v);
/* 1 when name is in the NULL-terminated list. */
SPH2D_HIDDEN int rd_in_list(const char *name, const char *const *list);
/* The list joined with ", " into buf (truncated to size). */
SPH2D_HIDDEN void rd_join(char *buf, size_t size, const char *const *list);

/* sph2d_h5_link_names or sph2d_h5_attr_names. */
typedef int (*name_list_fn)(hid_t obj, char ***names, size_t *n);
/* The names `list` gives for group gpath (released with sph2d_h5_names_free). */
SPH2D_HIDDEN int rd_group_names(const rd *r, hid_t g, const char *gpath, name_list_fn list,
                                const char *expect, char ***names, size_t *n);
/* Refuses any name `list` gives for group gpath (a link or an attribute: `what`) that is not
 * in `known`. */
SPH2D_HIDDEN int rd_refuse_unknown(const rd *r, hid_t g, const char *gpath, const char *const *known,
                                   name_list_fn list, const char *what);
/* Opens child group `name` of loc (path gpath); *g stays invalid when absent and optional. */
SPH2D_HIDDEN int rd_open_group(const rd *r, hid_t loc, const char *name, const char *gpath, int required,
                               hid_t *g);
/* Checks dataset gpath/name: present (unless optional: then *present = 0), 1-D, of the
 * class `want` (WANT_*), and of length ref_n when ref (the dataset that set the length) is
 * non-NULL; *n receives its length. */
SPH2D_HIDDEN int rd_vec_info(const rd *r, hid_t g, const char *gpath, const char *name, int required,
                             int want, const char *ref, size_t ref_n, size_t *n, int *present);
/* Reads the checked numeric dataset gpath/name of n values into a new array (*out). */
SPH2D_HIDDEN int rd_vec_read_f64(const rd *r, hid_t g, const char *gpath, const char *name, size_t n,
                                 double **out);
/* Reads the checked string dataset gpath/name of n names into a new array (*out): each
 * non-empty, without a NUL inside (on a refusal the strings are freed, the array is not). */
SPH2D_HIDDEN int rd_vec_read_strings(const rd *r, hid_t g, const char *gpath, const char *name,
                                     size_t n, char ***out);
/* Reads the checked integer dataset gpath/name of n values, each -1 (fixed) or the index of a
 * group of `group` (range-checked, not yet against the count), into out[n]. */
SPH2D_HIDDEN int rd_vec_read_index(const rd *r, hid_t g, const char *gpath, const char *name, size_t n,
                                   const char *group, int32_t *out);
/* The index a group's name stands for, or -1 unless it is a plain decimal < n. */
SPH2D_HIDDEN long rd_group_index(const char *name, size_t n);

/* case_read_bodies.c: /motions (the legacy imposed motions, read as imposed bodies) and
 * /bodies into c->bodies; after read_particles, which read /particles/body or motion. */
SPH2D_HIDDEN int rd_bodies(const rd *r, hid_t file, sph2d_case *c);

#endif
