/* The plugin loader: opens shared objects, checks their ABI and descriptors, keeps the list. */
#define _GNU_SOURCE /* dladdr */
#include <dirent.h>
#include <dlfcn.h>
#include <errno.h>
#include <limits.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "plugin_file.h"
#include "sph2d/sph2d.h"


typedef struct loaded {
    const sph2d_plugin_descriptor *desc;
    size_t object; /* index into objects */
} loaded;

typedef struct object {
    char *path;   /* canonical path */
    void *handle; /* dlopen handle, NULL when refused */
    int fd;       /* the checked descriptor it was loaded from, while loaded (plugin_file.c) */
} object;

typedef struct refusal {
    char *path;
    char *reason;
} refusal;

struct sph2d_registry {
    object *obj;
    size_t n_obj, cap_obj;
    loaded *pl;
    size_t n_pl, cap_pl;
    refusal *ref;
    size_t n_ref, cap_ref;
    int nomem; /* a load ran out of memory: a plugin may be missing (sph2d_registry_incomplete) */
};

/* Grows a dynamic array to hold one more element; 0 on success. */
static int grow(void **arr, size_t *cap, size_t n, size_t elem)
{
    if (n < *cap)
        return 0;
    size_t nc = *cap ? 2 * *cap : 8;
    void *p = realloc(*arr, nc * elem);
    if (p == NULL)
        return -1;
    *arr = p;
    *cap = nc;
    return 0;
}

sph2d_registry *sph2d_registry_create(void)
{
    return calloc(1, sizeof(sph2d_registry));
}

void sph2d_registry_free(sph2d_registry *r)
{
    if (r == NULL)
        return;
    for (size_t k = 0; k < r->n_obj; k++) {
        if (r->obj[k].handle) {
            dlclose(r->obj[k].handle);
            close(r->obj[k].fd);
        }
        free(r->obj[k].path);
    }
    for (size_t k = 0; k < r->n_ref; k++) {
        free(r->ref[k].path);
        free(r->ref[k].reason);
    }
    free(r->obj);
    free(r->pl);
    free(r->ref);
    free(r);
}

int sph2d_registry_incomplete(const sph2d_registry *r) { return r != NULL && r->nomem; }

const char *sph2d_kind_name(int kind)
{
    switch (kind) {
    case SPH2D_KIND_KERNEL: return "kernel";
    case SPH2D_KIND_EOS: return "eos";
    case SPH2D_KIND_RHEOLOGY: return "rheology";
    case SPH2D_KIND_CONTACT: return "contact";
    default: return "?";
    }
}

/* Records a refusal and returns SPH2D_ERR_PLUGIN with the same text in err. */
static int refuse(sph2d_registry *r, const char *path, sph2d_error *err, const char *reason)
{
    char *p = NULL, *why = NULL;
    if (grow((void **)&r->ref, &r->cap_ref, r->n_ref, sizeof *r->ref) == 0 &&
        (p = strdup(path)) != NULL && (why = strdup(reason)) != NULL) {
        r->ref[r->n_ref].path = p;
        r->ref[r->n_ref].reason = why;
        r->n_ref++;
    } else {
        free(p);
        r->nomem = 1;
    }
    return sph2d_error_set(err, SPH2D_ERR_PLUGIN, "%s: refused: %s", path, reason);
}

/* The size of a kind's function table at ABI 2.0, or 0 for an unknown kind. */
static size_t min_functions_size(uint32_t kind)
{
    switch (kind) {
    case SPH2D_KIND_KERNEL: return SPH2D_KERNEL_FUNCTIONS_SIZE_2_0;
    case SPH2D_KIND_EOS: return SPH2D_EOS_FUNCTIONS_SIZE_2_0;
    case SPH2D_KIND_RHEOLOGY: return SPH2D_RHEOLOGY_FUNCTIONS_SIZE_2_0;
    case SPH2D_KIND_CONTACT: return SPH2D_CONTACT_FUNCTIONS_SIZE_2_0;
    default: return 0;
    }
}

/* The functions that must not be NULL (the descriptor's create and destroy, the kind's
 * table); the name of the first missing one, or NULL when all are there.  A rheology's
 * pair_terms may be NULL (a law may give only the per-particle stress extension, which the
 * host learns after create()). */
