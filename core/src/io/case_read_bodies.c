/* Reading the bodies of a case file: /bodies (docs/case-format.md), and the imposed motions
 * of earlier files, /motions, read as imposed bodies held at their series' ends. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "case_reader.h"
#include "log.h"

/* The groups of `gpath` (named 0 to n-1) and their count; *g is left open (or invalid when
 * the group is absent). */
static int numbered_groups(const rd *r, hid_t file, const char *name, const char *gpath, hid_t *g,
                           size_t *n)
{
    *n = 0;
    int rc = rd_open_group(r, file, name, gpath, 0, g);
    if (rc != SPH2D_OK || *g < 0)
        return rc;
    char **names = NULL;
    if ((rc = rd_group_names(r, *g, gpath, sph2d_h5_link_names, "", &names, n)))
        return rc;
    for (size_t k = 0; k < *n && rc == SPH2D_OK; k++)
        if (rd_group_index(names[k], *n) < 0)
            rc = rd_bad(r, "%s/%s: the groups of %s must be named 0 to %zu", gpath, names[k], gpath,
                        *n ? *n - 1 : 0);
    sph2d_h5_names_free(names, *n);
    return rc;
}

/* A number attribute; *v keeps its default when the attribute is absent and optional. */
static int num_attr(const rd *r, hid_t g, const char *gpath, const char *name, int required,
                    const char *expect, double *v)
{
    char what[300];
    snprintf(what, sizeof what, "%s/%s", gpath, name);
    int hr = sph2d_h5_attr_double(g, name, v);
    if (hr == SPH2D_H5_MISSING && !required)
        return SPH2D_OK;
    if (hr == SPH2D_H5_MISSING)
        return rd_bad(r, "missing attribute %s (%s)", what, expect);
    return hr == SPH2D_H5_OK ? SPH2D_OK : rd_h5bad(r, hr, "attribute", what, expect);
}

/* A string attribute that must be one of `choices` (NULL-terminated); *idx its index, left
 * unchanged when absent and optional. */
static int choice_attr(const rd *r, hid_t g, const char *gpath, const char *name, int required,
                       const char *const *choices, int *idx)
{
    char what[300], list[128];
    snprintf(what, sizeof what, "%s/%s", gpath, name);
    rd_join(list, sizeof list, choices);
    char *v = NULL, expect[160], q[RD_QUOTE];
    snprintf(expect, sizeof expect, "one of %s", list);
    int rc = rd_attr_string(r, g, what, name, required, expect, &v);
    if (rc != SPH2D_OK || v == NULL)
        return rc;
    int found = -1;
    for (int k = 0; choices[k] != NULL; k++)
        if (strcmp(v, choices[k]) == 0)
            found = k;
    if (found < 0)
        rc = rd_bad(r, "%s = %s: must be one of %s", what, sph2d_quote(q, sizeof q, v, strlen(v)), list);
    if (found >= 0)
        *idx = found;
    free(v);
    return rc;
}

/* The velocity series t, vx, vy (and optional omega) of group gpath into b. */
static int read_series(const rd *r, hid_t g, const char *gpath, sph2d_body *b)
{
    char ref[256];
    snprintf(ref, sizeof ref, "%s/t", gpath);
    size_t n = 0, m = 0;
    int has_omega = 0, rc;
    if ((rc = rd_vec_info(r, g, gpath, "t", 1, WANT_NUMBER, NULL, 0, &n, NULL)))
        return rc;
    if (n < 1)
        return rd_bad(r, "%s has 0 values: a motion needs at least one sample", ref);
    if ((rc = rd_vec_info(r, g, gpath, "vx", 1, WANT_NUMBER, ref, n, &m, NULL)) ||
        (rc = rd_vec_info(r, g, gpath, "vy", 1, WANT_NUMBER, ref, n, &m, NULL)) ||
        (rc = rd_vec_info(r, g, gpath, "omega", 0, WANT_NUMBER, ref, n, &m, &has_omega)))
        return rc;
    b->n = n;
    if ((rc = rd_vec_read_f64(r, g, gpath, "t", n, &b->t)) ||
        (rc = rd_vec_read_f64(r, g, gpath, "vx", n, &b->svx)) ||
        (rc = rd_vec_read_f64(r, g, gpath, "vy", n, &b->svy)))
        return rc;
    if (has_omega)
        return rd_vec_read_f64(r, g, gpath, "omega", n, &b->somega);
    return SPH2D_OK;
}

