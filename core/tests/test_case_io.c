/* Tests of case files (write, read back, every refusal of the schema), output files and `info`. */
#include <dirent.h>
#include <hdf5.h>
#include <math.h>
#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include "testutil.h"

#define STR_(x) #x
#define STR(x) STR_(x)
#define ABI_TEXT STR(SPH2D_ABI_MAJOR_NUM) "." STR(SPH2D_ABI_MINOR_NUM)

/* ------------------------------------------------------------------ fixtures */

/* Every test must leave HDF5 as it found it: no file, group, dataset or attribute left
 * open (HDF5 1.10 cannot count dataspaces and datatypes from outside), and HDF5's error
 * printing restored (the library silences it only while it runs). */
static int setup(void **state)
{
    (void)state;
    return 0;
}

static int teardown(void **state)
{
    (void)state;
    assert_int_equal(H5Fget_obj_count((hid_t)H5F_OBJ_ALL, H5F_OBJ_ALL), 0);
    H5E_auto2_t fn = NULL;
    void *data = NULL;
    H5Eget_auto2(H5E_DEFAULT, &fn, &data);
    assert_non_null(fn);
    return 0;
}

#define NF 16 /* 4 x 4 fluid */
#define NB 8  /* a row of boundary particles */
#define NP (NF + NB)

/* A small valid case using every part of the format. */
static void make_case(sph2d_case *c)
{
    assert_int_equal(sph2d_case_init(c), SPH2D_OK);
    assert_int_equal(sph2d_case_alloc_particles(c, NP), SPH2D_OK);
    const double dx = 0.1;
    for (int i = 0; i < NF; i++) {
        c->x[i] = 0.2 + dx * (i % 4);
        c->y[i] = 0.2 + dx * (i / 4);
        c->vx[i] = 0.01 * i;
        c->vy[i] = -0.02 * i;
        c->rho[i] = 1000.0 + i;
        c->mass[i] = 10.0;
        c->kind[i] = SPH2D_FLUID;
    }
    for (int k = 0; k < NB; k++) {
        int i = NF + k;
        c->x[i] = 0.05 + dx * k;
        c->y[i] = 0.05;
        c->rho[i] = 1000.0;
        c->mass[i] = 10.0;
        c->kind[i] = SPH2D_BOUNDARY;
        c->body[i] = k < 2 ? 0 : -1;
    }
    c->title = strdup("io test case");
    sph2d_params *p = &c->params;
    p->h = 0.13;
    p->dx = dx;
    p->domain_xmin = 0;
    p->domain_xmax = 1;
    p->domain_ymin = 0;
    p->domain_ymax = 1;
    p->t_end = 1;
    p->output_interval = 0.1;
    p->probe_interval = 0.01;
    p->integrator = SPH2D_INTEGRATOR_VERLET;
    p->boundary_model = SPH2D_BOUNDARY_MODEL_ADAMI;
    p->sigma = 1;
    p->shepard_every = 30;
    p->delta_sph = 0.1;
    snprintf(c->kernel.id, sizeof c->kernel.id, "wendland");
    c->kernel.file = strdup("plugins/kernels.so");
    snprintf(c->eos.id, sizeof c->eos.id, "tait");
    sph2d_paramset_set_double(c->eos.params, "c0", 10.0);
    sph2d_paramset_set_double(c->eos.params, "rho0", 1000.0);
    sph2d_paramset_set_int(c->eos.params, "gamma", 7);
    snprintf(c->rheology.id, sizeof c->rheology.id, "artificial");
    sph2d_paramset_set_double(c->rheology.params, "alpha", 0.01);
    sph2d_paramset_set_string(c->rheology.params, "mode", "classic");
    /* an imposed motion as earlier files wrote it (/motions, /particles/motion) */
    c->n_bodies = 1;
    c->legacy_motions = 1;
    c->bodies = calloc(1, sizeof *c->bodies);
    sph2d_body *m = &c->bodies[0];
    m->motion = SPH2D_BODY_IMPOSED;
    m->hold = 1;
    m->outline_support = 1.0;
    m->n = 3;
    m->t = malloc(3 * sizeof(double));
    m->svx = malloc(3 * sizeof(double));
    m->svy = malloc(3 * sizeof(double));
    m->somega = malloc(3 * sizeof(double));
    const double t[3] = {0, 0.5, 1}, vx[3] = {0, 0.1, 0}, vy[3] = {0, 0, 0.05}, om[3] = {0, 0.2, 0};
    memcpy(m->t, t, sizeof t);
    memcpy(m->svx, vx, sizeof vx);
    memcpy(m->svy, vy, sizeof vy);
    memcpy(m->somega, om, sizeof om);
    m->cx = 0.1;
    m->cy = 0.05;
    sph2d_probes *pr = &c->probes;
    pr->n_pressure = 2;
    pr->px = malloc(2 * sizeof(double));
    pr->py = malloc(2 * sizeof(double));
    pr->pname = calloc(2, sizeof(char *));
    pr->px[0] = 0.3;
    pr->py[0] = 0.3;
    pr->px[1] = 0.5;
    pr->py[1] = 0.25;
    pr->pname[0] = strdup("P1");
    pr->pname[1] = strdup("P2 (wall)");
    pr->psupport = malloc(2 * sizeof(double));
    pr->psupport[0] = 1.0;
    pr->psupport[1] = 2.0;
    pr->n_height = 1;
    pr->hx = malloc(sizeof(double));
    pr->hy0 = malloc(sizeof(double));
    pr->hy1 = malloc(sizeof(double));
    pr->hname = calloc(1, sizeof(char *));
    pr->hx[0] = 0.35;
    pr->hy0[0] = 0.0;
    pr->hy1[0] = 0.9;
    pr->hname[0] = strdup("H1");
    sph2d_error e = {0};
    assert_int_equal(sph2d_case_check(c, "made", &e), SPH2D_OK);
}

static void tmp_path(char *buf, size_t size, const char *tag)
{
    const char *p = tu_tmpfile(tag);
    assert_non_null(p);
    snprintf(buf, size, "%s", p);
}

/* rc must be SPH2D_OK; otherwise what failed, and why, is printed first. */
static void assert_ok(int rc, const char *what, const sph2d_error *e)
{
    if (rc != SPH2D_OK)
        print_message("%s: %s\n", what, e->message);
    assert_int_equal(rc, SPH2D_OK);
}

static void write_case(const char *path, const sph2d_case *c)
{
    sph2d_error e = {0};
    assert_ok(sph2d_case_write(path, c, &e), "sph2d_case_write", &e);
}

/* Reads path into c, which must succeed. */
static void read_case(const char *path, sph2d_case *c)
{
    sph2d_error e = {0};
    assert_ok(sph2d_case_read(path, c, &e), "sph2d_case_read", &e);
    assert_int_equal(e.code, 0);
}

typedef void (*case_edit)(sph2d_case *c);

/* The case file of make_case at tag's path, changed by edit (when non-NULL) before writing. */
static void good_file(char *path, size_t size, const char *tag, case_edit edit)
{
    tmp_path(path, size, tag);
    sph2d_case c;
    make_case(&c);
    if (edit)
        edit(&c);
    write_case(path, &c);
    sph2d_case_free(&c);
}

/* Reading path fails with code, and the one-line message holds every given substring. */
static void expect_error(const char *path, int code, const char *s1, const char *s2)
{
    sph2d_case c;
    sph2d_error e = {0};
    int rc = sph2d_case_read(path, &c, &e);
    if (getenv("SPH2D_TEST_VERBOSE")) /* to review the messages users will see */
        print_message("%s\n", e.message);
    if (rc != code || (s1 && !strstr(e.message, s1)) || (s2 && !strstr(e.message, s2)))
        print_message("got %d, \"%s\"; expected %d with \"%s\" and \"%s\"\n", rc, e.message, code,
                      s1 ? s1 : "", s2 ? s2 : "");
    assert_int_equal(rc, code);
    assert_int_equal(e.code, code);
    assert_true(strlen(e.message) > 0);
    assert_null(strchr(e.message, '\n'));
    if (s1)
        assert_non_null(strstr(e.message, s1));
    if (s2)
        assert_non_null(strstr(e.message, s2));
    assert_non_null(strstr(e.message, path)); /* names the file */
    /* the case is left freed */
    assert_null(c.x);
    assert_int_equal(c.n, 0);
    assert_null(c.kernel.params);
    assert_null(c.bodies);
}

/* The wall normals (/particles/normal_x, normal_y) are optional, survive a write and a read,
 * and boundary_model = mdbc refuses a case without them or with a boundary particle's zero. */
static void test_wall_normals(void **st)
{
    (void)st;
    sph2d_case c;
    make_case(&c);
    sph2d_error e = {0};
    c.params.boundary_model = SPH2D_BOUNDARY_MODEL_MDBC;
    assert_int_equal(sph2d_case_check(&c, "made", &e), SPH2D_ERR_INPUT);
    assert_non_null(strstr(e.message, "normal_x"));
    assert_int_equal(sph2d_case_alloc_normals(&c), SPH2D_OK);
    e = (sph2d_error){0};
    assert_int_equal(sph2d_case_check(&c, "made", &e), SPH2D_ERR_INPUT); /* zero normals */
    assert_non_null(strstr(e.message, "normal_x["));
    for (size_t k = 0; k < c.n; k++)
        if (c.kind[k] == SPH2D_BOUNDARY)
            c.nx[k] = 0.001 * (double)(k + 1), c.ny[k] = -0.002 * (double)k;
    e = (sph2d_error){0};
    assert_ok(sph2d_case_check(&c, "made", &e), "sph2d_case_check", &e);
    double keep = c.nx[0];
    c.nx[0] = NAN;
    e = (sph2d_error){0};
    assert_int_equal(sph2d_case_check(&c, "made", &e), SPH2D_ERR_INPUT);
    assert_non_null(strstr(e.message, "/particles/normal_x[0]"));
    c.nx[0] = keep;
    char path[4096];
    tmp_path(path, sizeof path, "normals");
    write_case(path, &c);
    sph2d_case d;
    read_case(path, &d);
    assert_non_null(d.nx);
    for (size_t k = 0; k < c.n; k++)
        assert_true(d.nx[k] == c.nx[k] && d.ny[k] == c.ny[k]);
    sph2d_case_free(&d);
    sph2d_case_free(&c);
    /* a case without them reads with none */
    good_file(path, sizeof path, "no-normals", NULL);
    read_case(path, &d);
    assert_null(d.nx);
    assert_null(d.ny);
    sph2d_case_free(&d);
}

/* ------------------------------------------------------------------ plain HDF5 access */

/* Files are changed and checked with plain HDF5 calls, independent of the library's helpers.
 * An attribute belongs to object `obj`, a path from loc ("." is loc itself). */

static hid_t open_rw(const char *path)
{
    hid_t f = H5Fopen(path, H5F_ACC_RDWR, H5P_DEFAULT);
    assert_true(f >= 0);
    return f;
}

/* A dataset as a format 2 writer stores it (checked: one chunk with its Fletcher-32 checksum,
 * when not empty) or as format 1 did (contiguous, no checksum). */
static void put_dset_as(hid_t loc, const char *name, hid_t type, int rank, const hsize_t *dims,
                        const void *buf, int checked)
{
    if (H5Lexists(loc, name, H5P_DEFAULT) > 0)
        assert_true(H5Ldelete(loc, name, H5P_DEFAULT) >= 0);
    hid_t s = H5Screate_simple(rank, dims, NULL);
    hid_t pl = H5Pcreate(H5P_DATASET_CREATE);
    if (checked && dims[0] > 0 && (rank < 2 || dims[1] > 0)) {
        assert_true(H5Pset_chunk(pl, rank, dims) >= 0);
        assert_true(H5Pset_fletcher32(pl) >= 0);
    }
    hid_t d = H5Dcreate2(loc, name, type, s, H5P_DEFAULT, pl, H5P_DEFAULT);
    assert_true(d >= 0);
    assert_true(H5Dwrite(d, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, buf) >= 0);
    H5Dclose(d);
    H5Pclose(pl);
    H5Sclose(s);
}

static void put_dset(hid_t loc, const char *name, hid_t type, int rank, const hsize_t *dims,
                     const void *buf)
{
    put_dset_as(loc, name, type, rank, dims, buf, 1);
}

