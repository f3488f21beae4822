/* Plugin instances: the host table handed to a plugin, parameter lookup, create and destroy. */
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "sph2d/sph2d.h"
#include "log.h"

/* The extensions the host asks an instance for after create(), with the size of each at
 * ABI 2.0 (plugin.h, SPH2D_EXT_*). */
static const struct known_ext {
    const char *id;
    size_t min_size;
} known_ext[] = {
    {SPH2D_EXT_EOS_INTERNAL_ENERGY, SPH2D_EOS_INTERNAL_ENERGY_EXT_SIZE_2_0},
    {SPH2D_EXT_RHEOLOGY_STRESS, SPH2D_RHEOLOGY_STRESS_EXT_SIZE_2_0},
    {SPH2D_EXT_RHEOLOGY_ARTIFICIAL_STRESS, SPH2D_RHEOLOGY_ARTIFICIAL_STRESS_EXT_SIZE_2_0},
};
#define N_KNOWN_EXT (sizeof known_ext / sizeof known_ext[0])

struct sph2d_instance {
    const sph2d_plugin_descriptor *info;
    void *state;
    const void *ext[N_KNOWN_EXT]; /* known_ext's tables the instance gave, checked; or NULL */
    char *file;
    sph2d_host host;
    sph2d_paramset *given;     /* the case's values */
    sph2d_paramset *effective; /* every value looked up, defaults included (provenance) */
    char where[600];           /* message prefix: "case.h5: /plugins/eos (tait)" */
    pthread_mutex_t lock;      /* serialises log/error from several threads */
    int last_status;
    char last_error[1024];
};

static const char *type_word(int t)
{
    return t == SPH2D_PARAM_STRING ? "a string" : t == SPH2D_PARAM_INT ? "an integer" : "a number";
}

/* Finds `name` in the given values; records a type error when the stored type does not
 * fit `want`.  Returns the index, -1 when absent, or -2 on a type error. */
static long lookup(sph2d_instance *in, const char *name, int want)
{
    long k = sph2d_paramset_find(in->given, name);
    if (k < 0)
        return -1;
    int t = sph2d_paramset_type(in->given, (size_t)k);
    int ok = t == want || (want == SPH2D_PARAM_DOUBLE && t == SPH2D_PARAM_INT);
    if (!ok) {
        pthread_mutex_lock(&in->lock);
        in->last_status = SPH2D_ERR_PARAM;
        snprintf(in->last_error, sizeof in->last_error, "parameter '%s' is %s, expected %s", name,
                 type_word(t), type_word(want));
        pthread_mutex_unlock(&in->lock);
        return -2;
    }
    sph2d_paramset_mark_used(in->given, (size_t)k);
    return k;
}

/* A plugin reads what its spec declares (`sph2d plugins --verbose` shows the spec, and the
 * case file is checked against it): a parameter it reads that the spec does not declare, or
 * with another default than the spec's, is a plugin bug, refused with SPH2D_ERR_PLUGIN. */
static int spec_agrees(sph2d_instance *in, const char *name, int type, double def, const char *sdef)
{
    const sph2d_param_spec *sp = NULL;
    for (size_t k = 0; in->info->params && in->info->params[k] && !sp; k++)
        if (strcmp(in->info->params[k]->name, name) == 0)
            sp = in->info->params[k];
    char msg[512] = "";
    if (sp == NULL)
        snprintf(msg, sizeof msg, "it reads parameter '%s', which its parameter specs do not "
                 "declare", name);
    else if (sp->type != (uint32_t)type && !(type == SPH2D_PARAM_DOUBLE && sp->type == SPH2D_PARAM_INT))
        snprintf(msg, sizeof msg, "it reads parameter '%s' as %s, its spec declares %s", name,
                 type_word(type), type_word((int)sp->type));
    else if (!(sp->flags & SPH2D_PARAM_REQUIRED) && type != SPH2D_PARAM_STRING && def != sp->default_value)
        snprintf(msg, sizeof msg, "it reads parameter '%s' with the default %.17g, its spec "
                 "declares %.17g", name, def, sp->default_value);
    else if (!(sp->flags & SPH2D_PARAM_REQUIRED) && type == SPH2D_PARAM_STRING &&
             strcmp(sdef ? sdef : "", sp->default_string ? sp->default_string : "") != 0)
        snprintf(msg, sizeof msg, "it reads parameter '%s' with the default \"%s\", its spec "
                 "declares \"%s\"", name, sdef ? sdef : "", sp->default_string ? sp->default_string : "");
    if (msg[0] == '\0')
        return SPH2D_OK;
    pthread_mutex_lock(&in->lock);
    in->last_status = SPH2D_ERR_PLUGIN;
    snprintf(in->last_error, sizeof in->last_error, "%s", msg);
    pthread_mutex_unlock(&in->lock);
    return SPH2D_ERR_PLUGIN;
}

