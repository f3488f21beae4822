/* `sph2d info`: a readable summary of a case file or of a run output file. */
#include <inttypes.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "h5io.h"

/* Any scalar attribute as text ("?" when absent or unreadable): output files of crashed or
 * older runs may lack some, and `info` should still show the rest. */
static const char *attr_text(hid_t obj, const char *name, char *buf, size_t size)
{
    H5T_class_t cls;
    hssize_t np;
    snprintf(buf, size, "?");
    if (sph2d_h5_attr_info(obj, name, &cls, &np) != SPH2D_H5_OK || np != 1)
        return buf;
    if (cls == H5T_INTEGER) {
        int64_t v;
        if (sph2d_h5_attr_int64(obj, name, &v) == SPH2D_H5_OK)
            snprintf(buf, size, "%" PRId64, v);
    } else if (cls == H5T_FLOAT) {
        double v;
        if (sph2d_h5_attr_double(obj, name, &v) == SPH2D_H5_OK)
            snprintf(buf, size, "%g", v);
    } else if (cls == H5T_STRING) {
        char *s = NULL;
        if (sph2d_h5_attr_string(obj, name, &s) == SPH2D_H5_OK)
            snprintf(buf, size, "%s", s);
        free(s);
    }
    return buf;
}

static void print_paramset(FILE *out, const sph2d_paramset *ps)
{
    for (size_t k = 0; k < sph2d_paramset_count(ps); k++) {
        const char *nm = sph2d_paramset_name(ps, k);
        switch (sph2d_paramset_type(ps, k)) {
        case SPH2D_PARAM_INT:
            fprintf(out, "%s%s = %" PRId64, k ? ", " : "  ", nm, sph2d_paramset_get_int(ps, k));
            break;
        case SPH2D_PARAM_STRING:
            fprintf(out, "%s%s = \"%s\"", k ? ", " : "  ", nm, sph2d_paramset_get_string(ps, k));
            break;
        default:
            fprintf(out, "%s%s = %g", k ? ", " : "  ", nm, sph2d_paramset_get_double(ps, k));
            break;
        }
    }
}

/* ------------------------------------------------------------------ case */