static const char *missing_call(const sph2d_plugin_descriptor *p)
{
    if (p->create == NULL)
        return "create";
    if (p->destroy == NULL)
        return "destroy";
    switch (p->kind) {
    case SPH2D_KIND_KERNEL: {
        const sph2d_kernel_functions *k = p->functions;
        return !k->support ? "support" : !k->evaluate ? "evaluate" : NULL;
    }
    case SPH2D_KIND_EOS: {
        const sph2d_eos_functions *e = p->functions;
        return !e->reference ? "reference" : !e->pressure ? "pressure" : !e->density ? "density" : NULL;
    }
    case SPH2D_KIND_RHEOLOGY: {
        const sph2d_rheology_functions *h = p->functions;
        return !h->query ? "query" : NULL;
    }
    case SPH2D_KIND_CONTACT: {
        const sph2d_contact_functions *c = p->functions;
        return c->respond == NULL ? "respond" : NULL;
    }
    default: return NULL;
    }
}

static int valid_id(const char *id)
{
    if (id == NULL || *id == '\0' || strlen(id) >= 64)
        return 0;
    for (const char *c = id; *c; c++)
        if (!((*c >= 'a' && *c <= 'z') || (*c >= '0' && *c <= '9') || *c == '_' || *c == '-'))
            return 0;
    return 1;
}

/* A parameter name: lower_snake_case, 1-63 characters. */
static int valid_param_name(const char *n)
{
    if (n == NULL || *n == '\0' || strlen(n) >= 64 || !(*n >= 'a' && *n <= 'z'))
        return 0;
    for (const char *c = n; *c; c++)
        if (!((*c >= 'a' && *c <= 'z') || (*c >= '0' && *c <= '9') || *c == '_'))
            return 0;
    return 1;
}

/* Checks a plugin's parameter specs (plugin.h, sph2d_param_spec): each of a size at least
 * ABI 2.0's, a valid and unique name, a known type, and a default inside its own bounds (a
 * required parameter has none to check). */
static int check_specs(const char *kind, const char *id, const sph2d_param_spec *const *specs,
                       char *why, size_t len)
{
    for (size_t k = 0; specs && specs[k]; k++) {
        const sph2d_param_spec *sp = specs[k];
        if (sp->struct_size < SPH2D_PARAM_SPEC_SIZE_2_0) {
            snprintf(why, len, "%s '%s': parameter spec %zu has struct_size %u (ABI 2.0's is %zu)",
                     kind, id, k, sp->struct_size, (size_t)SPH2D_PARAM_SPEC_SIZE_2_0);
            return 1;
        }
        if (!valid_param_name(sp->name)) {
            snprintf(why, len, "%s '%s': parameter spec %zu has an invalid name '%s' (want "
                     "lower_snake_case, 1-63 characters)", kind, id, k, sp->name ? sp->name : "(null)");
            return 1;
        }
        for (size_t j = 0; j < k; j++)
            if (strcmp(specs[j]->name, sp->name) == 0) {
                snprintf(why, len, "%s '%s': parameter '%s' is declared twice", kind, id, sp->name);
                return 1;
            }
        if (sp->type != SPH2D_PARAM_DOUBLE && sp->type != SPH2D_PARAM_INT && sp->type != SPH2D_PARAM_STRING) {
            snprintf(why, len, "%s '%s': parameter '%s' has unknown type %u", kind, id, sp->name, sp->type);
            return 1;
        }
        if (sp->flags & SPH2D_PARAM_REQUIRED)
            continue;
        double d = sp->default_value;
        const char *bad = NULL;
        if (sp->type == SPH2D_PARAM_STRING && sp->default_string == NULL)
            bad = "no default string (and not required)";
        else if (sp->type != SPH2D_PARAM_STRING && !isfinite(d))
            bad = "a default that is not finite";
        else if (sp->type == SPH2D_PARAM_INT && d != floor(d))
            bad = "a default that is not a whole number";
        else if (sp->type != SPH2D_PARAM_STRING && (((sp->flags & SPH2D_PARAM_HAS_MIN) && d < sp->min) ||
                                                     ((sp->flags & SPH2D_PARAM_HAS_MAX) && d > sp->max)))
            bad = "a default outside its own bounds";
        if (bad) {
            snprintf(why, len, "%s '%s': parameter '%s' has %s (default %g, bounds [%g, %g])", kind,
                     id, sp->name, bad, d, (sp->flags & SPH2D_PARAM_HAS_MIN) ? sp->min : -INFINITY,
                     (sp->flags & SPH2D_PARAM_HAS_MAX) ? sp->max : INFINITY);
            return 1;
        }
    }
    return 0;
}