static int host_param_double(void *ctx, const char *name, double def, double *out)
{
    sph2d_instance *in = ctx;
    if (spec_agrees(in, name, SPH2D_PARAM_DOUBLE, def, NULL) != SPH2D_OK)
        return SPH2D_ERR_PLUGIN;
    long k = lookup(in, name, SPH2D_PARAM_DOUBLE);
    if (k == -2)
        return SPH2D_ERR_PARAM;
    *out = k >= 0 ? sph2d_paramset_get_double(in->given, (size_t)k) : def;
    /* the provenance must hold every value the plugin read */
    return sph2d_paramset_set_double(in->effective, name, *out) == SPH2D_OK ? SPH2D_OK : SPH2D_ERR_NOMEM;
}

static int host_param_int(void *ctx, const char *name, int64_t def, int64_t *out)
{
    sph2d_instance *in = ctx;
    if (spec_agrees(in, name, SPH2D_PARAM_INT, (double)def, NULL) != SPH2D_OK)
        return SPH2D_ERR_PLUGIN;
    long k = lookup(in, name, SPH2D_PARAM_INT);
    if (k == -2)
        return SPH2D_ERR_PARAM;
    *out = k >= 0 ? sph2d_paramset_get_int(in->given, (size_t)k) : def;
    return sph2d_paramset_set_int(in->effective, name, *out) == SPH2D_OK ? SPH2D_OK : SPH2D_ERR_NOMEM;
}

static int host_param_string(void *ctx, const char *name, const char *def, const char **out)
{
    sph2d_instance *in = ctx;
    if (spec_agrees(in, name, SPH2D_PARAM_STRING, 0.0, def) != SPH2D_OK)
        return SPH2D_ERR_PLUGIN;
    long k = lookup(in, name, SPH2D_PARAM_STRING);
    if (k == -2)
        return SPH2D_ERR_PARAM;
    *out = k >= 0 ? sph2d_paramset_get_string(in->given, (size_t)k) : def;
    if (*out != NULL && sph2d_paramset_set_string(in->effective, name, *out) != SPH2D_OK)
        return SPH2D_ERR_NOMEM;
    return SPH2D_OK;
}

/* Through the library's log handler (sph2d_set_log_handler): the library never prints. */
static void host_log(void *ctx, int level, const char *message)
{
    sph2d_instance *in = ctx;
    char source[96];
    snprintf(source, sizeof source, "%s %s", sph2d_kind_name((int)in->info->kind), in->info->id);
    sph2d_log_message(level, source, message);
}

static void host_error(void *ctx, int status, const char *message)
{
    sph2d_instance *in = ctx;
    pthread_mutex_lock(&in->lock);
    in->last_status = status;
    snprintf(in->last_error, sizeof in->last_error, "%s", message ? message : "");
    pthread_mutex_unlock(&in->lock);
}

/* ABI 2.0 defines no host extension (plugin.h, sph2d_host.get_extension). */
static const void *host_get_extension(void *ctx, const char *id)
{
    (void)ctx;
    (void)id;
    return NULL;
}

/* Asks a new instance for each extension the host knows, and checks what it gives: a table
 * smaller than its layout at ABI 2.0, or of another major version, is refused naming the
 * extension, the field and its value. */