static void print_case(FILE *out, const char *path, const sph2d_case *c)
{
    const sph2d_params *p = &c->params;
    size_t nf = 0, nb = 0, nmov = 0;
    for (size_t i = 0; i < c->n; i++) {
        nf += c->kind[i] == SPH2D_FLUID;
        nb += c->kind[i] == SPH2D_BOUNDARY;
        nmov += c->body && c->body[i] >= 0;
    }
    fprintf(out, "case file %s\n", path);
    fprintf(out, "  format version  %d\n", c->format_version);
    if (c->title && c->title[0])
        fprintf(out, "  title           %s\n", c->title);
    fprintf(out, "  particles       %zu: %zu fluid, %zu boundary (%zu moving)\n", c->n, nf, nb, nmov);
    fprintf(out, "  domain          x in [%g, %g] m, y in [%g, %g] m\n", p->domain_xmin,
            p->domain_xmax, p->domain_ymin, p->domain_ymax);
    fprintf(out, "  h, dx           %g m, %g m\n", p->h, p->dx);
    fprintf(out, "  t_end           %g s, a frame every %g s, a sample every %g s\n", p->t_end,
            p->output_interval, p->probe_interval > 0 ? p->probe_interval : p->output_interval);
    fprintf(out, "  parameters\n");
    size_t nrow;
    const sph2d_core_param *rows = sph2d_core_params(&nrow);
    for (size_t r = 0; r < nrow; r++) {
        const sph2d_core_param *row = &rows[r];
        const char *field = (const char *)p + row->offset;
        char val[128];
        int is_default;
        if (row->spec.type == SPH2D_PARAM_DOUBLE) {
            double v;
            memcpy(&v, field, sizeof v);
            if (strcmp(row->spec.unit, "1") != 0 && row->spec.unit[0] != '\0')
                snprintf(val, sizeof val, "%g %s", v, row->spec.unit);
            else
                snprintf(val, sizeof val, "%g", v);
            is_default = !(row->spec.flags & SPH2D_PARAM_REQUIRED) && v == row->spec.default_value;
        } else {
            int64_t v;
            memcpy(&v, field, sizeof v);
            if (row->choices) {
                const char *s = row->choices;
                for (int64_t k = 0; k < v && s; k++) {
                    s = strchr(s, '|');
                    s = s ? s + 1 : NULL;
                }
                const char *e = s ? strchr(s, '|') : NULL;
                snprintf(val, sizeof val, "%.*s", s ? (int)(e ? (size_t)(e - s) : strlen(s)) : 1,
                         s ? s : "?");
            } else {
                snprintf(val, sizeof val, "%" PRId64, v);
            }
            is_default = v == (int64_t)row->spec.default_value;
        }
        fprintf(out, "    %-24s %s%s\n", row->spec.name, val, is_default ? "  (default)" : "");
    }
    fprintf(out, "  plugins\n");
    const sph2d_plugin_choice *ch[4] = {&c->kernel, &c->eos, &c->rheology, &c->contact};
    const char *kinds[4] = {"kernel", "eos", "rheology", "contact"};
    for (int k = 0; k < 4; k++) {
        fprintf(out, "    %-9s %s", kinds[k], ch[k]->id[0] ? ch[k]->id : "(none)");
        if (ch[k]->file)
            fprintf(out, " (from %s)", ch[k]->file);
        print_paramset(out, ch[k]->params);
        fprintf(out, "\n");
    }
    fprintf(out, "  bodies          %zu%s\n", c->n_bodies, c->legacy_motions ? " (from /motions)" : "");
    for (size_t m = 0; m < c->n_bodies; m++) {
        const sph2d_body *b = &c->bodies[m];
        size_t users = 0;
        for (size_t i = 0; c->body && i < c->n; i++)
            users += c->body[i] == (int32_t)m;
        fprintf(out, "    %zu %s: %zu particle%s, G (%g, %g) m, ", m, b->name ? b->name : "(unnamed)",
                users, users == 1 ? "" : "s", b->cx, b->cy);
        if (b->motion == SPH2D_BODY_FREE)
            fprintf(out, "free, M = %g kg/m, I_G = %g kg m, fixed mask %d", b->mass, b->inertia, b->fixed);
        else
            fprintf(out, "imposed, %zu samples (%s), t in [%g, %g] s", b->n,
                    b->interpolation == SPH2D_INTERP_CUBIC ? "cubic" : "linear", b->t[0], b->t[b->n - 1]);
        fprintf(out, ", outline of %zu vertices\n", b->n_outline);
    }
    const sph2d_probes *pr = &c->probes;
    fprintf(out, "  pressure probes %zu\n", pr->n_pressure);
    for (size_t k = 0; k < pr->n_pressure; k++) {
        double s = sph2d_probe_support(pr, k);
        fprintf(out, "    %s at (%g, %g) m", pr->pname[k], pr->px[k], pr->py[k]);
        if (s != 1.0)
            fprintf(out, ", over %g kernel supports", s);
        fputc('\n', out);
    }
    fprintf(out, "  height gauges   %zu\n", pr->n_height);
    for (size_t k = 0; k < pr->n_height; k++)
        fprintf(out, "    %s at x = %g m, y in [%g, %g] m\n", pr->hname[k], pr->hx[k], pr->hy0[k],
                pr->hy1[k]);
}

/* ------------------------------------------------------------------ output */

static void print_frames(FILE *out, hid_t file)
{
    hid_t g = H5Gopen2(file, "frames", H5P_DEFAULT);
    if (g < 0) {
        fprintf(out, "  frames          none\n");
        return;
    }
    char **names = NULL;
    size_t n = 0;
    sph2d_h5_link_names(g, &names, &n);
    double t0 = INFINITY, t1 = -INFINITY;
    for (size_t k = 0; k < n; k++) {
        hid_t fg = H5Gopen2(g, names[k], H5P_DEFAULT);
        double t;
        if (fg >= 0 && sph2d_h5_attr_double(fg, "time", &t) == SPH2D_H5_OK) {
            t0 = t < t0 ? t : t0;
            t1 = t > t1 ? t : t1;
        }
        if (fg >= 0)
            H5Gclose(fg);
    }
    fprintf(out, "  frames          %zu", n);
    if (t0 <= t1)
        fprintf(out, ", t in [%g, %g] s", t0, t1);
    if (n > 0) {
        sph2d_h5_dset_info info;
        hid_t fg = H5Gopen2(g, names[0], H5P_DEFAULT);
        if (fg >= 0 && sph2d_h5_dset_info_get(fg, "x", &info) == SPH2D_H5_OK)
            fprintf(out, ", %lld particles", (long long)info.npoints);
        if (fg >= 0)
            H5Gclose(fg);
    }
    fprintf(out, "\n");
    sph2d_h5_names_free(names, n);
    H5Gclose(g);
}

