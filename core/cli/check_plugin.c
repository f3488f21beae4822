/* `sph2d check-plugin PATH.so`: loads a plugin object through the registry (every ABI check of
 * the loader applies), creates each of its plugins and runs the conformance checks of its kind
 * (conform_*.c), one CSV row per check on stdout.  docs/plugin-verification.md. */
#include <errno.h>
#include <getopt.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "conform.h"

static const char *const USAGE_CHECK =
    "usage: sph2d check-plugin PATH.so [--id ID] [--set NAME=VALUE]... [--quiet]\n"
    "\n"
    "Loads PATH.so through the plugin loader (its ABI checks apply), creates each plugin it\n"
    "holds and runs the conformance checks of its kind (docs/plugin-verification.md).\n"
    "stdout: CSV kind,id,check,value,tolerance,passed,detail, one row per check (passed is 1,\n"
    "0, or empty when the check does not apply); stderr: `check: ID CHECK` before each check.\n"
    "\n"
    "      --id ID            only the plugin of that id (default: every plugin of PATH.so)\n"
    "      --set NAME=VALUE   a parameter given to the plugins that declare it (repeatable;\n"
    "                         a REQUIRED parameter must be given)\n"
    "  -q, --quiet            no line on stderr for each failed check, no summary\n"
    "\n"
    "exit codes: 0 every check passed, 4 a conformance check failed, 2 bad input, an object\n"
    "the loader refused or a plugin whose create() failed, 1 out of memory\n";

#define MAX_SETS 64

typedef struct options {
    const char *path, *id;
    const char *set[MAX_SETS]; /* "NAME=VALUE" as given */
    size_t n_set;
    int quiet;
    int header; /* the CSV header is out (before the first instance's rows) */
} options;

/* ------------------------------------------------------------------ rows */

void conform_begin(conform_ctx *c, const char *check)
{
    fprintf(stderr, "check: %s %s\n", c->id, check);
    fflush(stderr);
}

/* A CSV field (RFC 4180): quoted when it holds a comma, a quote or a line break. */
static void csv_field(const char *s)
{
    if (strpbrk(s, ",\"\r\n") == NULL) {
        fputs(s, stdout);
        return;
    }
    putchar('"');
    for (; *s; s++) {
        if (*s == '"')
            putchar('"');
        putchar(*s == '\r' || *s == '\n' ? ' ' : *s);
    }
    putchar('"');
}

void conform_row(conform_ctx *c, const char *check, double value, double tolerance, int outcome,
                 const char *detail)
{
    c->passed += outcome == CONFORM_PASS;
    c->failed += outcome == CONFORM_FAIL;
    c->na += outcome == CONFORM_NA;
    printf("%s,%s,%s,", c->kind, c->id, check);
    if (outcome == CONFORM_NA)
        printf(",,,");
    else
        printf("%.9g,%.9g,%d,", value, tolerance, outcome == CONFORM_PASS);
    csv_field(detail ? detail : "");
    putchar('\n');
    fflush(stdout);
    if (outcome == CONFORM_FAIL && !c->quiet)
        fprintf(stderr, "sph2d: %s '%s' failed %s: %s\n", c->kind, c->id, check, detail ? detail : "");
}

int conform_le(double value, double tolerance) { return value <= tolerance; }

void conform_call_failed(const conform_ctx *c, int status, const char *call, char *detail)
{
    sph2d_error err = {0};
    sph2d_instance_fail(c->inst, status, call, &err);
    snprintf(detail, CONFORM_DETAIL, "%.*s", CONFORM_DETAIL - 1, err.message);
}

size_t conform_first_nonfinite(size_t n, const double *x)
{
    for (size_t k = 0; k < n; k++)
        if (!isfinite(x[k]))
            return k;
    return n;
}

/* ------------------------------------------------------------------ options */

static int usage_error(const char *what, const char *arg)
{
    fprintf(stderr, "sph2d: check-plugin: %s%s\n%s", what, arg, USAGE_CHECK);
    return 2;
}