static int fetch_extensions(sph2d_instance *in, const char *file, sph2d_error *err)
{
    if (in->info->get_extension == NULL)
        return SPH2D_OK;
    for (size_t k = 0; k < N_KNOWN_EXT; k++) {
        const uint32_t *t = in->info->get_extension(in->state, known_ext[k].id);
        if (t == NULL)
            continue;
        if (t[0] < known_ext[k].min_size)
            return sph2d_error_set(err, SPH2D_ERR_PLUGIN, "%s from %s: extension '%s': "
                                   "struct_size %u is smaller than ABI 2.0's (%zu bytes)",
                                   in->where, file, known_ext[k].id, t[0], known_ext[k].min_size);
        if (SPH2D_ABI_MAJOR_OF(t[1]) != SPH2D_ABI_MAJOR)
            return sph2d_error_set(err, SPH2D_ERR_PLUGIN, "%s from %s: extension '%s': "
                                   "abi_version %u.%u, this host speaks ABI %u.%u", in->where,
                                   file, known_ext[k].id, SPH2D_ABI_MAJOR_OF(t[1]),
                                   SPH2D_ABI_MINOR_OF(t[1]), SPH2D_ABI_MAJOR, SPH2D_ABI_MINOR);
        in->ext[k] = t;
    }
    return SPH2D_OK;
}

void sph2d_instance_free(sph2d_instance *in)
{
    if (in == NULL)
        return;
    if (in->state != NULL)
        in->info->destroy(in->state);
    sph2d_paramset_free(in->given);
    sph2d_paramset_free(in->effective);
    pthread_mutex_destroy(&in->lock);
    free(in->file);
    free(in);
}

/* Loads a case's `file` (where: "case.h5: /plugins/kernel"); a refusal names the case file,
 * the field and the value it holds: "case.h5: /plugins/kernel/file = 'k.so': <reason>", with
 * the file it resolved to when that differs. */
static int load_choice_file(sph2d_registry *r, const char *file, const char *where, sph2d_error *err)
{
    size_t before = sph2d_registry_refused_count(r);
    sph2d_error mine = {0};
    int rc = sph2d_registry_load_file(r, file, &mine);
    if (rc == SPH2D_OK)
        return SPH2D_OK;
    const char *resolved = NULL, *why = NULL;
    if (sph2d_registry_refused_count(r) > before) /* the last refusal is this file's */
        why = sph2d_registry_refused(r, sph2d_registry_refused_count(r) - 1, &resolved);
    if (why == NULL || rc != SPH2D_ERR_PLUGIN)
        return sph2d_error_set(err, rc, "%s/file = '%s': %s", where, file, mine.message);
    int same = strcmp(resolved, file) == 0;
    return sph2d_error_set(err, rc, "%s/file = '%s'%s%s%s: %s", where, file, same ? "" : " (",
                           same ? "" : resolved, same ? "" : ")", why);
}