/* /motions/<k> of earlier files: t, vx, vy, omega and the reference point cx, cy. */
static int read_motion(const rd *r, hid_t g, const char *gpath, sph2d_body *b)
{
    static const char *const known[] = {"t", "vx", "vy", "omega", NULL};
    static const char *const known_attrs[] = {"cx", "cy", NULL};
    int rc;
    if ((rc = rd_refuse_unknown(r, g, gpath, known, sph2d_h5_link_names, "dataset")) ||
        (rc = rd_refuse_unknown(r, g, gpath, known_attrs, sph2d_h5_attr_names, "attribute")) ||
        (rc = read_series(r, g, gpath, b)))
        return rc;
    b->motion = SPH2D_BODY_IMPOSED;
    b->interpolation = SPH2D_INTERP_LINEAR;
    b->hold = 1;
    const char *why = "the reference point about which omega turns [m]";
    if ((rc = num_attr(r, g, gpath, "cx", 1, why, &b->cx)) ||
        (rc = num_attr(r, g, gpath, "cy", 1, why, &b->cy)))
        return rc;
    return SPH2D_OK;
}

/* /bodies/<k>. */
static int read_body(const rd *r, hid_t g, const char *gpath, sph2d_body *b)
{
    static const char *const known[] = {"t", "vx", "vy", "omega", "outline_x", "outline_y", NULL};
    static const char *const known_attrs[] = {"name",    "motion",  "cx",      "cy",
                                              "angle",   "vx",      "vy",      "omega",
                                              "mass",    "inertia", "fixed",   "force_x",
                                              "force_y", "torque",  "interpolation",
                                              "outline_support",    "outline_inset", NULL};
    static const char *const motions[] = {"imposed", "free", NULL};
    static const char *const interps[] = {"linear", "cubic", NULL};
    int rc;
    if ((rc = rd_refuse_unknown(r, g, gpath, known, sph2d_h5_link_names, "dataset")) ||
        (rc = rd_refuse_unknown(r, g, gpath, known_attrs, sph2d_h5_attr_names, "attribute")))
        return rc;
    char what[300];
    snprintf(what, sizeof what, "%s/name", gpath);
    if ((rc = rd_attr_string(r, g, what, "name", 0, "a string", &b->name)))
        return rc;
    if ((rc = choice_attr(r, g, gpath, "motion", 1, motions, &b->motion)))
        return rc;
    const int is_free = b->motion == SPH2D_BODY_FREE;
    b->outline_support = 1.0;
    struct {
        const char *name;
        double *v;
        int required, free_only;
        const char *expect;
    } attrs[] = {
        {"cx", &b->cx, 1, 0, "a number [m]: the centre of gravity at t = 0"},
        {"cy", &b->cy, 1, 0, "a number [m]: the centre of gravity at t = 0"},
        {"angle", &b->angle, 0, 0, "a number [rad]"},
        {"vx", &b->vx, 0, 1, "a number [m s-1]"},
        {"vy", &b->vy, 0, 1, "a number [m s-1]"},
        {"omega", &b->omega, 0, 1, "a number [rad s-1]"},
        {"mass", &b->mass, is_free, 0, "a number [kg m-1]: a free body's mass"},
        {"inertia", &b->inertia, is_free, 0, "a number [kg m]: a free body's moment of inertia about G"},
        {"force_x", &b->fx_ext, 0, 1, "a number [N m-1]"},
        {"force_y", &b->fy_ext, 0, 1, "a number [N m-1]"},
        {"torque", &b->torque_ext, 0, 1, "a number [N]"},
        {"outline_support", &b->outline_support, 0, 0, "a number [kernel supports]"},
        {"outline_inset", &b->outline_inset, 0, 0, "a number [m]"},
    };
    for (size_t k = 0; k < sizeof attrs / sizeof attrs[0]; k++) {
        H5T_class_t cls;
        hssize_t np;
        if (attrs[k].free_only && !is_free &&
            sph2d_h5_attr_info(g, attrs[k].name, &cls, &np) != SPH2D_H5_MISSING)
            return rd_bad(r, "%s/%s: only a free body has it (an imposed body's velocity is its "
                             "series')",
                          gpath, attrs[k].name);
        if ((rc = num_attr(r, g, gpath, attrs[k].name, attrs[k].required, attrs[k].expect, attrs[k].v)))
            return rc;
    }
    int64_t fixed = 0;
    snprintf(what, sizeof what, "%s/fixed", gpath);
    int hr = sph2d_h5_attr_int64(g, "fixed", &fixed);
    if (hr != SPH2D_H5_OK && hr != SPH2D_H5_MISSING)
        return rd_h5bad(r, hr, "attribute", what, "an integer mask: 1 x, 2 y, 4 rotation");
    if (hr == SPH2D_H5_OK && !is_free)
        return rd_bad(r, "%s: only a free body has degrees of freedom to fix", what);
    if (fixed < 0 || fixed > 7)
        return rd_bad(r, "%s = %lld: a mask of 1 (x), 2 (y) and 4 (rotation)", what, (long long)fixed);
    b->fixed = (int)fixed;
    if ((rc = choice_attr(r, g, gpath, "interpolation", 0, interps, &b->interpolation)))
        return rc;
    int has_t = sph2d_h5_link_type(g, "t") != SPH2D_H5_NONE;
    if (is_free && has_t)
        return rd_bad(r, "%s/t: a free body has no motion series (motion = \"free\")", gpath);
    if (!is_free && (rc = read_series(r, g, gpath, b)))
        return rc;
    size_t no = 0, m = 0;
    int has_ox = 0, has_oy = 0;
    char ref[256];
    snprintf(ref, sizeof ref, "%s/outline_x", gpath);
    if ((rc = rd_vec_info(r, g, gpath, "outline_x", 0, WANT_NUMBER, NULL, 0, &no, &has_ox)) ||
        (rc = rd_vec_info(r, g, gpath, "outline_y", 0, WANT_NUMBER, has_ox ? ref : NULL, no, &m, &has_oy)))
        return rc;
    if (has_ox != has_oy)
        return rd_bad(r, "%s/%s is missing: outline_x and outline_y come together", gpath,
                      has_ox ? "outline_y" : "outline_x");
    if (has_ox) {
        b->n_outline = no;
        if ((rc = rd_vec_read_f64(r, g, gpath, "outline_x", no, &b->ox)) ||
            (rc = rd_vec_read_f64(r, g, gpath, "outline_y", no, &b->oy)))
            return rc;
    }
    return SPH2D_OK;
}