/* What a message says to the author of an object built for another major version. */
#define REBUILD_HINT "rebuild it against plugin.h 2.0: docs/plugin-abi.md, Changes"

/* Checks one descriptor and its function table; on refusal fills `why` and returns non-zero. */
static int check_descriptor(const sph2d_registry *r, const sph2d_plugin_descriptor *p, char *why,
                            size_t len)
{
    if (p == NULL) {
        snprintf(why, len, "NULL descriptor in the plugin list");
        return 1;
    }
    if (p->struct_size < SPH2D_PLUGIN_DESCRIPTOR_SIZE_2_0) {
        snprintf(why, len, "descriptor struct_size %u is smaller than ABI 2.0's (%zu bytes)",
                 p->struct_size, (size_t)SPH2D_PLUGIN_DESCRIPTOR_SIZE_2_0);
        return 1;
    }
    if (SPH2D_ABI_MAJOR_OF(p->abi_version) != SPH2D_ABI_MAJOR) {
        snprintf(why, len, "descriptor abi_version %u.%u, this host speaks ABI %u.%u%s",
                 SPH2D_ABI_MAJOR_OF(p->abi_version), SPH2D_ABI_MINOR_OF(p->abi_version),
                 SPH2D_ABI_MAJOR, SPH2D_ABI_MINOR,
                 SPH2D_ABI_MAJOR_OF(p->abi_version) < SPH2D_ABI_MAJOR ? ": " REBUILD_HINT : "");
        return 1;
    }
    const char *id = valid_id(p->id) ? p->id : NULL;
    size_t need = min_functions_size(p->kind);
    if (need == 0) {
        snprintf(why, len, "plugin '%s' has unknown kind %u", id ? id : "?", p->kind);
        return 1;
    }
    const char *kname = sph2d_kind_name((int)p->kind);
    if (id == NULL) {
        snprintf(why, len, "%s plugin with an invalid id (want 1-63 chars of [a-z0-9_-])", kname);
        return 1;
    }
    if (SPH2D_ABI_MAJOR_OF(p->kind_version) != SPH2D_ABI_MAJOR) {
        snprintf(why, len, "%s '%s': descriptor kind_version %u.%u, this host speaks ABI %u.%u",
                 kname, id, SPH2D_ABI_MAJOR_OF(p->kind_version),
                 SPH2D_ABI_MINOR_OF(p->kind_version), SPH2D_ABI_MAJOR, SPH2D_ABI_MINOR);
        return 1;
    }
    const uint32_t *table = p->functions; /* every table opens with struct_size, abi_version */
    if (table == NULL) {
        snprintf(why, len, "%s '%s': descriptor functions is NULL (want its sph2d_%s_functions)",
                 kname, id, kname);
        return 1;
    }
    if (table[0] < need) {
        snprintf(why, len, "%s '%s': functions struct_size %u is smaller than ABI 2.0's "
                 "sph2d_%s_functions (%zu bytes)", kname, id, table[0], kname, need);
        return 1;
    }
    if (SPH2D_ABI_MAJOR_OF(table[1]) != SPH2D_ABI_MAJOR) {
        snprintf(why, len, "%s '%s': functions abi_version %u.%u, this host speaks ABI %u.%u",
                 kname, id, SPH2D_ABI_MAJOR_OF(table[1]), SPH2D_ABI_MINOR_OF(table[1]),
                 SPH2D_ABI_MAJOR, SPH2D_ABI_MINOR);
        return 1;
    }
    if (check_specs(kname, id, p->params, why, len))
        return 1;
    const char *miss = missing_call(p);
    if (miss != NULL) {
        snprintf(why, len, "%s '%s': no %s() function", kname, id, miss);
        return 1;
    }
    if (p->kind == SPH2D_KIND_CONTACT) {
        const sph2d_contact_functions *c = p->functions;
        if (c->mode != SPH2D_CONTACT_IMPULSE && c->mode != SPH2D_CONTACT_FORCE) {
            snprintf(why, len, "contact '%s': mode %u is neither SPH2D_CONTACT_IMPULSE (1) nor "
                     "SPH2D_CONTACT_FORCE (2)", id, c->mode);
            return 1;
        }
        if ((c->flags & ~SPH2D_CONTACT_SHIFTS) != 0 ||
            (c->mode == SPH2D_CONTACT_FORCE && (c->flags & SPH2D_CONTACT_SHIFTS))) {
            snprintf(why, len, "contact '%s': flags 0x%x (only SPH2D_CONTACT_SHIFTS, with an "
                     "IMPULSE law, is defined)", id, c->flags);
            return 1;
        }
    }
    const char *other = NULL;
    if (sph2d_registry_find(r, (int)p->kind, id, &other) != NULL) {
        snprintf(why, len, "duplicate %s id '%s' (already loaded from %s)", kname, id, other);
        return 1;
    }
    return 0;
}