static void print_samples(FILE *out, hid_t file)
{
    hid_t g = sph2d_h5_link_type(file, "series") == SPH2D_H5_GROUP
                  ? H5Gopen2(file, "series/diagnostics", H5P_DEFAULT)
                  : H5I_INVALID_HID;
    sph2d_h5_dset_info info;
    if (g < 0 || sph2d_h5_dset_info_get(g, "time", &info) != SPH2D_H5_OK || info.rank != 1) {
        fprintf(out, "  samples         none\n");
        if (g >= 0)
            H5Gclose(g);
        return;
    }
    size_t n = (size_t)info.dims[0];
    fprintf(out, "  samples         %zu", n);
    double *t = n ? malloc(n * sizeof *t) : NULL;
    if (t && sph2d_h5_dset_read(g, "time", H5T_NATIVE_DOUBLE, t) == SPH2D_H5_OK)
        fprintf(out, ", t in [%g, %g] s", t[0], t[n - 1]);
    free(t);
    fprintf(out, "\n");
    H5Gclose(g);
    /* the names of the probes, gauges and bodies of the series */
    const char *groups[3] = {"series/probes", "series/probes", "series/bodies"};
    const char *names[3] = {"pressure_name", "height_name", "name"};
    const char *label[3] = {"pressure probes", "height gauges  ", "bodies         "};
    for (int k = 0; k < 3; k++) {
        hid_t pg = sph2d_h5_link_type(file, "series") == SPH2D_H5_GROUP ? H5Gopen2(file, groups[k], H5P_DEFAULT)
                                                                        : H5I_INVALID_HID;
        if (pg < 0)
            continue;
        if (sph2d_h5_dset_info_get(pg, names[k], &info) == SPH2D_H5_OK && info.rank == 1) {
            size_t m = (size_t)info.dims[0];
            fprintf(out, "  %s %zu", label[k], m);
            char **s = m ? calloc(m, sizeof *s) : NULL;
            if (s && sph2d_h5_dset_read_strings(pg, names[k], m, s, NULL) == SPH2D_H5_OK)
                for (size_t j = 0; j < m; j++)
                    fprintf(out, "%s%s", j ? ", " : ": ", s[j]);
            sph2d_h5_names_free(s, m);
            fprintf(out, "\n");
        }
        H5Gclose(pg);
    }
}

/* Every attribute of obj on one line ("name = value"), skipping `units:` companions. */
static void print_attrs(FILE *out, hid_t obj, const char *indent, const char *const *skip)
{
    char **names = NULL;
    size_t n = 0;
    if (sph2d_h5_attr_names(obj, &names, &n) != SPH2D_H5_OK)
        return;
    int first = 1;
    for (size_t k = 0; k < n; k++) {
        int skipped = strncmp(names[k], "units:", 6) == 0;
        for (size_t j = 0; skip && skip[j] && !skipped; j++)
            skipped = strcmp(skip[j], names[k]) == 0;
        if (skipped)
            continue;
        char val[512], un[300], unit[128];
        snprintf(un, sizeof un, "units:%s", names[k]);
        attr_text(obj, names[k], val, sizeof val);
        attr_text(obj, un, unit, sizeof unit);
        int has_unit = strcmp(unit, "?") && strcmp(unit, "") && strcmp(unit, "1");
        fprintf(out, "%s%s = %s%s%s", first ? indent : ", ", names[k], val, has_unit ? " " : "",
                has_unit ? unit : "");
        first = 0;
    }
    if (!first)
        fprintf(out, "\n");
    sph2d_h5_names_free(names, n);
}