int rd_bodies(const rd *r, hid_t file, sph2d_case *c)
{
    hid_t gm = H5I_INVALID_HID, gb = H5I_INVALID_HID;
    size_t nm = 0, nb = 0;
    int rc = numbered_groups(r, file, "motions", "/motions", &gm, &nm);
    if (rc == SPH2D_OK)
        rc = numbered_groups(r, file, "bodies", "/bodies", &gb, &nb);
    if (rc == SPH2D_OK && gm >= 0 && gb >= 0)
        rc = rd_bad(r, "the file has both /motions and /bodies: /motions is the earlier form of "
                       "imposed bodies; give /bodies only");
    if (rc == SPH2D_OK && c->legacy_motions && gb >= 0)
        rc = rd_bad(r, "/particles/motion indexes /motions, but the file has /bodies: name the "
                       "index /particles/body");
    if (rc == SPH2D_OK && gm >= 0) {
        hid_t pg = H5Gopen2(file, "particles", H5P_DEFAULT); /* read_particles opened it already */
        int has_body = pg >= 0 && sph2d_h5_link_type(pg, "body") != SPH2D_H5_NONE;
        if (pg >= 0)
            H5Gclose(pg);
        if (has_body)
            rc = rd_bad(r, "/particles/body indexes /bodies, but the file has /motions: name the "
                           "group /bodies (each with motion = \"imposed\")");
        c->legacy_motions = 1; /* also without /particles/motion: then nothing moves */
    }
    const int legacy = gm >= 0;
    size_t n = legacy ? nm : nb;
    hid_t g = legacy ? gm : gb;
    const char *gname = legacy ? "/motions" : "/bodies";
    if (rc == SPH2D_OK && n > 0) {
        if ((c->bodies = calloc(n, sizeof *c->bodies)) == NULL)
            rc = rd_nomem(r, gname);
        else
            c->n_bodies = n; /* set before filling, so that sph2d_case_free releases partial work */
    }
    for (size_t k = 0; k < n && rc == SPH2D_OK; k++) {
        char name[32], gpath[64];
        snprintf(name, sizeof name, "%zu", k);
        snprintf(gpath, sizeof gpath, "%s/%zu", gname, k);
        hid_t bg;
        rc = rd_open_group(r, g, name, gpath, 1, &bg);
        if (rc == SPH2D_OK) {
            rc = legacy ? read_motion(r, bg, gpath, &c->bodies[k]) : read_body(r, bg, gpath, &c->bodies[k]);
            H5Gclose(bg);
        }
    }
    if (gm >= 0)
        H5Gclose(gm);
    if (gb >= 0)
        H5Gclose(gb);
    return rc;
}