/* Why an object's entry refused this host: an object built for ABI 1.x answers only a host
 * of major 1, so it is asked again as a 1.2, 1.1 and 1.0 host to name the version it was
 * built for (plugin.h: a host MAY call the entry more than once). */
static void entry_refused(sph2d_plugin_entry_fn entry, char *why, size_t len)
{
    static const uint32_t older[] = {(1u << 16) | 2u, (1u << 16) | 1u, (1u << 16) | 0u};
    for (size_t k = 0; k < sizeof older / sizeof older[0]; k++) {
        const sph2d_plugin_list *old = entry(older[k]);
        if (old == NULL)
            continue;
        /* every version's list opens with struct_size and abi_version */
        uint32_t v = old->struct_size >= 2 * sizeof(uint32_t) &&
                             SPH2D_ABI_MAJOR_OF(old->abi_version) == 1
                         ? old->abi_version
                         : older[k];
        snprintf(why, len, "built for plugin ABI %u.%u (its entry answers only a host of ABI "
                 "%u.x), this host speaks ABI %u.%u: " REBUILD_HINT,
                 SPH2D_ABI_MAJOR_OF(v), SPH2D_ABI_MINOR_OF(v), SPH2D_ABI_MAJOR_OF(v),
                 SPH2D_ABI_MAJOR, SPH2D_ABI_MINOR);
        return;
    }
    snprintf(why, len, "its entry refused this host (ABI %u.%u)", SPH2D_ABI_MAJOR, SPH2D_ABI_MINOR);
}