/* 0 and the options, 1 when --help or --version answered, or 2 (a usage error). */
static int parse(int argc, char **argv, options *o)
{
    static const struct option opts[] = {{"id", required_argument, 0, 'i'},
                                         {"set", required_argument, 0, 's'},
                                         {"quiet", no_argument, 0, 'q'},
                                         {"help", no_argument, 0, 'h'},
                                         {"version", no_argument, 0, 'V'},
                                         {0, 0, 0, 0}};
    int c;
    optind = 1;
    opterr = 0;
    while ((c = getopt_long(argc, argv, ":qhV", opts, NULL)) != -1) {
        switch (c) {
        case 'i': o->id = optarg; break;
        case 's':
            if (strchr(optarg, '=') == NULL || optarg[0] == '=')
                return usage_error("--set wants NAME=VALUE, not ", optarg);
            if (o->n_set == MAX_SETS)
                return usage_error("too many --set options", "");
            o->set[o->n_set++] = optarg;
            break;
        case 'q': o->quiet = 1; break;
        case 'h': printf("%s", USAGE_CHECK); return 1;
        case 'V': printf("sph2d %s (plugin ABI %u.%u)\n", SPH2D_VERSION, SPH2D_ABI_MAJOR, SPH2D_ABI_MINOR); return 1;
        case ':': return usage_error("this option needs a value: ", argv[optind - 1]);
        default: return usage_error("unknown option ", argv[optind - 1]);
        }
    }
    if (optind != argc - 1)
        return usage_error(optind >= argc ? "it needs one PATH.so" : "it takes one PATH.so", "");
    o->path = argv[optind];
    return 0;
}

/* The spec of parameter `name` (length len) that plugin p declares, or NULL. */
static const sph2d_param_spec *spec_of(const sph2d_plugin_descriptor *p, const char *name, size_t len)
{
    for (size_t k = 0; p->params && p->params[k]; k++)
        if (strlen(p->params[k]->name) == len && strncmp(p->params[k]->name, name, len) == 0)
            return p->params[k];
    return NULL;
}

/* One --set NAME=VALUE into ps, typed by the spec.  0, 2 (not a value of that type) or 1. */
static int set_one(sph2d_paramset *ps, const sph2d_param_spec *sp, const char *value)
{
    char *end = NULL;
    errno = 0;
    int rc;
    if (sp->type == SPH2D_PARAM_STRING) {
        rc = sph2d_paramset_set_string(ps, sp->name, value);
    } else if (sp->type == SPH2D_PARAM_INT) {
        long long v = strtoll(value, &end, 10);
        if (*value == '\0' || *end != '\0' || errno == ERANGE) {
            fprintf(stderr, "sph2d: check-plugin: --set %s=%s: not a whole number\n", sp->name, value);
            return 2;
        }
        rc = sph2d_paramset_set_int(ps, sp->name, (int64_t)v);
    } else {
        double v = strtod(value, &end);
        if (*value == '\0' || *end != '\0') {
            fprintf(stderr, "sph2d: check-plugin: --set %s=%s: not a number\n", sp->name, value);
            return 2;
        }
        rc = sph2d_paramset_set_double(ps, sp->name, v);
    }
    return rc == SPH2D_OK ? 0 : 1;
}

/* The --set values plugin p declares, into ps.  0, 2 or 1 as set_one. */
static int params_for(const options *o, const sph2d_plugin_descriptor *p, sph2d_paramset *ps)
{
    for (size_t k = 0; k < o->n_set; k++) {
        const char *eq = strchr(o->set[k], '=');
        const sph2d_param_spec *sp = spec_of(p, o->set[k], (size_t)(eq - o->set[k]));
        int rc = sp ? set_one(ps, sp, eq + 1) : 0;
        if (rc != 0)
            return rc;
    }
    return 0;
}

/* ------------------------------------------------------------------ the command */

/* Plugin k of the registry is one to check. */
static int selected(const options *o, const sph2d_plugin_descriptor *p)
{
    return o->id == NULL || strcmp(p->id, o->id) == 0;
}