int sph2d_instance_create(sph2d_registry *r, int kind, const sph2d_plugin_choice *choice,
                          const char *where, sph2d_instance **out, sph2d_error *err)
{
    *out = NULL;
    const char *kname = sph2d_kind_name(kind);
    if (choice->file != NULL && choice->file[0] != '\0') {
        int rc = load_choice_file(r, choice->file, where, err);
        if (rc != SPH2D_OK)
            return rc;
    }
    const char *file = NULL;
    const sph2d_plugin_descriptor *info = sph2d_registry_find(r, kind, choice->id, &file);
    if (info == NULL) {
        char known[512] = "", fbuf[700], qbuf[200];
        size_t len = 0;
        for (size_t k = 0; k < sph2d_registry_count(r) && len + 2 < sizeof known; k++) {
            const sph2d_plugin_descriptor *p = sph2d_registry_get(r, k, NULL);
            if ((int)p->kind != kind)
                continue;
            int w = snprintf(known + len, sizeof known - len, "%s%s", len ? ", " : "", p->id);
            len = w < 0 ? len : len + (size_t)w;
        }
        if (len >= sizeof known)
            len = sizeof known - 1;
        if (sph2d_registry_incomplete(r))
            return sph2d_error_set(err, SPH2D_ERR_NOMEM, "%s: %s plugin '%s' not found: the "
                                   "plugin search ran out of memory", where, kname, choice->id);
        /* a plugin the user expected may be in an object the loader refused */
        size_t nref = sph2d_registry_refused_count(r);
        char refused[64] = "";
        if (nref > 0)
            snprintf(refused, sizeof refused, "; %zu object%s refused", nref, nref == 1 ? "" : "s");
        return sph2d_error_set(err, SPH2D_ERR_INPUT,
                               "%s = %s: no %s plugin of that id (found: %s%s; see `sph2d plugins`)",
                               sph2d_field_name(where, "field", "id", fbuf, sizeof fbuf),
                               sph2d_quote(qbuf, sizeof qbuf, choice->id, strlen(choice->id)),
                               kname, len ? known : "none", refused);
    }
    char pwhere[600], owner[300];
    snprintf(pwhere, sizeof pwhere, "%s (%s '%s')", where, kname, info->id);
    snprintf(owner, sizeof owner, "%s '%s'", kname, info->id);
    int rc = sph2d_params_check(choice->params, info->params, where, owner, err);
    if (rc != SPH2D_OK)
        return rc;

    sph2d_instance *in = calloc(1, sizeof *in);
    if (in == NULL)
        return sph2d_error_set(err, SPH2D_ERR_NOMEM, "%s: out of memory", where);
    pthread_mutex_init(&in->lock, NULL);
    in->info = info;
    in->file = strdup(file);
    in->given = sph2d_paramset_copy(choice->params);
    in->effective = sph2d_paramset_create();
    snprintf(in->where, sizeof in->where, "%s", pwhere);
    sph2d_host h = {SPH2D_HEADER(sph2d_host), in,       host_param_double, host_param_int,
                    host_param_string,        host_log, host_error,      host_get_extension};
    in->host = h;
    if (in->file == NULL || in->given == NULL || in->effective == NULL) {
        sph2d_instance_free(in);
        return sph2d_error_set(err, SPH2D_ERR_NOMEM, "%s: out of memory", where);
    }
    void *state = NULL;
    rc = info->create(&in->host, &state);
    if (rc != SPH2D_OK) {
        in->state = NULL; /* a failed create owns nothing we may destroy */
        rc = sph2d_error_set(err, rc == SPH2D_ERR_NOMEM ? SPH2D_ERR_NOMEM : SPH2D_ERR_PLUGIN,
                             "%s from %s: create() failed (%s): %s", pwhere,
                             file, sph2d_status_name(rc),
                             in->last_error[0] ? in->last_error : "no message");
        sph2d_instance_free(in);
        return rc;
    }
    in->state = state;
    if ((rc = fetch_extensions(in, file, err)) != SPH2D_OK) {
        sph2d_instance_free(in);
        return rc;
    }
    *out = in;
    return SPH2D_OK;
}

const sph2d_plugin_descriptor *sph2d_instance_descriptor(const sph2d_instance *in)
{
    return in->info;
}
const void *sph2d_instance_functions(const sph2d_instance *in) { return in->info->functions; }

const void *sph2d_instance_extension(const sph2d_instance *in, const char *id)
{
    for (size_t k = 0; k < N_KNOWN_EXT; k++)
        if (strcmp(known_ext[k].id, id) == 0)
            return in->ext[k];
    return NULL;
}
void *sph2d_instance_state(const sph2d_instance *in) { return in->state; }
const char *sph2d_instance_file(const sph2d_instance *in) { return in->file; }
const sph2d_paramset *sph2d_instance_params(const sph2d_instance *in) { return in->effective; }

int sph2d_instance_fail(const sph2d_instance *in, int status, const char *call, sph2d_error *err)
{
    return sph2d_error_set(err, status == SPH2D_ERR_DOMAIN  ? SPH2D_ERR_UNSTABLE
                                : status == SPH2D_ERR_NOMEM ? SPH2D_ERR_NOMEM
                                                            : SPH2D_ERR_PLUGIN,
                           "%s: %s() failed (%s): %s", in->where, call, sph2d_status_name(status),
                           in->last_error[0] ? in->last_error : "no message");
}