int sph2d_registry_load_file(sph2d_registry *r, const char *path, sph2d_error *err)
{
    char canon[PATH_MAX];
    if (realpath(path, canon) == NULL) {
        char why[300] = "no such file";
        if (errno != ENOENT)
            snprintf(why, sizeof why, "no such file (%s)", strerror(errno));
        return refuse(r, path, err, why);
    }
    for (size_t k = 0; k < r->n_obj; k++)
        if (strcmp(r->obj[k].path, canon) == 0)
            return SPH2D_OK; /* already loaded (e.g. named explicitly and found on the path) */
    char *kept = strdup(canon);
    if (kept == NULL) {
        r->nomem = 1;
        return sph2d_error_set(err, SPH2D_ERR_NOMEM, "%s: out of memory", canon);
    }

    char why[1024] = "";
    int fd = sph2d_plugin_file_open(canon, why, sizeof why);
    void *hd = fd < 0 ? NULL : sph2d_plugin_file_dlopen(canon, &fd, why, sizeof why);
    if (hd == NULL) {
        if (fd >= 0)
            close(fd);
        free(kept);
        return refuse(r, canon, err, why);
    }
    void *sym = dlsym(hd, SPH2D_ENTRY_SYMBOL);
    if (sym == NULL) {
        dlclose(hd);
        close(fd);
        free(kept);
        return refuse(r, canon, err, "no entry symbol " SPH2D_ENTRY_SYMBOL);
    }
    sph2d_plugin_entry_fn entry;
    memcpy(&entry, &sym, sizeof entry); /* object -> function pointer, as POSIX allows */
    const sph2d_plugin_list *list = entry(SPH2D_ABI_VERSION);
    if (list == NULL)
        entry_refused(entry, why, sizeof why);
    else if (list->struct_size < SPH2D_PLUGIN_LIST_SIZE_2_0)
        snprintf(why, sizeof why, "plugin list struct_size %u is smaller than ABI 2.0's "
                 "(%zu bytes)", list->struct_size, (size_t)SPH2D_PLUGIN_LIST_SIZE_2_0);
    else if (SPH2D_ABI_MAJOR_OF(list->abi_version) != SPH2D_ABI_MAJOR)
        snprintf(why, sizeof why, "built for ABI %u.%u, this host speaks ABI %u.%u%s",
                 SPH2D_ABI_MAJOR_OF(list->abi_version), SPH2D_ABI_MINOR_OF(list->abi_version),
                 SPH2D_ABI_MAJOR, SPH2D_ABI_MINOR,
                 SPH2D_ABI_MAJOR_OF(list->abi_version) < SPH2D_ABI_MAJOR ? ": " REBUILD_HINT : "");
    else if (list->count == 0 || list->plugins == NULL)
        snprintf(why, sizeof why, "its plugin list is empty");
    if (why[0]) {
        dlclose(hd);
        close(fd);
        free(kept);
        return refuse(r, canon, err, why);
    }
    if (grow((void **)&r->obj, &r->cap_obj, r->n_obj, sizeof *r->obj) != 0) {
        dlclose(hd);
        close(fd);
        free(kept);
        r->nomem = 1;
        return sph2d_error_set(err, SPH2D_ERR_NOMEM, "%s: out of memory", canon);
    }
    size_t oi = r->n_obj;
    r->obj[oi].path = kept;
    r->obj[oi].handle = hd;
    r->obj[oi].fd = fd;
    r->n_obj++;

    int rc = SPH2D_OK;
    size_t accepted = 0;
    for (size_t k = 0; k < list->count; k++) {
        const sph2d_plugin_descriptor *p = list->plugins[k];
        if (check_descriptor(r, p, why, sizeof why)) {
            rc = refuse(r, canon, err, why);
            continue;
        }
        if (grow((void **)&r->pl, &r->cap_pl, r->n_pl, sizeof *r->pl) != 0) {
            r->nomem = 1;
            return sph2d_error_set(err, SPH2D_ERR_NOMEM, "%s: out of memory", canon);
        }
        r->pl[r->n_pl].desc = p;
        r->pl[r->n_pl].object = oi;
        r->n_pl++;
        accepted++;
    }
    if (accepted == 0) { /* nothing of it is used: unload it, keep the path as loaded */
        dlclose(hd);
        close(fd);
        r->obj[oi].handle = NULL;
    }
    return rc;
}

static int is_shared_object_name(const char *name)
{
    size_t n = strlen(name);
    return n > 3 && strcmp(name + n - 3, ".so") == 0;
}

static int cmp_str(const void *a, const void *b)
{
    return strcmp(*(char *const *)a, *(char *const *)b);
}

int sph2d_registry_load_dir(sph2d_registry *r, const char *dir)
{
    DIR *d = opendir(dir);
    if (d == NULL)
        return SPH2D_OK;
    char **names = NULL;
    size_t n = 0, cap = 0;
    struct dirent *e;
    while ((e = readdir(d)) != NULL) {
        if (!is_shared_object_name(e->d_name))
            continue;
        if (grow((void **)&names, &cap, n, sizeof *names) != 0) {
            r->nomem = 1;
            break;
        }
        names[n] = strdup(e->d_name);
        if (names[n] != NULL)
            n++;
        else
            r->nomem = 1;
    }
    closedir(d);
    if (n > 0) /* a stable order: duplicates resolve the same way */
        qsort(names, n, sizeof *names, cmp_str);
    for (size_t k = 0; k < n; k++) {
        char path[PATH_MAX];
        snprintf(path, sizeof path, "%s/%s", dir, names[k]);
        sph2d_error ignored = {0};
        sph2d_registry_load_file(r, path, &ignored);
        free(names[k]);
    }
    free(names);
    return SPH2D_OK;
}

static void load_path_list(sph2d_registry *r, const char *list)
{
    if (list == NULL)
        return;
    char *copy = strdup(list);
    if (copy == NULL)
        return;
    char *save = NULL;
    for (char *tok = strtok_r(copy, ":", &save); tok; tok = strtok_r(NULL, ":", &save))
        if (*tok)
            sph2d_registry_load_dir(r, tok);
    free(copy);
}

/* Loads the plugin folders `rel1` and `rel2` relative to the folder holding `file`. */
static void load_beside(sph2d_registry *r, const char *file, const char *rel1, const char *rel2)
{
    char folder[PATH_MAX];
    snprintf(folder, sizeof folder, "%s", file);
    char *slash = strrchr(folder, '/');
    if (slash == NULL)
        return;
    *slash = '\0';
    char dir[PATH_MAX + 32];
    snprintf(dir, sizeof dir, "%s/%s", folder, rel1);
    sph2d_registry_load_dir(r, dir);
    snprintf(dir, sizeof dir, "%s/%s", folder, rel2);
    sph2d_registry_load_dir(r, dir);
}