/* Every --set name is declared by some selected plugin, and --id names one: 0, else 2. */
static int check_selection(const options *o, const sph2d_registry *r)
{
    size_t n = 0;
    for (size_t k = 0; k < sph2d_registry_count(r); k++)
        n += selected(o, sph2d_registry_get(r, k, NULL));
    if (n == 0) {
        fprintf(stderr, "sph2d: check-plugin: %s holds no plugin '%s' (it holds:", o->path, o->id);
        for (size_t k = 0; k < sph2d_registry_count(r); k++)
            fprintf(stderr, " %s", sph2d_registry_get(r, k, NULL)->id);
        fprintf(stderr, ")\n");
        return 2;
    }
    for (size_t s = 0; s < o->n_set; s++) {
        size_t len = (size_t)(strchr(o->set[s], '=') - o->set[s]), known = 0;
        for (size_t k = 0; k < sph2d_registry_count(r); k++) {
            const sph2d_plugin_descriptor *p = sph2d_registry_get(r, k, NULL);
            known += selected(o, p) && spec_of(p, o->set[s], len) != NULL;
        }
        if (known == 0) {
            fprintf(stderr, "sph2d: check-plugin: --set %.*s: no plugin checked declares that "
                            "parameter (`sph2d plugins --verbose` lists them)\n", (int)len, o->set[s]);
            return 2;
        }
    }
    return 0;
}

/* Creates plugin p with its --set values and runs its kind's checks.  0, or the exit code of
 * a failure to create it (2, or 1 out of memory). */
static int check_one(options *o, sph2d_registry *r, const sph2d_plugin_descriptor *p, int *failed)
{
    sph2d_plugin_choice choice = {{0}, NULL, sph2d_paramset_create()};
    if (choice.params == NULL)
        return 1;
    snprintf(choice.id, sizeof choice.id, "%s", p->id);
    int rc = params_for(o, p, choice.params);
    sph2d_instance *inst = NULL;
    sph2d_error err = {0};
    if (rc == 0 && sph2d_instance_create(r, (int)p->kind, &choice, o->path, &inst, &err) != SPH2D_OK) {
        fprintf(stderr, "sph2d: %s\n", err.message);
        rc = err.code == SPH2D_ERR_NOMEM ? 1 : 2;
    }
    sph2d_paramset_free(choice.params);
    if (rc != 0)
        return rc;
    if (!o->header)
        printf("kind,id,check,value,tolerance,passed,detail\n");
    o->header = 1;
    conform_ctx c = {inst, sph2d_kind_name((int)p->kind), p->id, o->quiet, 0, 0, 0};
    switch (p->kind) {
    case SPH2D_KIND_KERNEL: conform_kernel(&c); break;
    case SPH2D_KIND_EOS: conform_eos(&c); break;
    case SPH2D_KIND_RHEOLOGY: conform_rheology(&c); break;
    default: conform_contact(&c); break; /* the loader accepts no other kind */
    }
    if (!o->quiet)
        fprintf(stderr, "sph2d: %s '%s': %d checks passed, %d failed, %d not applicable\n", c.kind,
                c.id, c.passed, c.failed, c.na);
    *failed += c.failed;
    sph2d_instance_free(inst);
    return 0;
}

int cmd_check_plugin(int argc, char **argv)
{
    options o = {0};
    int rc = parse(argc, argv, &o);
    if (rc != 0)
        return rc == 1 ? 0 : rc;
    sph2d_registry *r = sph2d_registry_create();
    if (r == NULL) {
        fprintf(stderr, "sph2d: out of memory\n");
        return 1;
    }
    sph2d_error err = {0};
    if (sph2d_registry_load_file(r, o.path, &err) != SPH2D_OK) {
        fprintf(stderr, "sph2d: %s\n", err.message);
        sph2d_registry_free(r);
        return err.code == SPH2D_ERR_NOMEM ? 1 : 2;
    }
    rc = check_selection(&o, r);
    int failed = 0;
    for (size_t k = 0; rc == 0 && k < sph2d_registry_count(r); k++) {
        const sph2d_plugin_descriptor *p = sph2d_registry_get(r, k, NULL);
        if (selected(&o, p))
            rc = check_one(&o, r, p, &failed);
    }
    fflush(stdout);
    sph2d_registry_free(r);
    return rc != 0 ? rc : failed > 0 ? 4 : 0;
}
