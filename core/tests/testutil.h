/* Helpers shared by the CMocka tests: build paths, a mock host table, plugin loading. */
#ifndef SPH2D_TESTUTIL_H
#define SPH2D_TESTUTIL_H

#include <dlfcn.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>

#include "sph2d/plugin.h"
#include "sph2d/sph2d.h"

/* The build folder (make test sets SPH2D_BUILD), default "build". */
static inline const char *tu_build_dir(void)
{
    const char *b = getenv("SPH2D_BUILD");
    return (b && *b) ? b : "build";
}

/* "<build>/<rel>" in a static buffer (one at a time). */
static inline const char *tu_path(const char *rel)
{
    static char buf[4096];
    snprintf(buf, sizeof buf, "%s/%s", tu_build_dir(), rel);
    return buf;
}

/* A scratch file name under <build>/tests/tmp, unique per test binary and tag. */
static inline const char *tu_tmpfile(const char *tag)
{
    static char buf[4096];
    snprintf(buf, sizeof buf, "%s/tests/tmp", tu_build_dir());
    char cmd[4200];
    snprintf(cmd, sizeof cmd, "mkdir -p '%s'", buf);
    if (system(cmd) != 0)
        return NULL;
    snprintf(buf, sizeof buf, "%s/tests/tmp/%s", tu_build_dir(), tag);
    return buf;
}

/* A mock host: parameters from a small name/value table, messages kept for checks. */
typedef struct tu_host_ctx {
    const char *names[16];
    double values[16];
    const char *strings[16]; /* non-NULL: a string parameter */
    int n;
    char last_error[1024];
    int last_status;
} tu_host_ctx;

/* Looks up parameter `name`, of kind string (want_string) or number: *k is its last entry
 * (-1 when there is none); SPH2D_ERR_PARAM at the first entry of that name of the other kind
 * (*k then the last matching entry before it). */
static inline int tu_lookup(const tu_host_ctx *c, const char *name, int want_string, int *k)
{
    *k = -1;
    for (int j = 0; j < c->n; j++)
        if (strcmp(c->names[j], name) == 0) {
            if ((c->strings[j] != NULL) != (want_string != 0))
                return SPH2D_ERR_PARAM;
            *k = j;
        }
    return SPH2D_OK;
}

static inline int tu_param_double(void *ctx, const char *name, double def, double *out)
{
    const tu_host_ctx *c = ctx;
    int k, rc = tu_lookup(c, name, 0, &k);
    *out = k >= 0 ? c->values[k] : def;
    return rc;
}

static inline int tu_param_int(void *ctx, const char *name, int64_t def, int64_t *out)
{
    const tu_host_ctx *c = ctx;
    int k, rc = tu_lookup(c, name, 0, &k);
    *out = k >= 0 ? (int64_t)c->values[k] : def;
    return rc;
}

static inline int tu_param_string(void *ctx, const char *name, const char *def, const char **out)
{
    const tu_host_ctx *c = ctx;
    int k, rc = tu_lookup(c, name, 1, &k);
    *out = k >= 0 ? c->strings[k] : def;
    return rc;
}

static inline void tu_log(void *ctx, int level, const char *msg)
{
    (void)ctx;
    (void)level;
    (void)msg;
}

static inline void tu_error(void *ctx, int status, const char *msg)
{
    tu_host_ctx *c = ctx;
    c->last_status = status;
    snprintf(c->last_error, sizeof c->last_error, "%s", msg);
}

static inline const void *tu_get_extension(void *ctx, const char *id)
{
    (void)ctx;
    (void)id;
    return NULL; /* as the host: ABI 2.0 defines no host extension */
}

static inline sph2d_host tu_host(tu_host_ctx *ctx)
{
    sph2d_host h = {SPH2D_HEADER(sph2d_host), ctx,    tu_param_double, tu_param_int,
                    tu_param_string,          tu_log, tu_error,        tu_get_extension};
    return h;
}

/* A block of n values `in` of material 0, for an EOS call (a compound literal: &TU_EOS_BLOCK(...)
 * is the pointer a call takes). */
#define TU_EOS_BLOCK(n, in) ((sph2d_eos_block){SPH2D_HEADER(sph2d_eos_block), (n), 0, (in)})

static inline void tu_set(tu_host_ctx *c, const char *name, double v)
{
    c->names[c->n] = name;
    c->values[c->n] = v;
    c->strings[c->n] = NULL;
    c->n++;
}

/* Opens <build>/plugins/<name>.so and returns the descriptor of kind/id (the handle stays
 * open for the life of the test binary). */
static inline const sph2d_plugin_descriptor *tu_plugin(const char *so_name, int kind, const char *id)
{
    char rel[512];
    snprintf(rel, sizeof rel, "plugins/%s.so", so_name);
    void *hd = dlopen(tu_path(rel), RTLD_NOW | RTLD_LOCAL);
    if (hd == NULL) {
        fprintf(stderr, "dlopen %s: %s\n", tu_path(rel), dlerror());
        return NULL;
    }
    void *sym = dlsym(hd, SPH2D_ENTRY_SYMBOL);
    if (sym == NULL)
        return NULL;
    sph2d_plugin_entry_fn entry;
    memcpy(&entry, &sym, sizeof entry);
    const sph2d_plugin_list *list = entry(SPH2D_ABI_VERSION);
    for (size_t k = 0; list && k < list->count; k++)
        if ((int)list->plugins[k]->kind == kind && strcmp(list->plugins[k]->id, id) == 0)
            return list->plugins[k];
    return NULL;
}

#endif