int sph2d_plugin_folders_check(const char *label, const char *folders, sph2d_error *err)
{
    for (const char *a = folders; a != NULL && *a != '\0';) {
        const char *b = strchr(a, ':');
        size_t n = b ? (size_t)(b - a) : strlen(a);
        char dir[PATH_MAX];
        if (n > 0 && n < sizeof dir) {
            memcpy(dir, a, n);
            dir[n] = '\0';
            DIR *d = opendir(dir);
            if (d == NULL)
                return sph2d_error_set(err, SPH2D_ERR_INPUT, "%s: '%s' is not a folder sph2d can "
                                       "read (%s); it takes folders separated by ':' (%s = '%s')",
                                       label, dir, strerror(errno), label, folders);
            closedir(d);
        } else if (n > 0) {
            return sph2d_error_set(err, SPH2D_ERR_INPUT, "%s: a folder name of %zu characters, "
                                   "longer than a path can be (%s = '%s')", label, n, label, folders);
        }
        a = b ? b + 1 : a + n;
    }
    return SPH2D_OK;
}

/* Checks one list of the search (see sph2d_plugin_folders_check); a folder that cannot be
 * read is recorded as a refusal, so that the registry says why a plugin is missing. */
static int check_path_list(sph2d_registry *r, const char *label, const char *folders)
{
    sph2d_error e = {0};
    if (sph2d_plugin_folders_check(label, folders, &e) == SPH2D_OK)
        return SPH2D_OK;
    sph2d_error ignored = {0};
    refuse(r, label, &ignored, e.message);
    return e.code;
}

int sph2d_registry_load_search_path(sph2d_registry *r, const char *extra)
{
    const char *env = getenv("SPH2D_PLUGIN_PATH");
    int rc = check_path_list(r, "the extra plugin folders", extra);
    if (check_path_list(r, "SPH2D_PLUGIN_PATH", env) != SPH2D_OK)
        rc = SPH2D_ERR_INPUT;
    load_path_list(r, extra);
    load_path_list(r, env);
    /* The folder beside the running program: build/bin -> build/plugins, and
     * PREFIX/bin -> PREFIX/lib/sph2d/plugins. */
    char exe[PATH_MAX];
    ssize_t len = readlink("/proc/self/exe", exe, sizeof exe - 1);
    if (len > 0) {
        exe[len] = '\0';
        load_beside(r, exe, "../plugins", "../lib/sph2d/plugins");
    }
    /* The folder beside this library, wherever it was installed: LIBDIR/sph2d/plugins, and
     * build/lib -> build/plugins.  No compiled-in prefix: an install can move. */
    Dl_info self;
    if (dladdr((void *)&sph2d_registry_load_search_path, &self) != 0 && self.dli_fname != NULL)
        load_beside(r, self.dli_fname, "sph2d/plugins", "../plugins");
    return rc;
}

size_t sph2d_registry_count(const sph2d_registry *r) { return r->n_pl; }

const sph2d_plugin_descriptor *sph2d_registry_get(const sph2d_registry *r, size_t i,
                                                  const char **file)
{
    if (i >= r->n_pl)
        return NULL;
    if (file)
        *file = r->obj[r->pl[i].object].path;
    return r->pl[i].desc;
}

size_t sph2d_registry_refused_count(const sph2d_registry *r) { return r->n_ref; }

const char *sph2d_registry_refused(const sph2d_registry *r, size_t i, const char **file)
{
    if (i >= r->n_ref)
        return NULL;
    if (file)
        *file = r->ref[i].path;
    return r->ref[i].reason;
}

const sph2d_plugin_descriptor *sph2d_registry_find(const sph2d_registry *r, int kind,
                                                   const char *id, const char **file)
{
    for (size_t k = 0; k < r->n_pl; k++) {
        const sph2d_plugin_descriptor *p = r->pl[k].desc;
        if ((int)p->kind == kind && strcmp(p->id, id) == 0) {
            if (file)
                *file = r->obj[r->pl[k].object].path;
            return p;
        }
    }
    return NULL;
}
