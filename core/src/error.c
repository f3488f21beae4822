/* Error records and the mapping of status codes to names and exit codes. */
#include <stdarg.h>
#include <stdio.h>
#include <string.h>

#include "sph2d/sph2d.h"
#include "log.h"

int sph2d_error_set(sph2d_error *err, int code, const char *fmt, ...)
{
    if (err == NULL || err->code != 0)
        return code; /* keep the first failure: it is the cause */
    err->code = code;
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(err->message, sizeof err->message, fmt, ap);
    va_end(ap);
    return code;
}

void sph2d_error_clear(sph2d_error *err)
{
    if (err != NULL) {
        err->code = 0;
        err->message[0] = '\0';
    }
}

int sph2d_exit_code(int status)
{
    switch (status) {
    case SPH2D_OK: return 0;
    case SPH2D_ERR_INPUT:
    case SPH2D_ERR_PARAM:
    case SPH2D_ERR_PLUGIN:
    case SPH2D_ERR_ABI: return 2;
    case SPH2D_ERR_UNSTABLE:
    case SPH2D_ERR_DOMAIN: return 3;
    default: return 1;
    }
}

const char *sph2d_status_name(int status)
{
    switch (status) {
    case SPH2D_OK: return "ok";
    case SPH2D_ERR_PARAM: return "parameter error";
    case SPH2D_ERR_NOMEM: return "out of memory";
    case SPH2D_ERR_DOMAIN: return "value outside the law's domain";
    case SPH2D_ERR_UNSUPPORTED: return "unsupported";
    case SPH2D_ERR_INTERNAL: return "internal error";
    case SPH2D_ERR_ABI: return "ABI mismatch";
    case SPH2D_ERR_INPUT: return "input error";
    case SPH2D_ERR_IO: return "I/O error";
    case SPH2D_ERR_UNSTABLE: return "instability";
    case SPH2D_ERR_INTERRUPTED: return "interrupted";
    case SPH2D_ERR_PLUGIN: return "plugin error";
    default: return "unknown status";
    }
}

/* ------------------------------------------------------------------ log handler */

static sph2d_log_fn g_log_fn = NULL;
static void *g_log_user = NULL;

void sph2d_set_log_handler(sph2d_log_fn fn, void *user)
{
    g_log_fn = fn;
    g_log_user = user;
}

void sph2d_log_message(int level, const char *source, const char *message)
{
    sph2d_log_fn fn = g_log_fn;
    if (fn != NULL)
        fn(g_log_user, level, source ? source : "", message ? message : "");
}