/* Creates or replaces an attribute: a scalar when n is 0, else n values. */
static void put_attr(hid_t loc, const char *obj, const char *name, hid_t type, hsize_t n,
                     const void *buf)
{
    if (H5Aexists_by_name(loc, obj, name, H5P_DEFAULT) > 0)
        assert_true(H5Adelete_by_name(loc, obj, name, H5P_DEFAULT) >= 0);
    hid_t s = n ? H5Screate_simple(1, &n, NULL) : H5Screate(H5S_SCALAR);
    hid_t a = H5Acreate_by_name(loc, obj, name, type, s, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    assert_true(a >= 0);
    assert_true(H5Awrite(a, type, buf) >= 0);
    H5Aclose(a);
    H5Sclose(s);
}

static void get_attr_string(hid_t loc, const char *obj, const char *name, char *buf, size_t size)
{
    hid_t a = H5Aopen_by_name(loc, obj, name, H5P_DEFAULT, H5P_DEFAULT);
    assert_true(a >= 0);
    hid_t t = H5Aget_type(a); /* fixed-length UTF-8, null-padded, as format 2 writes */
    assert_int_equal(H5Tis_variable_str(t), 0);
    size_t sz = H5Tget_size(t);
    char *s = calloc(sz + 1, 1);
    assert_non_null(s);
    assert_true(H5Aread(a, t, s) >= 0);
    snprintf(buf, size, "%s", s);
    free(s);
    H5Tclose(t);
    H5Aclose(a);
}

static double get_attr_double(hid_t loc, const char *obj, const char *name)
{
    double v = NAN;
    hid_t a = H5Aopen_by_name(loc, obj, name, H5P_DEFAULT, H5P_DEFAULT);
    assert_true(a >= 0);
    assert_true(H5Aread(a, H5T_NATIVE_DOUBLE, &v) >= 0);
    H5Aclose(a);
    return v;
}

static void assert_attr_string(hid_t loc, const char *obj, const char *name, const char *want)
{
    char s[256];
    get_attr_string(loc, obj, name, s, sizeof s);
    assert_string_equal(s, want);
}

static void assert_attr_double(hid_t loc, const char *obj, const char *name, double want)
{
    double v = get_attr_double(loc, obj, name);
    if (!(v == want))
        print_message("%s/%s = %.17g, expected %.17g\n", obj, name, v, want);
    assert_true(v == want);
}

/* Opens file path read-only for one string attribute check. */
static void assert_file_attr(const char *path, const char *obj, const char *name, const char *want)
{
    hid_t f = H5Fopen(path, H5F_ACC_RDONLY, H5P_DEFAULT);
    assert_true(f >= 0);
    assert_attr_string(f, obj, name, want);
    H5Fclose(f);
}

/* Shape of a dataset; returns its rank. */
static int get_dims(hid_t loc, const char *name, hsize_t dims[2])
{
    hid_t d = H5Dopen2(loc, name, H5P_DEFAULT);
    assert_true(d >= 0);
    hid_t s = H5Dget_space(d);
    dims[0] = dims[1] = 0;
    int rank = H5Sget_simple_extent_ndims(s);
    H5Sget_simple_extent_dims(s, dims, NULL);
    H5Sclose(s);
    H5Dclose(d);
    return rank;
}

/* Dataset name has rank `rank` and shape d0 x d1 (d1 = 0 for rank 1). */
static void assert_dims(hid_t loc, const char *name, int rank, hsize_t d0, hsize_t d1)
{
    hsize_t dims[2];
    assert_int_equal(get_dims(loc, name, dims), rank);
    assert_int_equal(dims[0], d0);
    assert_int_equal(dims[1], d1);
}

static void get_doubles(hid_t loc, const char *name, double *buf)
{
    hid_t d = H5Dopen2(loc, name, H5P_DEFAULT);
    assert_true(d >= 0);
    assert_true(H5Dread(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, buf) >= 0);
    H5Dclose(d);
}

/* Dataset name is stored as an integer type of `size` bytes and signedness `sign`; it is read
 * as memtype into buf. */
static void get_ints(hid_t loc, const char *name, size_t size, H5T_sign_t sign, hid_t memtype,
                     void *buf)
{
    hid_t d = H5Dopen2(loc, name, H5P_DEFAULT);
    assert_true(d >= 0);
    hid_t t = H5Dget_type(d);
    assert_int_equal(H5Tget_class(t), H5T_INTEGER);
    assert_int_equal(H5Tget_size(t), size);
    assert_int_equal(H5Tget_sign(t), sign);
    assert_true(H5Dread(d, memtype, H5S_ALL, H5S_ALL, H5P_DEFAULT, buf) >= 0);
    H5Tclose(t);
    H5Dclose(d);
}

static char *slurp(const char *path, size_t *len)
{
    FILE *f = fopen(path, "rb");
    assert_non_null(f);
    fseek(f, 0, SEEK_END);
    long n = ftell(f);
    fseek(f, 0, SEEK_SET);
    char *buf = malloc((size_t)n + 1);
    assert_non_null(buf);
    assert_int_equal(fread(buf, 1, (size_t)n, f), (size_t)n);
    buf[n] = '\0';
    fclose(f);
    *len = (size_t)n;
    return buf;
}

static void spill(const char *path, const void *buf, size_t len)
{
    FILE *f = fopen(path, "wb");
    assert_non_null(f);
    assert_int_equal(fwrite(buf, 1, len, f), len);
    fclose(f);
}

/* Every string of the NULL-terminated list subs is in text. */
static void assert_contains(const char *text, const char *const *subs)
{
    for (size_t k = 0; subs[k] != NULL; k++) {
        if (strstr(text, subs[k]) == NULL)
            print_message("\"%s\" is missing from:\n%s\n", subs[k], text);
        assert_non_null(strstr(text, subs[k]));
    }
}

/* ------------------------------------------------------------------ file edits */

/* One change to a written case file. */
typedef enum {
    E_NONE, E_REMOVE_FILE, E_DEL_LINK, E_DEL_ATTR, E_NEW_GROUP, E_ATTR, E_DSET,
    E_SOFT_LINK, E_HARD_LINK, E_EXT_LINK /* link path to s (in the file attr for E_EXT_LINK) */
} edit_op;
/* The stored type of the values of E_ATTR and E_DSET; T_STR: fixed-length strings of
 * strlen(s) bytes (as format 2 writes them); T_VSTR: a variable-length string attribute (as
 * format 1 did, refused now). */
typedef enum { T_F64, T_I64, T_I32, T_STR, T_VSTR } edit_type;
typedef struct edit_poke {
    hsize_t i;
    double v;
} edit_poke;

typedef struct file_edit {
    edit_op op;
    const char *path;      /* the link (E_DEL_LINK, E_NEW_GROUP, E_DSET) or attribute's object */
    const char *attr;      /* the attribute (E_DEL_ATTR, E_ATTR) */
    edit_type type;        /* E_ATTR, E_DSET */
    hsize_t dims[2];       /* E_DSET: the shape (rank 2 when dims[1] > 0); E_ATTR: dims[0]
                            * values (0: a scalar) */
    double fill;           /* every value is fill, */
    const double *vals;    /* or vals[i] when vals is given, */
    const edit_poke *poke; /* but poke->v at index poke->i when poke is given */
    const char *s;         /* T_STR */
    size_t slen;           /* T_STR: the length of s when it holds NULs (0: strlen) */
    int plain;             /* E_DSET: stored without checksum, as format 1 did */
} file_edit;

#define DEL_LINK(p) {.op = E_DEL_LINK, .path = (p)}
#define DEL_ATTR(o, a) {.op = E_DEL_ATTR, .path = (o), .attr = (a)}
#define NEW_GROUP(p) {.op = E_NEW_GROUP, .path = (p)}
#define ATTR(o, a, t, v) {.op = E_ATTR, .path = (o), .attr = (a), .type = (t), .fill = (v)}
#define ATTR_STR(o, a, v) {.op = E_ATTR, .path = (o), .attr = (a), .type = T_STR, .s = (v)}
/* a string literal with NULs inside, stored whole */
#define ATTR_STRN(o, a, v)                                                                       \
    {.op = E_ATTR, .path = (o), .attr = (a), .type = T_STR, .s = (v), .slen = sizeof(v) - 1}
#define SOFT_LINK(p, to) {.op = E_SOFT_LINK, .path = (p), .s = (to)}
#define HARD_LINK(p, to) {.op = E_HARD_LINK, .path = (p), .s = (to)}
#define EXT_LINK(p, file, to) {.op = E_EXT_LINK, .path = (p), .attr = (file), .s = (to)}
#define ATTR_PAIR(o, a, v0, v1)                                                                  \
    {.op = E_ATTR, .path = (o), .attr = (a), .type = T_F64, .dims = {2},                        \
     .vals = (const double[]){v0, v1}}
#define DSET(p, t, n, v) {.op = E_DSET, .path = (p), .type = (t), .dims = {n}, .fill = (v)}
#define DSET_POKE(p, t, n, v, i, iv)                                                             \
    {.op = E_DSET, .path = (p), .type = (t), .dims = {n}, .fill = (v),                          \
     .poke = &(const edit_poke){i, iv}}

static double edit_value(const file_edit *ed, hsize_t i)
{
    if (ed->vals)
        return ed->vals[i];
    return ed->poke && ed->poke->i == i ? ed->poke->v : ed->fill;
}

/* Writes the values of an E_ATTR or E_DSET edit. */
static void put_edit_values(hid_t f, const file_edit *ed)
{
    int rank = ed->dims[1] > 0 ? 2 : 1;
    hsize_t n = (ed->dims[0] ? ed->dims[0] : 1) * (rank == 2 ? ed->dims[1] : 1);
    size_t slen = ed->type == T_STR ? (ed->slen ? ed->slen : strlen(ed->s)) : 0;
    size_t width = ed->type == T_STR ? slen : 8;
    if (ed->type == T_STR && width == 0)
        width = 1; /* "" as its terminating byte */
    unsigned char *buf = calloc((size_t)n, width ? width : 1);
    assert_non_null(buf);
    for (hsize_t i = 0; i < n; i++) {
        double v = edit_value(ed, i);
        if (ed->type == T_F64)
            ((double *)buf)[i] = v;
        else if (ed->type == T_I64)
            ((int64_t *)buf)[i] = (int64_t)v;
        else if (ed->type == T_I32)
            ((int32_t *)buf)[i] = (int32_t)v;
        else if (ed->type == T_STR)
            memcpy(buf + i * width, ed->s, slen);
    }
    const hid_t native[3] = {H5T_NATIVE_DOUBLE, H5T_NATIVE_INT64, H5T_NATIVE_INT32};
    int str = ed->type == T_STR || ed->type == T_VSTR;
    hid_t t = str ? H5Tcopy(H5T_C_S1) : native[ed->type];
    const void *src = buf;
    if (ed->type == T_VSTR) {
        H5Tset_size(t, H5T_VARIABLE);
        src = &ed->s;
    } else if (str) {
        H5Tset_size(t, width);
        H5Tset_strpad(t, H5T_STR_NULLPAD);
    }
    if (str)
        H5Tset_cset(t, H5T_CSET_UTF8);
    if (ed->op == E_DSET)
        put_dset_as(f, ed->path, t, rank, ed->dims, src, !ed->plain);
    else
        put_attr(f, ed->path, ed->attr, t, ed->dims[0], src);
    if (str)
        H5Tclose(t);
    free(buf);
}

static void apply_edit(const char *path, const file_edit *ed)
{
    if (ed->op == E_NONE)
        return;
    if (ed->op == E_REMOVE_FILE) {
        assert_int_equal(remove(path), 0);
        return;
    }
    hid_t f = open_rw(path);
    if (ed->op == E_DEL_LINK)
        assert_true(H5Ldelete(f, ed->path, H5P_DEFAULT) >= 0);
    else if (ed->op == E_DEL_ATTR)
        assert_true(H5Adelete_by_name(f, ed->path, ed->attr, H5P_DEFAULT) >= 0);
    else if (ed->op == E_NEW_GROUP) {
        hid_t g = H5Gcreate2(f, ed->path, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
        assert_true(g >= 0);
        H5Gclose(g);
    } else if (ed->op == E_SOFT_LINK)
        assert_true(H5Lcreate_soft(ed->s, f, ed->path, H5P_DEFAULT, H5P_DEFAULT) >= 0);
    else if (ed->op == E_HARD_LINK)
        assert_true(H5Lcreate_hard(f, ed->s, f, ed->path, H5P_DEFAULT, H5P_DEFAULT) >= 0);
    else if (ed->op == E_EXT_LINK)
        assert_true(H5Lcreate_external(ed->attr, ed->s, f, ed->path, H5P_DEFAULT, H5P_DEFAULT) >= 0);
    else
        put_edit_values(f, ed);
    H5Fclose(f);
}

/* ------------------------------------------------------------------ lifetime */

static void test_init_free(void **state)
{
    (void)state;
    sph2d_case c;
    assert_int_equal(sph2d_case_init(&c), SPH2D_OK);
    assert_int_equal(c.format_version, SPH2D_CASE_FORMAT_VERSION);
    assert_non_null(c.kernel.params);
    assert_non_null(c.contact.params);
    assert_true(c.params.cfl == 0.2);
    assert_true(c.params.gravity_y == -9.81);
    assert_int_equal(c.params.verlet_euler_every, 40);
    assert_int_equal(sph2d_case_alloc_particles(&c, 5), SPH2D_OK);
    assert_int_equal(c.n, 5);
    for (int i = 0; i < 5; i++) {
        assert_int_equal(c.body[i], -1);
        assert_true(c.x[i] == 0.0);
    }
    assert_int_equal(sph2d_case_alloc_particles(&c, 3), SPH2D_OK); /* replaces, no leak */
    assert_int_equal(c.n, 3);
    sph2d_case_free(&c);
    assert_null(c.x);
    assert_null(c.kernel.params);
    sph2d_case_free(&c); /* idempotent */
    sph2d_case z;
    memset(&z, 0, sizeof z);
    sph2d_case_free(&z); /* safe on a zeroed case */
    sph2d_case_free(NULL);
}

/* ------------------------------------------------------------------ round trip */

static void assert_same_paramset(const sph2d_paramset *a, const sph2d_paramset *b)
{
    assert_int_equal(sph2d_paramset_count(a), sph2d_paramset_count(b));
    for (size_t k = 0; k < sph2d_paramset_count(a); k++) {
        long j = sph2d_paramset_find(b, sph2d_paramset_name(a, k));
        assert_true(j >= 0);
        assert_int_equal(sph2d_paramset_type(a, k), sph2d_paramset_type(b, (size_t)j));
        switch (sph2d_paramset_type(a, k)) {
        case SPH2D_PARAM_INT:
            assert_int_equal(sph2d_paramset_get_int(a, k), sph2d_paramset_get_int(b, (size_t)j));
            break;
        case SPH2D_PARAM_STRING:
            assert_string_equal(sph2d_paramset_get_string(a, k),
                                sph2d_paramset_get_string(b, (size_t)j));
            break;
        default:
            assert_true(sph2d_paramset_get_double(a, k) == sph2d_paramset_get_double(b, (size_t)j));
        }
    }
}

static void test_round_trip(void **state)
{
    (void)state;
    char path[4096];
    tmp_path(path, sizeof path, "roundtrip.h5");
    sph2d_case a, b;
    make_case(&a);
    write_case(path, &a);
    read_case(path, &b);
    assert_int_equal(b.format_version, SPH2D_CASE_FORMAT_VERSION);
    assert_string_equal(b.title, a.title);
    assert_int_equal(b.n, a.n);
    for (size_t i = 0; i < a.n; i++) {
        assert_true(a.x[i] == b.x[i] && a.y[i] == b.y[i]);
        assert_true(a.vx[i] == b.vx[i] && a.vy[i] == b.vy[i]);
        assert_true(a.rho[i] == b.rho[i] && a.mass[i] == b.mass[i]);
        assert_int_equal(a.kind[i], b.kind[i]);
        assert_int_equal(a.body[i], b.body[i]);
    }
    size_t nrow;
    const sph2d_core_param *rows = sph2d_core_params(&nrow);
    for (size_t r = 0; r < nrow; r++)
        assert_memory_equal((const char *)&a.params + rows[r].offset,
                            (const char *)&b.params + rows[r].offset, 8);
    const sph2d_plugin_choice *ca[4] = {&a.kernel, &a.eos, &a.rheology, &a.contact};
    const sph2d_plugin_choice *cb[4] = {&b.kernel, &b.eos, &b.rheology, &b.contact};
    for (int k = 0; k < 4; k++) {
        assert_string_equal(ca[k]->id, cb[k]->id);
        if (ca[k]->file)
            assert_string_equal(ca[k]->file, cb[k]->file);
        else
            assert_null(cb[k]->file);
        assert_same_paramset(ca[k]->params, cb[k]->params);
    }
    assert_int_equal(b.n_bodies, 1);
    assert_int_equal(b.legacy_motions, 1); /* read back as written: /motions */
    assert_int_equal(b.bodies[0].n, 3);
    assert_int_equal(b.bodies[0].hold, 1);
    for (size_t i = 0; i < 3; i++) {
        assert_true(a.bodies[0].t[i] == b.bodies[0].t[i]);
        assert_true(a.bodies[0].svx[i] == b.bodies[0].svx[i]);
        assert_true(a.bodies[0].svy[i] == b.bodies[0].svy[i]);
        assert_true(a.bodies[0].somega[i] == b.bodies[0].somega[i]);
    }
    assert_true(b.bodies[0].cx == a.bodies[0].cx && b.bodies[0].cy == a.bodies[0].cy);
    assert_int_equal(b.probes.n_pressure, 2);
    assert_int_equal(b.probes.n_height, 1);
    for (size_t i = 0; i < 2; i++) {
        assert_true(a.probes.px[i] == b.probes.px[i] && a.probes.py[i] == b.probes.py[i]);
        assert_string_equal(a.probes.pname[i], b.probes.pname[i]);
        assert_true(a.probes.psupport[i] == b.probes.psupport[i]);
    }
    assert_true(b.probes.hx[0] == 0.35 && b.probes.hy0[0] == 0.0 && b.probes.hy1[0] == 0.9);
    assert_string_equal(b.probes.hname[0], "H1");
    sph2d_case_free(&b);

    /* a second write of the read case gives the same case again */
    write_case(path, &a);
    read_case(path, &b);
    sph2d_case_free(&b);
    sph2d_case_free(&a);

    /* the schema's units attributes are there */
    assert_file_attr(path, "/particles/rho", "units", "kg m-3");
    assert_file_attr(path, "/parameters", "integrator", "verlet");
    assert_file_attr(path, "/parameters", "boundary_model", "adami");
}

/* A minimal case: no title, motions, probes, contact; defaults everywhere possible. */
static void test_minimal_case(void **state)
{
    (void)state;
    char path[4096];
    tmp_path(path, sizeof path, "minimal.h5");
    sph2d_case a;
    assert_int_equal(sph2d_case_init(&a), SPH2D_OK);
    assert_int_equal(sph2d_case_alloc_particles(&a, 1), SPH2D_OK);
    a.x[0] = a.y[0] = 0.5;
    a.rho[0] = 1000;
    a.mass[0] = 1;
    a.params.h = 0.1;
    a.params.dx = 0.1;
    a.params.domain_xmax = a.params.domain_ymax = 1;
    a.params.t_end = 1;
    a.params.output_interval = 1;
    snprintf(a.kernel.id, 64, "k");
    snprintf(a.eos.id, 64, "e");
    snprintf(a.rheology.id, 64, "r");
    write_case(path, &a);
    sph2d_case_free(&a);
    /* only the required parameters in the file: the others take their defaults */
    const char *opt[] = {"cfl", "gravity_y", "integrator", "sigma", "probe_interval"};
    for (int k = 0; k < 5; k++)
        apply_edit(path, &(const file_edit)DEL_ATTR("/parameters", opt[k]));
    /* an integer attribute is accepted for a float parameter */
    apply_edit(path, &(const file_edit)ATTR("/parameters", "t_end", T_I64, 2));
    sph2d_case b;
    read_case(path, &b);
    assert_null(b.title);
    assert_int_equal(b.n_bodies, 0);
    assert_int_equal(b.probes.n_pressure + b.probes.n_height, 0);
    assert_string_equal(b.contact.id, "");
    assert_non_null(b.contact.params);
    assert_int_equal(b.body[0], -1);
    assert_true(b.params.cfl == 0.2 && b.params.gravity_y == -9.81 && b.params.t_end == 2.0);
    assert_int_equal(b.params.integrator, SPH2D_INTEGRATOR_SYMPLECTIC);
    assert_int_equal(b.params.boundary_model, SPH2D_BOUNDARY_MODEL_DYNAMIC);
    assert_int_equal(b.params.sigma, 2);
    sph2d_case_free(&b);
}

/* Any integer type for kind and motion; fixed-length strings; float32 data. */
static void test_accepted_variants(void **state)
{
    (void)state;
    char path[4096];
    good_file(path, sizeof path, "variants.h5", NULL);
    hid_t f = open_rw(path);
    hid_t g = H5Gopen2(f, "particles", H5P_DEFAULT);
    int32_t kind[NP];
    int64_t motion[NP];
    float rho[NP];
    for (int i = 0; i < NP; i++) {
        kind[i] = i >= NF;
        motion[i] = (i == NF) ? 0 : -1;
        rho[i] = 999.5f;
    }
    hsize_t n = NP;
    put_dset(g, "kind", H5T_NATIVE_INT32, 1, &n, kind);
    put_dset(g, "motion", H5T_NATIVE_INT64, 1, &n, motion);
    put_dset(g, "rho", H5T_NATIVE_FLOAT, 1, &n, rho);
    H5Gclose(g);
    /* fixed-length, space-padded names (e.g. numpy 'S' arrays) */
    hid_t t = H5Tcopy(H5T_C_S1);
    H5Tset_size(t, 4);
    H5Tset_strpad(t, H5T_STR_SPACEPAD);
    hsize_t two = 2;
    g = H5Gopen2(f, "probes/pressure", H5P_DEFAULT);
    put_dset(g, "name", t, 1, &two, "A   BBBB");
    /* the probes' reach is optional (a case of before it reads as every probe at 1) */
    assert_true(H5Ldelete(g, "support", H5P_DEFAULT) >= 0);
    H5Gclose(g);
    put_attr(f, ".", "title", t, 0, "Tit ");
    H5Tclose(t);
    /* NULs followed by nothing but NULs are padding, also in a null-terminated type */
    t = H5Tcopy(H5T_C_S1);
    H5Tset_size(t, 10);
    H5Tset_strpad(t, H5T_STR_NULLTERM);
    put_attr(f, "parameters", "integrator", t, 0, "verlet\0\0\0\0");
    H5Tclose(t);
    H5Fclose(f);
    sph2d_case c;
    read_case(path, &c);
    assert_int_equal(c.kind[NF], 1);
    assert_int_equal(c.kind[0], 0);
    assert_int_equal(c.body[NF], 0);
    assert_int_equal(c.body[NF + 1], -1);
    assert_true(c.rho[3] == 999.5);
    assert_string_equal(c.probes.pname[0], "A");
    assert_string_equal(c.probes.pname[1], "BBBB");
    assert_null(c.probes.psupport);
    assert_true(sph2d_probe_support(&c.probes, 1) == 1.0);
    assert_string_equal(c.title, "Tit");
    assert_int_equal(c.params.integrator, SPH2D_INTEGRATOR_VERLET);
    sph2d_case_free(&c);
}

/* A message longer than sph2d_error's record (a case file deep in folders) keeps its beginning,
 * the file, and its end, the file's name, the field, the value and the reason: the middle is
 * left out, and says how much. */
static void test_long_messages(void **state)
{
    (void)state;
    char dir[4096], path[4096];
    tmp_path(dir, sizeof dir, "long-path");
    char cmd[4200];
    snprintf(cmd, sizeof cmd, "rm -rf '%s'", dir); /* the folders of an earlier run */
    assert_int_equal(system(cmd), 0);
    assert_int_equal(mkdir(dir, 0700), 0);
    char part[201];
    memset(part, 'd', 200);
    part[200] = '\0';
    for (int k = 0; k < 12; k++) {
        size_t len = strlen(dir);
        snprintf(dir + len, sizeof dir - len, "/%s", part);
        assert_int_equal(mkdir(dir, 0700), 0);
    }
    snprintf(path, sizeof path, "%s/case.h5", dir);
    sph2d_error e = {0};
    assert_true(strlen(path) > sizeof e.message);
    sph2d_case c;
    make_case(&c);
    write_case(path, &c);
    sph2d_case_free(&c);
    apply_edit(path, &(const file_edit)ATTR_STR("/parameters", "integrator", "leapfrog"));
    assert_int_equal(sph2d_case_read(path, &c, &e), SPH2D_ERR_INPUT);
    if (getenv("SPH2D_TEST_VERBOSE"))
        print_message("%s\n", e.message);
    assert_int_equal(strncmp(e.message, path, 500), 0);
    assert_non_null(strstr(e.message, " bytes left out ...] "));
    const char *end = "dddd/case.h5: /parameters/integrator = \"leapfrog\": must be one of symplectic/verlet";
    size_t ml = strlen(e.message), el = strlen(end);
    assert_true(ml >= el);
    assert_string_equal(e.message + ml - el, end);
    tmp_path(dir, sizeof dir, "long-path");
    snprintf(cmd, sizeof cmd, "rm -rf '%s'", dir);
    assert_int_equal(system(cmd), 0);
}

/* ------------------------------------------------------------------ refusals */

static void edit_empty_id(sph2d_case *c) { c->rheology.id[0] = '\0'; }
static void edit_nan_x(sph2d_case *c) { c->x[3] = NAN; }
static void edit_inf_vx(sph2d_case *c) { c->vx[5] = INFINITY; }
static void edit_neg_mass(sph2d_case *c) { c->mass[17] = -1; }
static void edit_zero_mass(sph2d_case *c) { c->mass[2] = 0; }
static void edit_zero_rho(sph2d_case *c) { c->rho[2] = 0; }
static void edit_h(sph2d_case *c) { c->params.h = -1; }
static void edit_dx(sph2d_case *c) { c->params.dx = 0; }
static void edit_outside(sph2d_case *c) { c->x[3] = 5.2; }
static void edit_outside_y(sph2d_case *c) { c->y[20] = -0.25; }
static void edit_kind(sph2d_case *c) { c->kind[4] = 2; }
static void edit_domain(sph2d_case *c) { c->params.domain_ymin = 2; c->params.domain_ymax = 1; }
static void edit_probe(sph2d_case *c) { c->probes.px[1] = 1.5; }
static void edit_support(sph2d_case *c) { c->probes.psupport[1] = 0.5; }
static void edit_support_big(sph2d_case *c) { c->probes.psupport[0] = 4.5; }
static void edit_gauge(sph2d_case *c) { c->probes.hy0[0] = 0.9; }
static void edit_motion_index(sph2d_case *c) { c->body[NF + 3] = 3; }
static void edit_motion_fluid(sph2d_case *c) { c->body[0] = 0; }
static void edit_motion_time(sph2d_case *c) { c->bodies[0].t[2] = 0.5; }
static void edit_motion_nan(sph2d_case *c) { c->bodies[0].svy[1] = NAN; }

/* make_case in the form of /bodies: its motion an imposed body (cubic, covering the run),
 * and a free body of boundary particles NF+2, NF+3 (x = 0.25, 0.35, y = 0.05) with an
 * outline around them, probe P2 riding on it. */
static void bodyform(sph2d_case *c)
{
    c->legacy_motions = 0;
    sph2d_body *b0 = &c->bodies[0];
    b0->hold = 0;
    b0->interpolation = SPH2D_INTERP_CUBIC;
    b0->name = strdup("plate");
    b0->mass = 3.0;
    c->bodies = realloc(c->bodies, 2 * sizeof *c->bodies);
    c->n_bodies = 2;
    sph2d_body *b = &c->bodies[1];
    memset(b, 0, sizeof *b);
    b->name = strdup("floater");
    b->motion = SPH2D_BODY_FREE;
    b->cx = 0.3, b->cy = 0.05, b->angle = 0.1;
    b->vx = 0.2, b->omega = -0.5;
    b->mass = 1.5, b->inertia = 0.02;
    b->fixed = SPH2D_DOF_X;
    b->fx_ext = 1.0, b->torque_ext = -0.25;
    b->outline_support = 2.0;
    b->outline_inset = 0.01;
    const double ox[4] = {-0.08, 0.08, 0.08, -0.08}, oy[4] = {-0.03, -0.03, 0.03, 0.03};
    b->n_outline = 4;
    b->ox = malloc(sizeof ox), b->oy = malloc(sizeof oy);
    memcpy(b->ox, ox, sizeof ox), memcpy(b->oy, oy, sizeof oy);
    c->body[NF + 2] = c->body[NF + 3] = 1;
    c->probes.pbody = malloc(2 * sizeof(int32_t));
    c->probes.pbody[0] = -1, c->probes.pbody[1] = 1;
    c->probes.px[1] = 0.0, c->probes.py[1] = 0.06; /* body frame: above its outline */
}

static void edit_body_empty(sph2d_case *c) { bodyform(c); c->body[NF + 2] = c->body[NF + 3] = -1; }
static void edit_body_mass(sph2d_case *c) { bodyform(c); c->bodies[1].mass = 0.0; }
static void edit_body_inertia(sph2d_case *c) { bodyform(c); c->bodies[1].inertia = -1.0; }
static void edit_body_outline(sph2d_case *c) { bodyform(c); c->bodies[1].ox[1] = c->bodies[1].ox[2] = 0.03; }
static void edit_body_order(sph2d_case *c) { bodyform(c); c->bodies[0].t[1] = 0.0; }
static void edit_body_cover(sph2d_case *c) { bodyform(c); c->bodies[0].t[2] = 0.8; }
static void edit_body_cubic(sph2d_case *c) { bodyform(c); c->bodies[0].n = 2; }
static void edit_body_probe(sph2d_case *c) { bodyform(c); c->probes.pbody[0] = 2; }
static void edit_body_fluid(sph2d_case *c) { bodyform(c); c->body[3] = 1; }

/* The /bodies form survives a write and a read: every field of both bodies, the particles'
 * body index and the probe riding on a body. */
static void test_bodies_round_trip(void **state)
{
    (void)state;
    char path[4096];
    good_file(path, sizeof path, "bodies.h5", bodyform);
    sph2d_case a, b;
    make_case(&a);
    bodyform(&a);
    read_case(path, &b);
    assert_int_equal(b.legacy_motions, 0);
    assert_int_equal(b.n_bodies, 2);
    for (size_t i = 0; i < a.n; i++)
        assert_int_equal(a.body[i], b.body[i]);
    for (size_t k = 0; k < 2; k++) {
        const sph2d_body *x = &a.bodies[k], *y = &b.bodies[k];
        assert_string_equal(x->name, y->name);
        assert_int_equal(x->motion, y->motion);
        assert_int_equal(x->interpolation, y->interpolation);
        assert_int_equal(x->fixed, y->fixed);
        assert_int_equal(y->hold, 0);
        const double xv[13] = {x->cx, x->cy, x->angle, x->vx, x->vy, x->omega, x->mass, x->inertia,
                               x->fx_ext, x->fy_ext, x->torque_ext, x->outline_support, x->outline_inset};
        const double yv[13] = {y->cx, y->cy, y->angle, y->vx, y->vy, y->omega, y->mass, y->inertia,
                               y->fx_ext, y->fy_ext, y->torque_ext, y->outline_support, y->outline_inset};
        for (int j = 0; j < 13; j++)
            assert_true(xv[j] == yv[j]);
        assert_int_equal(x->n, y->n);
        for (size_t i = 0; i < x->n; i++)
            assert_true(x->t[i] == y->t[i] && x->svx[i] == y->svx[i] && x->svy[i] == y->svy[i]);
        assert_int_equal(x->n_outline, y->n_outline);
        for (size_t i = 0; i < x->n_outline; i++)
            assert_true(x->ox[i] == y->ox[i] && x->oy[i] == y->oy[i]);
    }
    assert_non_null(b.probes.pbody);
    assert_int_equal(b.probes.pbody[0], -1);
    assert_int_equal(b.probes.pbody[1], 1);
    sph2d_case_free(&a);
    sph2d_case_free(&b);
}

/* A refused input: make_case's case changed by edit before it is written and by file[] after.
 * Reading it must fail with code and a message holding s1 and s2 (NULL: not checked). */
typedef struct bad_input {
    const char *test; /* the test that runs the row (BAD in main) */
    const char *tag;  /* the file's name */
    int code;
    const char *s1, *s2;
    case_edit edit;
    file_edit file[2];
} bad_input;

#define INPUT SPH2D_ERR_INPUT
#define K11 "kkkkkkkkkkk"
#define LONG_ID K11 K11 K11 K11 K11 K11 K11 K11 K11 /* 99 characters */
#define X10 "xxxxxxxxxx"
#define X100 X10 X10 X10 X10 X10 X10 X10 X10 X10 X10
#define X1000 X100 X100 X100 X100 X100 X100 X100 X100 X100 X100
#define LONG_VALUE X1000 X1000 X1000 /* 3000 characters */

static const bad_input bad_inputs[] = {
    /* structure */
    {"missing_file", "does-not-exist.h5", SPH2D_ERR_IO, "cannot open", NULL,
     .file = {{.op = E_REMOVE_FILE}}},
    {"missing_dataset", "missing_mass.h5", INPUT, "missing dataset /particles/mass", NULL,
     .file = {DEL_LINK("/particles/mass")}},
    {"missing_group", "missing_params.h5", INPUT, "missing group /parameters", NULL,
     .file = {DEL_LINK("/parameters")}},
    {"missing_group", "missing_particles.h5", INPUT, "missing group /particles", NULL,
     .file = {DEL_LINK("/particles")}},
    {"unknown_dataset", "unknown_dset.h5", INPUT, "unknown dataset /particles/pressure",
     "known: x, y", .file = {DSET("/particles/pressure", T_F64, NP, 0)}},
    {"unknown_parameter", "unknown_param.h5", INPUT, "/parameters/viscosity: not a parameter of the format",
     "known: h, dx", .file = {ATTR("/parameters", "viscosity", T_F64, 1e-6)}},
    {"missing_required_parameter", "missing_h.h5", INPUT, "/parameters/t_end: missing, a required parameter",
     NULL, .file = {DEL_ATTR("/parameters", "t_end")}},
    {"wrong_length", "wrong_len.h5", INPUT, "/particles/vx has 23 values, /particles/x has 24",
     NULL, .file = {DSET("/particles/vx", T_F64, NP - 1, 0)}},
    {"wrong_rank", "wrong_rank.h5", INPUT, "/particles/y has rank 2 (shape 24 x 1)", "1-D",
     .file = {{.op = E_DSET, .path = "/particles/y", .type = T_F64, .dims = {NP, 1}}}},
    {"wrong_type_string", "wrong_type_str.h5", INPUT, "/particles/rho has type string", "float64",
     .file = {{.op = E_DSET, .path = "/particles/rho", .type = T_STR, .dims = {NP}, .s = "aa"}}},
    {"wrong_type_kind_float", "wrong_type_kind.h5", INPUT, "/particles/kind has type float",
     "integer", .file = {DSET("/particles/kind", T_F64, NP, 0)}},
    {"wrong_type_parameters", "wrong_type_h.h5", INPUT, "/parameters/h has type string",
     "a number", .file = {ATTR_STR("/parameters", "h", "0.1")}},
    {"wrong_type_parameters", "wrong_type_sigma.h5", INPUT,
     "/parameters/sigma = 2.5 has type float", "an integer",
     .file = {ATTR("/parameters", "sigma", T_F64, 2.5)}},
    {"wrong_type_parameters", "wrong_shape_cfl.h5", INPUT, "/parameters/cfl has 2 values", NULL,
     .file = {ATTR_PAIR("/parameters", "cfl", 0.1, 0.2)}},
    {"parameter_bounds", "bounds_cfl.h5", INPUT, "/parameters/cfl = 1.5", "must be <= 1",
     .file = {ATTR("/parameters", "cfl", T_F64, 1.5)}},
    {"parameter_bounds", "bounds_sigma.h5", INPUT, "/parameters/sigma = 3", "must be <= 2",
     .file = {ATTR("/parameters", "sigma", T_I64, 3)}},
    {"parameter_bounds", "bounds_nan.h5", INPUT, "/parameters/gravity_x = nan", "finite",
     .file = {ATTR("/parameters", "gravity_x", T_F64, NAN)}},
    {"bad_integrator", "bad_integrator.h5", INPUT, "/parameters/integrator = \"leapfrog\"",
     "symplectic/verlet", .file = {ATTR_STR("/parameters", "integrator", "leapfrog")}},
    {"bad_integrator", "bad_integrator_type.h5", INPUT, "/parameters/integrator has type integer",
     "a string", .file = {ATTR("/parameters", "integrator", T_I64, 1)}},
    {"bad_boundary_model", "bad_boundary_model.h5", INPUT,
     "/parameters/boundary_model = \"adamy\"", "dynamic/adami",
     .file = {ATTR_STR("/parameters", "boundary_model", "adamy")}},
    {"bad_boundary_model", "bad_boundary_model_type.h5", INPUT,
     "/parameters/boundary_model has type integer", "a string",
     .file = {ATTR("/parameters", "boundary_model", T_I64, 1)}},
    {"format_version", "version3.h5", INPUT, "/format_version = 3", "format version 2",
     .file = {ATTR("/", "format_version", T_I64, 3)}},
    {"format_version", "version1.h5", INPUT, "/format_version = 1", "`sph2d convert",
     .file = {ATTR("/", "format_version", T_I64, 1)}},
    /* what makes damage detectable (format 2) */
    {"checksums", "unchecked_dset.h5", INPUT,
     "dataset /particles/vx is stored without its Fletcher-32 checksum", "`sph2d convert",
     .file = {{.op = E_DSET, .path = "/particles/vx", .type = T_F64, .dims = {NP}, .plain = 1}}},
    {"checksums", "unchecked_probe.h5", INPUT,
     "dataset /probes/height/y1 is stored without its Fletcher-32 checksum", NULL,
     .file = {{.op = E_DSET, .path = "/probes/height/y1", .type = T_F64, .dims = {1}, .fill = 0.9,
               .plain = 1}}},
    {"checksums", "vlen_title.h5", INPUT, "attribute title of / holds a variable-length string",
     "`sph2d convert", .file = {{.op = E_ATTR, .path = "/", .attr = "title", .type = T_VSTR, .s = "old"}}},
    {"checksums", "vlen_units.h5", INPUT,
     "attribute units of /particles/x holds a variable-length string", NULL,
     .file = {{.op = E_ATTR, .path = "/particles/x", .attr = "units", .type = T_VSTR, .s = "m"}}},
    {"format_version", "version_missing.h5", INPUT, "missing attribute /format_version", NULL,
     .file = {DEL_ATTR("/", "format_version")}},
    {"format_version", "version_float.h5", INPUT, "/format_version has type float", NULL,
     .file = {ATTR("/", "format_version", T_F64, 1.0)}},
    {"plugins", "no_eos_id.h5", INPUT, "missing attribute /plugins/eos/id", "the plugin id",
     .file = {DEL_ATTR("/plugins/eos", "id")}},
    {"plugins", "no_rheology.h5", INPUT, "missing group /plugins/rheology", NULL,
     .file = {DEL_LINK("/plugins/rheology")}},
    {"plugins", "unknown_kind.h5", INPUT, "unknown plugin kind /plugins/viscosity", "contact",
     .file = {NEW_GROUP("/plugins/viscosity")}},
    {"plugins", "bad_plugin_param.h5", INPUT, "/plugins/eos/c0 has 2 values", NULL,
     .file = {ATTR_PAIR("/plugins/eos", "c0", 1, 2)}},
    {"plugins", "long_id.h5", INPUT, "/plugins/kernel/id", "longer than 63",
     .file = {ATTR_STR("/plugins/kernel", "id", LONG_ID)}},
    {"empty_plugin_id", "empty_id.h5", INPUT, "/plugins/rheology/id = \"\"", "required",
     .edit = edit_empty_id},
    /* a required string is non-empty: an empty contact id would drop the law silently */
    {"empty_strings", "empty_contact_id.h5", INPUT, "/plugins/contact/id = \"\"",
     "must not be empty", .file = {NEW_GROUP("/plugins/contact"), ATTR_STR("/plugins/contact", "id", "")}},
    {"empty_strings", "empty_gauge_name.h5", INPUT, "/probes/height/name[0] = \"\"",
     "must not be empty", .file = {{.op = E_DSET, .path = "/probes/height/name", .type = T_STR,
                                    .dims = {1}, .s = ""}}},
    /* a NUL is padding only when nothing but padding follows it */
    {"nul_strings", "nul_integrator.h5", INPUT, "/parameters/integrator = \"verlet\\0junk\" holds a NUL",
     "nothing but padding may follow a NUL",
     .file = {ATTR_STRN("/parameters", "integrator", "verlet\0junk")}},
    {"nul_strings", "nul_eos_id.h5", INPUT, "/plugins/eos/id = \"tait\\0\\x01\"", "NUL",
     .file = {ATTR_STRN("/plugins/eos", "id", "tait\0\1")}},
    {"nul_strings", "nul_plugin_param.h5", INPUT, "/plugins/eos/mode = \"a\\0b\"", "NUL",
     .file = {ATTR_STRN("/plugins/eos", "mode", "a\0b")}},
    {"nul_strings", "nul_title.h5", INPUT, "/title = \"\\0title\"", "NUL",
     .file = {ATTR_STRN("/", "title", "\0title")}},
    {"nul_strings", "nul_probe_name.h5", INPUT, "/probes/pressure/name[0] = \"p\\0 1\"", "NUL",
     .file = {{.op = E_DSET, .path = "/probes/pressure/name", .type = T_STR, .dims = {2},
               .s = "p\0 1", .slen = 4}}},
    {"nul_strings", "nul_body_motion.h5", INPUT, "/bodies/1/motion = \"free\\0imposed\"", "NUL",
     .edit = bodyform, .file = {ATTR_STRN("/bodies/1", "motion", "free\0imposed")}},
    {"nul_strings", "nul_body_name.h5", INPUT, "/bodies/1/name = \"b\\0\\0c\"", "NUL",
     .edit = bodyform, .file = {ATTR_STRN("/bodies/1", "name", "b\0\0c")}},
    /* a long value is shown elided in its middle, with its length, before the reason */
    {"long_values", "long_integrator.h5", INPUT, "/parameters/integrator = \"xxx",
     "xxx\" (3000 bytes): must be one of symplectic/verlet",
     .file = {ATTR_STR("/parameters", "integrator", LONG_VALUE)}},
    {"long_values", "long_id_3000.h5", INPUT, "/plugins/kernel/id = \"xxx",
     "xxx\" (3000 bytes): longer than 63 characters", .file = {ATTR_STR("/plugins/kernel", "id", LONG_VALUE)}},
    /* nothing but the file's own objects, each under one name; the links are not followed
     * (the external link's file does not exist) */
    {"links", "soft_link.h5", INPUT, "/particles/x is a soft link to /particles/y",
     "sph2d reads only objects stored in the file itself",
     .file = {DEL_LINK("/particles/x"), SOFT_LINK("/particles/x", "/particles/y")}},
    {"links", "external_link.h5", INPUT, "/particles/x is an external link to /x in no-such-file.h5",
     "checksums cover its own bytes",
     .file = {DEL_LINK("/particles/x"), EXT_LINK("/particles/x", "no-such-file.h5", "/x")}},
    {"links", "hard_link.h5", INPUT, "/extra is one of the 2 names (hard links) of one object",
     "each under one name", .file = {HARD_LINK("/extra", "/particles/x")}},
    {"links", "hard_link_group.h5", INPUT, "/plugins is one of the 2 names", NULL,
     .file = {HARD_LINK("/plugins/again", "/plugins")}},
    /* values */
    {"nan_x", "nan_x.h5", INPUT, "/particles/x[3] = nan", "must be finite", .edit = edit_nan_x},
    {"inf_vx", "inf_vx.h5", INPUT, "/particles/vx[5] = inf", "must be finite", .edit = edit_inf_vx},
    {"mass", "neg_mass.h5", INPUT, "/particles/mass[17] = -1: must be > 0", NULL,
     .edit = edit_neg_mass},
    {"mass", "zero_mass.h5", INPUT, "/particles/mass[2] = 0: must be > 0", NULL,
     .edit = edit_zero_mass},
    {"rho", "zero_rho.h5", INPUT, "/particles/rho[2] = 0: must be > 0", NULL,
     .edit = edit_zero_rho},
    {"h_dx", "neg_h.h5", INPUT, "/parameters/h = -1: must be > 0", NULL, .edit = edit_h},
    {"h_dx", "zero_dx.h5", INPUT, "/parameters/dx = 0: must be > 0", NULL, .edit = edit_dx},
    {"outside_domain", "outside.h5", INPUT,
     "/particles/x[3] = 5.2: outside the domain, /parameters/domain_xmin, domain_xmax = 0, 1", NULL,
     .edit = edit_outside},
    {"outside_domain", "outside_y.h5", INPUT,
     "/particles/y[20] = -0.25: outside the domain, /parameters/domain_ymin, domain_ymax = 0, 1", NULL,
     .edit = edit_outside_y},
    {"outside_domain", "bad_domain.h5", INPUT, "/parameters/domain_ymin, domain_ymax = 2, 1",
     "the first must be < the second", .edit = edit_domain},
    {"kind_values", "kind2.h5", INPUT, "/particles/kind[4] = 2", "0 (fluid) or 1 (boundary)",
     .edit = edit_kind},
    /* a wide integer type must be range-checked before it is narrowed to uint8 */
    {"kind_values", "kind257.h5", INPUT, "/particles/kind[7] = 257", NULL,
     .file = {DSET_POKE("/particles/kind", T_I32, NP, 0, 7, 257),
              DSET("/particles/motion", T_I32, NP, -1)}},
    {"probes", "probe_out.h5", INPUT, "/probes/pressure/x[1] = 1.5", "outside the domain, /parameters/domain_xmin, domain_xmax = 0, 1",
     .edit = edit_probe},
    {"probes", "gauge.h5", INPUT, "/probes/height/y0[0], y1[0] = 0.9, 0.9", "y0 must be < y1",
     .edit = edit_gauge},
    {"probes", "probe_names.h5", INPUT, "missing dataset /probes/height/name", NULL,
     .file = {DEL_LINK("/probes/height/name")}},
    {"probes", "probe_len.h5", INPUT, "/probes/pressure/y has 3 values, /probes/pressure/x has 2",
     NULL, .file = {{.op = E_DSET, .path = "/probes/pressure/y", .type = T_F64, .dims = {3},
                     .vals = (const double[]){0.1, 0.2, 0.3}}}},
    {"probes", "probe_support.h5", INPUT, "/probes/pressure/support[1] = 0.5", "must be in [1, 4]",
     .edit = edit_support},
    {"probes", "probe_support_big.h5", INPUT, "/probes/pressure/support[0] = 4.5", "must be in [1, 4]",
     .edit = edit_support_big},
    {"probes", "probe_support_len.h5", INPUT,
     "/probes/pressure/support has 3 values, /probes/pressure/x has 2", NULL,
     .file = {{.op = E_DSET, .path = "/probes/pressure/support", .type = T_F64, .dims = {3},
               .vals = (const double[]){1.0, 1.0, 1.0}}}},
    {"probes", "probe_support_type.h5", INPUT, "/probes/pressure/support has type", "float64",
     .file = {{.op = E_DSET, .path = "/probes/pressure/support", .type = T_STR, .dims = {2},
               .s = "ab"}}},
    {"motions", "motion_index.h5", INPUT, "/particles/motion[19] = 3",
     "index of a group of /motions", .edit = edit_motion_index},
    {"motions", "motion_fluid.h5", INPUT, "/particles/motion[0] = 0", "only boundary particles",
     .edit = edit_motion_fluid},
    {"motions", "motion_time.h5", INPUT, "/motions/0/t[2] = 0.5", "must be > t[1] = 0.5",
     .edit = edit_motion_time},
    {"motions", "motion_nan.h5", INPUT, "/motions/0/vy[1] = nan", "finite",
     .edit = edit_motion_nan},
    {"motions", "motion_name.h5", INPUT, "/motions/7", "named 0 to 1",
     .file = {NEW_GROUP("/motions/7")}},
    {"motions", "motion_cx.h5", INPUT, "missing attribute /motions/0/cx", NULL,
     .file = {DEL_ATTR("/motions/0", "cx")}},
    {"motions", "motion_unknown.h5", INPUT, "unknown dataset /motions/0/omgea", NULL,
     .file = {DSET("/motions/0/omgea", T_F64, 3, 0)}},
    {"motions", "motion_motion_neg.h5", INPUT, "/particles/motion[16] = -5", NULL,
     .file = {DSET_POKE("/particles/motion", T_I32, NP, -1, NF, -5)}},
    {"bodies", "body_empty.h5", INPUT, "/bodies/1 has no particles", "/particles/body",
     .edit = edit_body_empty},
    {"bodies", "body_mass.h5", INPUT, "/bodies/1/mass = 0", "must be > 0 for a free body",
     .edit = edit_body_mass},
    {"bodies", "body_inertia.h5", INPUT, "/bodies/1/inertia = -1", "must be > 0", .edit = edit_body_inertia},
    {"bodies", "body_outline.h5", INPUT, "/bodies/1/outline_x, outline_y do not enclose the body's particle 19",
     NULL, .edit = edit_body_outline},
    {"bodies", "body_order.h5", INPUT, "/bodies/0/t[1] = 0", "must be > t[0] = 0", .edit = edit_body_order},
    {"bodies", "body_cover.h5", INPUT, "/bodies/0/t spans [0, 0.8] s", "must cover the run",
     .edit = edit_body_cover},
    {"bodies", "body_cubic.h5", INPUT, "/bodies/0/t has 2 values", "cubic interpolation needs at least 3",
     .edit = edit_body_cubic},
    {"bodies", "body_probe.h5", INPUT, "/probes/pressure/body[0] = 2", "index of a group of /bodies",
     .edit = edit_body_probe},
    {"bodies", "body_fluid.h5", INPUT, "/particles/body[3] = 1", "only boundary particles",
     .edit = edit_body_fluid},
    {"bodies", "body_unknown.h5", INPUT, "unknown attribute /bodies/1/mas", NULL, .edit = bodyform,
     .file = {ATTR("/bodies/1", "mas", T_F64, 1.0)}},
    {"bodies", "body_motion.h5", INPUT, "/bodies/1/motion = \"fre\"", "one of imposed, free",
     .edit = bodyform, .file = {ATTR_STR("/bodies/1", "motion", "fre")}},
    {"bodies", "body_free_series.h5", INPUT, "/bodies/1/t: a free body has no motion series", NULL,
     .edit = bodyform, .file = {DSET("/bodies/1/t", T_F64, 3, 0)}},
    {"bodies", "body_imposed_v.h5", INPUT, "/bodies/0/vx: only a free body has it", NULL,
     .edit = bodyform, .file = {ATTR("/bodies/0", "vx", T_F64, 1.0)}},
    {"bodies", "body_missing_mass.h5", INPUT, "missing attribute /bodies/1/mass", NULL,
     .edit = bodyform, .file = {DEL_ATTR("/bodies/1", "mass")}},
    {"bodies", "body_both.h5", INPUT, "both /motions and /bodies", NULL, .edit = bodyform,
     .file = {NEW_GROUP("/motions")}},
};
#define N_BAD_INPUTS (sizeof bad_inputs / sizeof bad_inputs[0])

/* Every row of bad_inputs whose test is *state, in order. */
static void test_bad_inputs(void **state)
{
    const char *test = *state;
    size_t ran = 0;
    for (size_t k = 0; k < N_BAD_INPUTS; k++) {
        const bad_input *b = &bad_inputs[k];
        if (strcmp(b->test, test) != 0)
            continue;
        char path[4096];
        good_file(path, sizeof path, b->tag, b->edit);
        for (size_t j = 0; j < sizeof b->file / sizeof b->file[0]; j++)
            apply_edit(path, &b->file[j]);
        expect_error(path, b->code, b->s1, b->s2);
        ran++;
    }
    assert_true(ran > 0);
}

static void test_check_in_memory(void **state)
{
    (void)state;
    sph2d_case c;
    make_case(&c);
    sph2d_error e = {0};
    c.params.integrator = 5;
    assert_int_equal(sph2d_case_check(&c, NULL, &e), SPH2D_ERR_INPUT);
    assert_non_null(strstr(e.message, "case: /parameters"));
    assert_non_null(strstr(e.message, "integrator"));
    c.params.integrator = 0;
    sph2d_error_clear(&e);
    c.params.boundary_model = 2;
    assert_int_equal(sph2d_case_check(&c, NULL, &e), SPH2D_ERR_INPUT);
    assert_non_null(strstr(e.message, "boundary_model"));
    c.params.boundary_model = 0;
    sph2d_error_clear(&e);
    c.bodies[0].n = 0;
    assert_int_equal(sph2d_case_check(&c, "mem", &e), SPH2D_ERR_INPUT);
    assert_non_null(strstr(e.message, "mem: /motions/0/t has 0 values"));
    c.bodies[0].n = 3;
    sph2d_error_clear(&e);
    sph2d_case_free(&c);
    assert_int_equal(sph2d_case_init(&c), SPH2D_OK);
    assert_int_equal(sph2d_case_check(&c, "empty", &e), SPH2D_ERR_INPUT); /* h, dx = 0 */
    sph2d_case_free(&c);
    assert_int_equal(sph2d_case_check(NULL, "x", NULL), SPH2D_ERR_INPUT);
}

/* ------------------------------------------------------------------ damaged files */

static void test_random_bytes(void **state)
{
    (void)state;
    char path[4096];
    tmp_path(path, sizeof path, "random.h5");
    unsigned char buf[4096];
    uint32_t s = 12345u;
    for (size_t i = 0; i < sizeof buf; i++) {
        s ^= s << 13;
        s ^= s >> 17;
        s ^= s << 5;
        buf[i] = (unsigned char)s;
    }
    spill(path, buf, sizeof buf);
    expect_error(path, SPH2D_ERR_INPUT, "not an HDF5 file", NULL);
    /* the same bytes behind a valid HDF5 signature get past the first test */
    memcpy(buf, "\211HDF\r\n\032\n", 8);
    spill(path, buf, sizeof buf);
    sph2d_case c;
    sph2d_error e = {0};
    assert_int_not_equal(sph2d_case_read(path, &c, &e), SPH2D_OK);
    assert_true(strlen(e.message) > 0);
    spill(path, "", 0);
    sph2d_error_clear(&e);
    assert_int_equal(sph2d_case_read(path, &c, &e), SPH2D_ERR_INPUT);
}

static void test_truncated(void **state)
{
    (void)state;
    char path[4096], cut[4096];
    good_file(path, sizeof path, "full.h5", NULL);
    tmp_path(cut, sizeof cut, "truncated.h5");
    size_t len;
    char *bytes = slurp(path, &len);
    const size_t lens[] = {len / 2, len / 4, 3 * len / 4, len - 1, 100, 8};
    for (size_t k = 0; k < sizeof lens / sizeof lens[0]; k++) {
        spill(cut, bytes, lens[k]);
        sph2d_case c;
        sph2d_error e = {0};
        int rc = sph2d_case_read(cut, &c, &e);
        assert_int_not_equal(rc, SPH2D_OK);
        assert_true(strlen(e.message) > 0);
        assert_null(c.x);
    }
    free(bytes);
}

/* A case file as format 1 wrote it: the default HDF5 format (superblock 0, no checksums),
 * contiguous datasets and variable-length strings. */
static void legacy_file(const char *from, const char *path)
{
    hid_t src = H5Fopen(from, H5F_ACC_RDONLY, H5P_DEFAULT);
    hid_t dst = H5Fcreate(path, H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
    assert_true(src >= 0 && dst >= 0);
    const char *groups[] = {"particles", "parameters", "plugins", "motions", "probes"};
    for (size_t k = 0; k < sizeof groups / sizeof groups[0]; k++)
        assert_true(H5Ocopy(src, groups[k], dst, groups[k], H5P_DEFAULT, H5P_DEFAULT) >= 0);
    int64_t one = 1;
    put_attr(dst, ".", "format_version", H5T_NATIVE_INT64, 0, &one);
    hid_t vs = H5Tcopy(H5T_C_S1);
    H5Tset_size(vs, H5T_VARIABLE);
    H5Tset_cset(vs, H5T_CSET_UTF8);
    const char *title = "io test case";
    put_attr(dst, ".", "title", vs, 0, &title);
    put_attr(dst, "plugins/eos", "id", vs, 0, &(const char *){"tait"});
    H5Tclose(vs);
    double x[NP];
    hid_t g = H5Gopen2(dst, "particles", H5P_DEFAULT);
    hid_t d = H5Dopen2(g, "x", H5P_DEFAULT);
    assert_true(H5Dread(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, x) >= 0);
    H5Dclose(d);
    hsize_t n = NP;
    put_dset_as(g, "x", H5T_NATIVE_DOUBLE, 1, &n, x, 0);
    H5Gclose(g);
    H5Fclose(dst);
    H5Fclose(src);
}

/* A format 1 file is refused with the way out; `sph2d convert`'s function rewrites it, and
 * the rewritten case reads back as the original. */
static void test_legacy_convert(void **state)
{
    (void)state;
    char good[4096], old[4096], conv[4096];
    good_file(good, sizeof good, "legacy_src.h5", NULL);
    tmp_path(old, sizeof old, "legacy.h5");
    tmp_path(conv, sizeof conv, "legacy_converted.h5");
    legacy_file(good, old);
    expect_error(old, SPH2D_ERR_INPUT, "written without checksums (HDF5 superblock version 0)",
                 "`sph2d convert");
    sph2d_error e = {0};
    assert_ok(sph2d_case_convert(old, conv, &e), "sph2d_case_convert", &e);
    sph2d_case a, b;
    read_case(good, &a);
    read_case(conv, &b);
    assert_string_equal(b.title, a.title);
    assert_int_equal(b.n, a.n);
    for (size_t i = 0; i < a.n; i++)
        assert_true(a.x[i] == b.x[i] && a.y[i] == b.y[i] && a.rho[i] == b.rho[i] &&
                    a.kind[i] == b.kind[i] && a.body[i] == b.body[i]);
    assert_string_equal(b.eos.id, "tait");
    assert_int_equal(b.n_bodies, a.n_bodies);
    assert_int_equal(b.probes.n_pressure, 2);
    assert_string_equal(b.probes.pname[1], "P2 (wall)");
    sph2d_case_free(&a);
    sph2d_case_free(&b);
    assert_ok(sph2d_case_convert(conv, old, &e), "sph2d_case_convert again", &e); /* 2 -> 2 */
    /* onto itself: refused, the file untouched */
    assert_int_equal(sph2d_case_convert(old, old, &e), SPH2D_ERR_INPUT);
    assert_non_null(strstr(e.message, "onto itself"));
    read_case(old, &a);
    sph2d_case_free(&a);
    /* a file that is no case at all stays an error */
    spill(conv, "hello", 5);
    assert_int_equal(sph2d_case_convert(conv, good, &e), SPH2D_ERR_INPUT);
}

/* Bytes changed inside the metadata of a format 2 file: every read ends in an error (or,
 * where a byte is not used, a case), never in a crash. */
static void test_damaged_bytes(void **state)
{
    (void)state;
    char path[4096], bad[4096];
    good_file(path, sizeof path, "damage_src.h5", NULL);
    tmp_path(bad, sizeof bad, "damaged.h5");
    size_t len;
    unsigned char *bytes = (unsigned char *)slurp(path, &len);
    int refused = 0, tries = 0;
    for (size_t off = 0; off < len; off += 7, tries++) {
        bytes[off] ^= 0x5a;
        spill(bad, bytes, len);
        bytes[off] ^= 0x5a;
        sph2d_case c;
        sph2d_error e = {0};
        int rc = sph2d_case_read(bad, &c, &e);
        if (rc != SPH2D_OK) {
            assert_int_equal(rc, SPH2D_ERR_INPUT);
            assert_non_null(strstr(e.message, bad));
            refused++;
        } else {
            sph2d_case_free(&c);
        }
    }
    /* the checksums cover the metadata and the data: nearly every change is refused */
    if (refused < tries * 9 / 10)
        print_message("%d of %d damaged files refused\n", refused, tries);
    assert_true(refused >= tries * 9 / 10);
    free(bytes);
}

/* The files `make fuzz` found (core/tests/damaged/): each is refused with a message naming
 * it, and leaves nothing of ours open. */
static void test_fuzz_findings(void **state)
{
    (void)state;
    const char *dir = SPH2D_TEST_DATA "/damaged";
    DIR *d = opendir(dir);
    assert_non_null(d);
    int files = 0;
    struct dirent *ent;
    while ((ent = readdir(d)) != NULL) {
        if (ent->d_name[0] == '.')
            continue;
        char path[4096];
        snprintf(path, sizeof path, "%s/%s", dir, ent->d_name);
        sph2d_case c;
        sph2d_error e = {0};
        int rc = sph2d_case_read(path, &c, &e);
        if (rc != SPH2D_ERR_INPUT)
            print_message("%s: status %d, %s\n", path, rc, e.message);
        assert_int_equal(rc, SPH2D_ERR_INPUT);
        assert_non_null(strstr(e.message, path));
        assert_null(c.x);
        files++;
    }
    closedir(d);
    assert_true(files >= 1);
}

/* ------------------------------------------------------------------ output files */

/* The state write_frames writes as frame k. */
enum { COL_X, COL_Y, COL_VX, COL_VY, COL_RHO, COL_P, NCOL };
static const char *const col_names[NCOL] = {"x", "y", "vx", "vy", "rho", "p"};
typedef struct frame_state {
    double col[NCOL][NP];
    uint8_t kind[NP];
} frame_state;

static void state_arrays(double k, frame_state *s)
{
    for (size_t i = 0; i < NP; i++) {
        s->col[COL_X][i] = 0.01 * (double)i + k;
        s->col[COL_Y][i] = 0.02 * (double)i;
        s->col[COL_VX][i] = k;
        s->col[COL_VY][i] = -k;
        s->col[COL_RHO][i] = 1000 + k;
        s->col[COL_P][i] = 100 * k + (double)i;
        s->kind[i] = i >= NF;
    }
}

/* Column col of frame k of output file f holds what write_frames wrote. */
static void assert_frame_column(hid_t f, int k, int col)
{
    frame_state s;
    state_arrays(k, &s);
    char name[64];
    snprintf(name, sizeof name, "/frames/%06d/%s", k, col_names[col]);
    double v[NP];
    get_doubles(f, name, v);
    assert_memory_equal(v, s.col[col], sizeof v);
}

static void xdmf_path(const char *h5, char *buf, size_t size)
{
    size_t len = strlen(h5);
    if (len > 3 && strcmp(h5 + len - 3, ".h5") == 0)
        snprintf(buf, size, "%.*s.xdmf", (int)(len - 3), h5);
    else
        snprintf(buf, size, "%s.xdmf", h5);
}

static void fresh(const char *path)
{
    char x[4200];
    remove(path);
    xdmf_path(path, x, sizeof x);
    remove(x);
}

static sph2d_provenance make_prov(const sph2d_case *c)
{
    sph2d_provenance prov;
    memset(&prov, 0, sizeof prov);
    prov.case_path = "case.h5";
    prov.threads = 3;
    prov.n_plugins = 3;
    prov.plugins[0] = (sph2d_provenance_plugin){"kernel", "wendland", "1.0.0", "k.so", c->kernel.params};
    prov.plugins[1] = (sph2d_provenance_plugin){"eos", "tait", "1.1.0", "e.so", c->eos.params};
    prov.plugins[2] = (sph2d_provenance_plugin){"rheology", "artificial", "1.0.0", NULL,
                                                c->rheology.params};
    return prov;
}

/* A new output file of case c at tag's path (an older one and its sidecar removed first). */
static sph2d_output *new_output(char *path, size_t size, const char *tag, const sph2d_case *c,
                                const sph2d_provenance *prov)
{
    tmp_path(path, size, tag);
    fresh(path);
    sph2d_output *o = NULL;
    sph2d_error e = {0};
    assert_ok(sph2d_output_open(path, 0, c, prov, &o, &e), "sph2d_output_open", &e);
    assert_non_null(o);
    return o;
}

static void write_frames(sph2d_output *o, int nframes, int nsamples_per_frame, int64_t *step)
{
    frame_state fs;
    sph2d_error e = {0};
    for (int f = 0; f < nframes; f++) {
        state_arrays(f, &fs);
        assert_ok(sph2d_output_frame(o, 0.1 * f, *step, NP, fs.col[COL_X], fs.col[COL_Y],
                                     fs.col[COL_VX], fs.col[COL_VY], fs.col[COL_RHO],
                                     fs.col[COL_P], fs.kind, &e),
                  "sph2d_output_frame", &e);
        for (int s = 0; s < nsamples_per_frame; s++) {
            sph2d_diagnostics d = {0.1 * f + 0.01 * s, *step, 1e-4, 1, 2, 3, 160, 0.5, 0, 0, 0, 0};
            double pr[2] = {100.0 * f + s, NAN};
            double h[1] = {0.25};
            assert_int_equal(sph2d_output_sample(o, &d, pr, h, NULL, &e), SPH2D_OK);
            (*step)++;
        }
    }
}

/* An output file a test writes. */
typedef struct out_run {
    char path[4096];
    sph2d_case c; /* make_case's case, freed by the test */
    sph2d_output *o;
    int64_t step; /* the next step */
    sph2d_error e;
} out_run;

/* A new output of make_case's case at tag's path (with provenance when with_prov) holding
 * nframes frames of nsamples samples each. */
static void out_start(out_run *r, const char *tag, int with_prov, int nframes, int nsamples)
{
    memset(r, 0, sizeof *r);
    make_case(&r->c);
    sph2d_provenance prov = make_prov(&r->c);
    r->o = new_output(r->path, sizeof r->path, tag, &r->c, with_prov ? &prov : NULL);
    write_frames(r->o, nframes, nsamples, &r->step);
}

static void test_output_complete(void **state)
{
    (void)state;
    out_run r;
    out_start(&r, "out.h5", 1, 3, 4);
    /* two samples after the last frame: close must write them */
    sph2d_diagnostics d = {0.35, r.step, 1e-4, 1, 2, 3, 160, 0.5, 0, 0, 0, 0};
    assert_int_equal(sph2d_output_sample(r.o, &d, NULL, NULL, NULL, &r.e), SPH2D_OK);
    assert_int_equal(sph2d_output_sample(r.o, &d, NULL, NULL, NULL, &r.e), SPH2D_OK);
    assert_int_equal(sph2d_output_close(r.o, SPH2D_OK, NULL, 123, 4.5, &r.e), SPH2D_OK);
    sph2d_case_free(&r.c);

    hid_t f = H5Fopen(r.path, H5F_ACC_RDONLY, H5P_DEFAULT);
    assert_true(f >= 0);
    /* status, frames, provenance */
    const struct {
        const char *obj, *name, *want;
    } strs[] = {{".", "status", "completed"}, {".", "message", ""},
                {"/frames/000002/kind", "units", "1"}, {"/provenance", "abi_version", ABI_TEXT},
                {"/provenance", "sph2d_version", SPH2D_VERSION},
                {"/provenance", "case_file", "case.h5"}, {"/provenance/plugins/eos", "id", "tait"},
                {"/provenance", "pair_loop", sph2d_pair_loop_build()},
                {"/provenance/plugins/eos", "version", "1.1.0"},
                {"/provenance/plugins/rheology", "mode", "classic"},
                {"/provenance/parameters", "units:h", "m"},
                {"/provenance/parameters", "integrator", "verlet"}};
    for (size_t k = 0; k < sizeof strs / sizeof strs[0]; k++)
        assert_attr_string(f, strs[k].obj, strs[k].name, strs[k].want);
    static const struct {
        const char *obj, *name;
        double want;
    } nums[] = {{".", "format_version", SPH2D_OUTPUT_FORMAT_VERSION}, {"/frames/000002", "step", 8},
                {"/provenance", "threads", 3}, {"/provenance", "steps", 123},
                {"/provenance", "wall_time_s", 4.5},
                {"/provenance/plugins/eos", "c0", 10}, {"/provenance/parameters", "h", 0.13}};
    for (size_t k = 0; k < sizeof nums / sizeof nums[0]; k++)
        assert_attr_double(f, nums[k].obj, nums[k].name, nums[k].want);
    assert_true(fabs(get_attr_double(f, "/frames/000002", "time") - 0.2) < 1e-15);
    char s[256];
    get_attr_string(f, "/provenance", "git_revision", s, sizeof s);
    assert_true(strlen(s) > 0);
    get_attr_string(f, "/provenance", "started_utc", s, sizeof s);
    assert_int_equal(strlen(s), 20);
    assert_int_equal(s[10], 'T');
    /* frames */
    assert_true(H5Lexists(f, "/frames/000002", H5P_DEFAULT) > 0);
    assert_frame_column(f, 2, COL_X);
    assert_frame_column(f, 2, COL_P);
    frame_state fs;
    state_arrays(2, &fs);
    uint8_t kb[NP];
    get_ints(f, "/frames/000002/kind", 1, H5T_SGN_NONE, H5T_NATIVE_UINT8, kb);
    assert_memory_equal(kb, fs.kind, NP);
    assert_true(H5Lexists(f, "/frames/000003", H5P_DEFAULT) == 0);
    /* series: 3 x 4 + 2 samples */
    static const struct {
        const char *name;
        int rank;
        hsize_t d0, d1;
    } shapes[] = {{"/series/diagnostics/time", 1, 14, 0}, {"/series/probes/pressure", 2, 14, 2},
                  {"/series/probes/height", 2, 14, 1}, {"/series/probes/time", 1, 14, 0},
                  {"/series/probes/pressure_x", 1, 2, 0}, {"/series/probes/height_name", 1, 1, 0},
                  {"/series/probes/pressure_support", 1, 2, 0}};
    for (size_t k = 0; k < sizeof shapes / sizeof shapes[0]; k++)
        assert_dims(f, shapes[k].name, shapes[k].rank, shapes[k].d0, shapes[k].d1);
    /* the probes' reach is copied from the case */
    double sup[2] = {0, 0};
    hid_t ds = H5Dopen2(f, "/series/probes/pressure_support", H5P_DEFAULT);
    assert_true(ds >= 0);
    assert_true(H5Dread(ds, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, sup) >= 0);
    H5Dclose(ds);
    assert_true(sup[0] == 1.0 && sup[1] == 2.0);
    const char *cols[] = {"step", "dt", "ekin", "epot", "eint", "mass", "vmax"};
    for (int k = 0; k < 7; k++) {
        char name[64];
        snprintf(name, sizeof name, "/series/diagnostics/%s", cols[k]);
        assert_dims(f, name, 1, 14, 0);
        get_attr_string(f, name, "units", s, sizeof s);
        get_attr_string(f, name, "description", s, sizeof s);
        assert_true(strlen(s) > 0);
    }
    int64_t steps[14];
    get_ints(f, "/series/diagnostics/step", 8, H5T_SGN_2, H5T_NATIVE_INT64, steps);
    for (int k = 0; k < 12; k++)
        assert_int_equal(steps[k], k);
    assert_int_equal(steps[13], 12);
    double pr[28];
    get_doubles(f, "/series/probes/pressure", pr);
    assert_true(pr[2 * 5] == 101.0); /* frame 1, sample 1 */
    assert_true(isnan(pr[2 * 5 + 1]));
    assert_true(isnan(pr[2 * 13])); /* NULL pressure: NaN row */
    H5Fclose(f);

    /* XDMF sidecar */
    char xp[4200];
    xdmf_path(r.path, xp, sizeof xp);
    size_t len;
    char *xml = slurp(xp, &len);
    assert_contains(xml, (const char *const[]){"out.h5:/frames/000000/x", "out.h5:/frames/000002/y",
                                               "out.h5:/frames/000002/kind", "Polyvertex",
                                               "<Time Value=\"0.1\"/>", "NumberOfElements=\"24\"",
                                               "CollectionType=\"Temporal\"", NULL});
    assert_null(strstr(xml, "000003"));
    assert_null(strstr(xml, "/tests/tmp/")); /* relative to the xdmf's folder */
    free(xml);
    char tmpx[4300];
    snprintf(tmpx, sizeof tmpx, "%s.tmp", xp);
    struct stat st;
    assert_int_not_equal(stat(tmpx, &st), 0);
}

static void test_output_exists(void **state)
{
    (void)state;
    out_run r;
    out_start(&r, "exists.h5", 0, 2, 1);
    assert_int_equal(sph2d_output_close(r.o, SPH2D_OK, "", r.step, 1, &r.e), SPH2D_OK);
    r.o = NULL;
    assert_int_equal(sph2d_output_open(r.path, 0, &r.c, NULL, &r.o, &r.e), SPH2D_ERR_INPUT);
    assert_null(r.o);
    assert_non_null(strstr(r.e.message, "exists"));
    assert_non_null(strstr(r.e.message, r.path));
    /* the refused open did not touch the file */
    hid_t f = H5Fopen(r.path, H5F_ACC_RDONLY, H5P_DEFAULT);
    assert_true(H5Lexists(f, "/frames/000001", H5P_DEFAULT) > 0);
    H5Fclose(f);
    /* with overwrite: a run that ends before its first frame leaves the old file as it was */
    sph2d_error_clear(&r.e);
    assert_int_equal(sph2d_output_open(r.path, 1, &r.c, NULL, &r.o, &r.e), SPH2D_OK);
    assert_int_equal(
        sph2d_output_close(r.o, SPH2D_ERR_INTERRUPTED, "interrupted by SIGINT", 0, 0, &r.e),
        SPH2D_OK);
    assert_file_attr(r.path, ".", "status", "completed");
    f = H5Fopen(r.path, H5F_ACC_RDONLY, H5P_DEFAULT);
    assert_true(H5Lexists(f, "/frames/000001", H5P_DEFAULT) > 0);
    H5Fclose(f);
    /* and one with a frame replaces it, sidecar too */
    assert_int_equal(sph2d_output_open(r.path, 1, &r.c, NULL, &r.o, &r.e), SPH2D_OK);
    int64_t step = 0;
    write_frames(r.o, 1, 1, &step);
    assert_int_equal(
        sph2d_output_close(r.o, SPH2D_ERR_INTERRUPTED, "interrupted by SIGINT", 0, 0, &r.e),
        SPH2D_OK);
    f = H5Fopen(r.path, H5F_ACC_RDONLY, H5P_DEFAULT);
    assert_attr_string(f, ".", "status", "interrupted");
    assert_true(H5Lexists(f, "/frames/000000", H5P_DEFAULT) > 0);
    assert_true(H5Lexists(f, "/frames/000001", H5P_DEFAULT) == 0); /* really replaced */
    H5Fclose(f);
    char xp[4200];
    xdmf_path(r.path, xp, sizeof xp);
    size_t len;
    char *xml = slurp(xp, &len); /* the old sidecar's frames are gone too */
    assert_non_null(strstr(xml, "/frames/000000/"));
    assert_null(strstr(xml, "/frames/000001/"));
    free(xml);
    /* an unwritable place: an I/O error, nothing leaked */
    sph2d_error_clear(&r.e);
    assert_int_equal(sph2d_output_open("/nonexistent-dir/out.h5", 0, &r.c, NULL, &r.o, &r.e),
                     SPH2D_ERR_IO);
    assert_null(r.o);
    assert_non_null(strstr(r.e.message, "/nonexistent-dir/out.h5: cannot create"));
    sph2d_error_clear(&r.e);
    assert_int_equal(sph2d_case_write("/nonexistent-dir/case.h5", &r.c, &r.e), SPH2D_ERR_IO);
    assert_non_null(strstr(r.e.message, "cannot create"));
    sph2d_case_free(&r.c);
}

/* An output being written is locked: another open of it, overwrite or not, is refused
 * before it touches anything; and only regular files are replaced. */
static void test_output_locked(void **state)
{
    (void)state;
    out_run r;
    out_start(&r, "locked.h5", 0, 1, 1);
    sph2d_output *other = NULL;
    sph2d_error e = {0};
    assert_int_equal(sph2d_output_open(r.path, 1, &r.c, NULL, &other, &e), SPH2D_ERR_INPUT);
    assert_null(other);
    assert_non_null(strstr(e.message, "being written by another sph2d run"));
    write_frames(r.o, 1, 1, &r.step); /* the first run goes on undisturbed */
    assert_int_equal(sph2d_output_close(r.o, SPH2D_OK, "", r.step, 1, &r.e), SPH2D_OK);
    hid_t f = H5Fopen(r.path, H5F_ACC_RDONLY, H5P_DEFAULT);
    assert_true(H5Lexists(f, "/frames/000001", H5P_DEFAULT) > 0);
    H5Fclose(f);
    sph2d_error_clear(&e);
    assert_int_equal(sph2d_output_open(r.path, 1, &r.c, NULL, &other, &e), SPH2D_OK);
    assert_int_equal(sph2d_output_close(other, SPH2D_ERR_IO, "", 0, 0, &e), SPH2D_OK);
    /* a FIFO is neither opened (it would block) nor replaced, by an output or a case */
    char fifo[4096];
    tmp_path(fifo, sizeof fifo, "fifo.h5");
    remove(fifo);
    assert_int_equal(mkfifo(fifo, 0600), 0);
    sph2d_error_clear(&e);
    assert_int_equal(sph2d_output_open(fifo, 1, &r.c, NULL, &other, &e), SPH2D_ERR_INPUT);
    assert_non_null(strstr(e.message, "is a FIFO"));
    sph2d_error_clear(&e);
    assert_int_equal(sph2d_case_write(fifo, &r.c, &e), SPH2D_ERR_INPUT);
    struct stat st;
    assert_int_equal(lstat(fifo, &st), 0);
    assert_true(S_ISFIFO(st.st_mode));
    remove(fifo);
    sph2d_case_free(&r.c);
}

static void test_output_unstable(void **state)
{
    (void)state;
    out_run r;
    out_start(&r, "unstable.h5", 1, 2, 3);
    /* a failed frame (wrong particle count) must not spoil the file or the close */
    double x[NP] = {0};
    uint8_t k[NP] = {0};
    assert_int_not_equal(sph2d_output_frame(r.o, 9, 9, NP - 1, x, x, x, x, x, x, k, &r.e),
                         SPH2D_OK);
    assert_int_not_equal(sph2d_output_frame(r.o, 9, 9, NP, x, NULL, x, x, x, x, k, &r.e), SPH2D_OK);
    sph2d_error_clear(&r.e);
    const char *msg = "step 6, t = 0.105 s: particle 3 left the domain";
    assert_int_equal(sph2d_output_close(r.o, SPH2D_ERR_UNSTABLE, msg, 6, 0.2, &r.e), SPH2D_OK);
    hid_t f = H5Fopen(r.path, H5F_ACC_RDONLY, H5P_DEFAULT);
    assert_attr_string(f, ".", "status", "unstable");
    assert_attr_string(f, ".", "message", msg);
    assert_frame_column(f, 1, COL_RHO);
    assert_true(H5Lexists(f, "/frames/000002", H5P_DEFAULT) == 0);
    assert_dims(f, "/series/diagnostics/vmax", 1, 6, 0);
    H5Fclose(f);
    sph2d_case_free(&r.c);

    /* other statuses */
    const int codes[2] = {SPH2D_ERR_IO, SPH2D_ERR_PLUGIN};
    for (int j = 0; j < 2; j++) {
        out_start(&r, "unstable.h5", 0, 0, 0);
        assert_int_equal(sph2d_output_close(r.o, codes[j], "boom", 0, 0, &r.e), SPH2D_OK);
        assert_file_attr(r.path, ".", "status", "failed");
        sph2d_case_free(&r.c);
    }
    assert_int_equal(sph2d_output_close(NULL, 0, NULL, 0, 0, &r.e), SPH2D_OK);
}

/* A run killed without closing keeps every frame flushed before the kill. */
static void test_output_killed(void **state)
{
    (void)state;
    char path[4096];
    tmp_path(path, sizeof path, "killed.h5");
    fresh(path);
    fflush(NULL);
    pid_t pid = fork();
    assert_true(pid >= 0);
    if (pid == 0) {
        sph2d_case c;
        make_case(&c);
        sph2d_output *o = NULL;
        sph2d_error e = {0};
        if (sph2d_output_open(path, 0, &c, NULL, &o, &e) != SPH2D_OK)
            _exit(1);
        int64_t step = 0;
        write_frames(o, 2, 3, &step);
        raise(SIGKILL);
        _exit(2);
    }
    int st = 0;
    waitpid(pid, &st, 0);
    assert_true(WIFSIGNALED(st) && WTERMSIG(st) == SIGKILL);
    hid_t f = H5Fopen(path, H5F_ACC_RDONLY, H5P_DEFAULT);
    assert_true(f >= 0);
    assert_attr_string(f, ".", "status", "running");
    assert_frame_column(f, 1, COL_VX);
    hsize_t dims[2];
    get_dims(f, "/series/diagnostics/time", dims);
    assert_true(dims[0] >= 3); /* the samples before the last frame */
    H5Fclose(f);
}

/* No probes at all, and a file name without .h5. */
static void test_output_no_probes(void **state)
{
    (void)state;
    char path[4096], xp[4200];
    sph2d_case c;
    make_case(&c);
    sph2d_case_free(&c);
    assert_int_equal(sph2d_case_init(&c), SPH2D_OK);
    assert_int_equal(sph2d_case_alloc_particles(&c, 2), SPH2D_OK);
    sph2d_output *o = new_output(path, sizeof path, "noprobes.out", &c, NULL);
    sph2d_error e = {0};
    sph2d_diagnostics d = {0.5, 7, 1e-3, 0, 0, 0, 0, 0, 0, 0, 0, 0};
    assert_int_equal(sph2d_output_sample(o, &d, NULL, NULL, NULL, &e), SPH2D_OK);
    assert_int_equal(sph2d_output_sample(o, &d, NULL, NULL, NULL, &e), SPH2D_OK);
    double z[2] = {0, 0};
    uint8_t k[2] = {0, 1};
    assert_int_equal(sph2d_output_frame(o, 0.5, 7, 2, z, z, z, z, z, z, k, &e), SPH2D_OK);
    assert_int_equal(sph2d_output_close(o, SPH2D_OK, NULL, 7, 0.1, &e), SPH2D_OK);
    hid_t f = H5Fopen(path, H5F_ACC_RDONLY, H5P_DEFAULT);
    assert_true(f >= 0);
    assert_dims(f, "/series/probes/pressure", 2, 2, 0);
    assert_dims(f, "/series/probes/pressure_name", 1, 0, 0);
    assert_dims(f, "/series/probes/pressure_support", 1, 0, 0);
    H5Fclose(f);
    xdmf_path(path, xp, sizeof xp);
    assert_non_null(strstr(xp, "noprobes.out.xdmf"));
    size_t len;
    char *xml = slurp(xp, &len);
    assert_non_null(strstr(xml, "noprobes.out:/frames/000000/vx"));
    free(xml);
    sph2d_case_free(&c);
}

/* ------------------------------------------------------------------ info */

/* Runs `info` on path, its output into *text (malloc'ed); returns its status. */
static int info_text(const char *path, char **text, sph2d_error *e)
{
    size_t len = 0;
    *text = NULL;
    FILE *m = open_memstream(text, &len);
    assert_non_null(m);
    int rc = sph2d_file_info(path, m, e);
    fclose(m);
    return rc;
}

/* `info` on path fails with code, with want (when non-NULL) in its message. */
static void expect_info_error(const char *path, int code, const char *want)
{
    char *t;
    sph2d_error e = {0};
    assert_int_equal(info_text(path, &t, &e), code);
    if (want)
        assert_non_null(strstr(e.message, want));
    free(t);
}

static void test_info(void **state)
{
    (void)state;
    char path[4096];
    good_file(path, sizeof path, "info_case.h5", NULL);
    char *t;
    sph2d_error e = {0};
    assert_ok(info_text(path, &t, &e), "sph2d_file_info", &e);
    assert_contains(t, (const char *const[]){"case file", "wendland", "tait", "c0 = 10",
                                             "16 fluid, 8 boundary", "P2 (wall)", "verlet", NULL});
    free(t);

    out_run r;
    out_start(&r, "info_out.h5", 1, 3, 2);
    assert_int_equal(sph2d_output_close(r.o, SPH2D_ERR_UNSTABLE, "it blew up", r.step, 2.5, &r.e),
                     SPH2D_OK);
    sph2d_case_free(&r.c);
    assert_int_equal(info_text(r.path, &t, &e), SPH2D_OK);
    assert_contains(t, (const char *const[]){"output file", "unstable", "it blew up",
                                             "frames          3, t in [0, 0.2] s, 24 particles",
                                             "samples         6", "tait 1.1.0", SPH2D_VERSION,
                                             "0.13 m", "shepard_every            30", NULL});
    free(t);

    /* neither kind, not HDF5, no file, damaged case */
    tmp_path(path, sizeof path, "info_neither.h5");
    hid_t f = H5Fcreate(path, H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
    H5Fclose(f);
    expect_info_error(path, SPH2D_ERR_INPUT, "neither");
    spill(path, "hello", 5);
    expect_info_error(path, SPH2D_ERR_INPUT, "not an HDF5 file");
    remove(path);
    expect_info_error(path, SPH2D_ERR_IO, NULL);
    good_file(path, sizeof path, "info_bad_case.h5", NULL);
    apply_edit(path, &(const file_edit)DEL_LINK("/particles/x"));
    expect_info_error(path, SPH2D_ERR_INPUT, "missing dataset /particles/x");
}

#define T(fn) cmocka_unit_test_setup_teardown(fn, setup, teardown)
/* A test of the rows of bad_inputs whose test is `name`. */
#define BAD(name) {"test_" #name, test_bad_inputs, setup, teardown, (void *)#name}

/* Whether every row of bad_inputs is run by one of tests (a row no test runs would pass). */
static int all_bad_inputs_run(const struct CMUnitTest *tests, size_t n)
{
    for (size_t k = 0; k < N_BAD_INPUTS; k++) {
        size_t j = 0;
        while (j < n && !(tests[j].initial_state &&
                          strcmp((const char *)tests[j].initial_state, bad_inputs[k].test) == 0))
            j++;
        if (j == n) {
            fprintf(stderr, "bad_inputs row %s: no test runs \"%s\"\n", bad_inputs[k].tag,
                    bad_inputs[k].test);
            return 0;
        }
    }
    return 1;
}

int main(void)
{
    H5open(); /* so that the handle counts of the first test's setup are the library's own */
    const struct CMUnitTest tests[] = {
        T(test_init_free),
        T(test_round_trip),
        T(test_minimal_case),
        T(test_accepted_variants),
        T(test_long_messages),
        BAD(missing_file),
        BAD(missing_dataset),
        BAD(missing_group),
        BAD(unknown_dataset),
        BAD(unknown_parameter),
        BAD(missing_required_parameter),
        BAD(wrong_length),
        BAD(wrong_rank),
        BAD(wrong_type_string),
        BAD(wrong_type_kind_float),
        BAD(wrong_type_parameters),
        BAD(parameter_bounds),
        BAD(bad_integrator),
        BAD(bad_boundary_model),
        BAD(format_version),
        BAD(checksums),
        BAD(plugins),
        BAD(empty_plugin_id),
        BAD(empty_strings),
        BAD(nul_strings),
        BAD(long_values),
        BAD(links),
        BAD(nan_x),
        BAD(inf_vx),
        BAD(mass),
        BAD(rho),
        BAD(h_dx),
        BAD(outside_domain),
        BAD(kind_values),
        BAD(probes),
        BAD(motions),
        BAD(bodies),
        T(test_bodies_round_trip),
        T(test_check_in_memory),
        T(test_random_bytes),
        T(test_truncated),
        T(test_legacy_convert),
        T(test_damaged_bytes),
        T(test_fuzz_findings),
        T(test_output_complete),
        T(test_output_exists),
        T(test_output_locked),
        T(test_output_unstable),
        T(test_output_killed),
        T(test_output_no_probes),
        T(test_info),
        T(test_wall_normals),
    };
    if (!all_bad_inputs_run(tests, sizeof tests / sizeof tests[0]))
        return 1;
    return cmocka_run_group_tests(tests, NULL, NULL);
}