static void print_provenance(FILE *out, hid_t file)
{
    if (sph2d_h5_link_type(file, "provenance") != SPH2D_H5_GROUP) {
        fprintf(out, "  provenance      none\n");
        return;
    }
    hid_t g = H5Gopen2(file, "provenance", H5P_DEFAULT);
    if (g < 0)
        return;
    char a[512], b[512], d[512];
    fprintf(out, "  sph2d           %s (git %s), plugin ABI %s\n",
            attr_text(g, "sph2d_version", a, sizeof a), attr_text(g, "git_revision", b, sizeof b),
            attr_text(g, "abi_version", d, sizeof d));
    fprintf(out, "  case file       %s\n", attr_text(g, "case_file", a, sizeof a));
    fprintf(out, "  started         %s, %s threads, pair loop %s\n",
            attr_text(g, "started_utc", a, sizeof a), attr_text(g, "threads", b, sizeof b),
            attr_text(g, "pair_loop", d, sizeof d));
    fprintf(out, "  wall time       %s s, %s steps\n", attr_text(g, "wall_time_s", a, sizeof a),
            attr_text(g, "steps", b, sizeof b));
    hid_t pg = sph2d_h5_link_type(g, "plugins") == SPH2D_H5_GROUP
                   ? H5Gopen2(g, "plugins", H5P_DEFAULT)
                   : H5I_INVALID_HID;
    if (pg >= 0) {
        fprintf(out, "  plugins\n");
        char **names = NULL;
        size_t n = 0;
        sph2d_h5_link_names(pg, &names, &n);
        static const char *const skip[] = {"id", "version", "file", NULL};
        for (size_t k = 0; k < n; k++) {
            hid_t kg = H5Gopen2(pg, names[k], H5P_DEFAULT);
            if (kg < 0)
                continue;
            attr_text(kg, "file", d, sizeof d);
            fprintf(out, "    %-9s %s %s%s%s%s\n", names[k], attr_text(kg, "id", a, sizeof a),
                    attr_text(kg, "version", b, sizeof b), d[0] ? " (" : "", d, d[0] ? ")" : "");
            print_attrs(out, kg, "              ", skip);
            H5Gclose(kg);
        }
        sph2d_h5_names_free(names, n);
        H5Gclose(pg);
    }
    hid_t parg = sph2d_h5_link_type(g, "parameters") == SPH2D_H5_GROUP
                     ? H5Gopen2(g, "parameters", H5P_DEFAULT)
                     : H5I_INVALID_HID;
    if (parg >= 0) {
        /* in the table's order, as for a case, rather than HDF5's alphabetical one */
        fprintf(out, "  parameters\n");
        size_t nrow;
        const sph2d_core_param *rows = sph2d_core_params(&nrow);
        for (size_t r = 0; r < nrow; r++) {
            const char *unit = rows[r].spec.unit;
            attr_text(parg, rows[r].spec.name, a, sizeof a);
            int has_unit = strcmp(unit, "1") != 0 && unit[0] != '\0';
            fprintf(out, "    %-24s %s%s%s\n", rows[r].spec.name, a, has_unit ? " " : "",
                    has_unit ? unit : "");
        }
        H5Gclose(parg);
    }
    H5Gclose(g);
}

static void print_output(FILE *out, const char *path, hid_t file)
{
    char a[2048];
    fprintf(out, "output file %s\n", path);
    fprintf(out, "  format version  %s\n", attr_text(file, "format_version", a, sizeof a));
    fprintf(out, "  status          %s\n", attr_text(file, "status", a, sizeof a));
    attr_text(file, "message", a, sizeof a);
    if (a[0] && strcmp(a, "?"))
        fprintf(out, "  message         %s\n", a);
    print_frames(out, file);
    print_samples(out, file);
    print_provenance(out, file);
}

int sph2d_file_info(const char *path, FILE *out, sph2d_error *err)
{
    if (path == NULL || out == NULL)
        return sph2d_error_set(err, SPH2D_ERR_INPUT, "sph2d_file_info: no %s",
                               path ? "output stream" : "file");
    sph2d_h5_quiet q;
    sph2d_h5_quiet_begin(&q);
    hid_t file;
    int rc = sph2d_h5_open_read(path, 1, &file, err);
    if (rc != SPH2D_OK) {
        sph2d_h5_quiet_end(&q);
        return rc;
    }
    int is_case = sph2d_h5_link_type(file, "particles") == SPH2D_H5_GROUP;
    int is_output = sph2d_h5_link_type(file, "frames") == SPH2D_H5_GROUP ||
                    sph2d_h5_link_type(file, "series") == SPH2D_H5_GROUP;
    if (is_case) {
        /* the reader's checks tell what is wrong with a bad case better than a summary */
        H5Fclose(file);
        sph2d_case c;
        rc = sph2d_case_read(path, &c, err);
        if (rc == SPH2D_OK) {
            print_case(out, path, &c);
            sph2d_case_free(&c);
        }
    } else if (is_output) {
        print_output(out, path, file);
        H5Fclose(file);
    } else {
        H5Fclose(file);
        rc = sph2d_error_set(err, SPH2D_ERR_INPUT,
                             "%s: neither an sph2d case (no /particles) nor an output file "
                             "(no /frames or /series)",
                             path);
    }
    sph2d_h5_quiet_end(&q);
    return rc;
}
