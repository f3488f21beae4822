/* A plugin object built wrong on purpose, shaped by macros set before inclusion (ABI tests). */
#include <signal.h>
#include <stdlib.h>

#include "sph2d/plugin.h"

#ifndef FX_ID
#define FX_ID "fixture"
#endif
#ifndef FX_LIST_ABI
#define FX_LIST_ABI SPH2D_ABI_VERSION
#endif
#ifndef FX_KIND
#define FX_KIND SPH2D_KIND_KERNEL
#endif
#ifndef FX_SIZE /* the descriptor's struct_size */
#define FX_SIZE sizeof(sph2d_plugin_descriptor)
#endif
#ifndef FX_FUNCTIONS_SIZE /* the function table's struct_size */
#define FX_FUNCTIONS_SIZE sizeof(sph2d_kernel_functions)
#endif
#ifndef FX_KIND_VERSION /* the version its function table follows */
#define FX_KIND_VERSION SPH2D_ABI_VERSION
#endif
#ifndef FX_ENTRY
#define FX_ENTRY sph2d_plugin_entry
#endif
#ifndef FX_ABI /* the descriptor's ABI version */
#define FX_ABI SPH2D_ABI_VERSION
#endif
#ifndef FX_PAD /* bytes a later minor version appended to the descriptor */
#define FX_PAD 0
#endif
#ifndef FX_SPEC_SIZE
#define FX_SPEC_SIZE sizeof(sph2d_param_spec)
#endif
#ifndef FX_SPEC_NAME
#define FX_SPEC_NAME "scale"
#endif
#ifndef FX_SPEC_MIN /* with SPH2D_PARAM_HAS_MIN; the spec's default is 1 */
#define FX_SPEC_MIN 0.0
#endif
#ifndef FX_READ_DEFAULT /* the default create() passes when it reads "scale" */
#define FX_READ_DEFAULT 1.0
#endif

static int fx_create(const sph2d_host *host, void **state)
{
#ifdef FX_WAIT_CREATE
    /* waits for SIGINT or SIGTERM as a load stuck on a slow file system would, then fails as
     * an interrupted call does; the signals are blocked from before the message that says so
     * until sigsuspend, so one sent on that message is never missed (the host is single-
     * threaded while it creates its plugins) */
    sigset_t both, before;
    sigemptyset(&both);
    sigaddset(&both, SIGINT);
    sigaddset(&both, SIGTERM);
    sigprocmask(SIG_BLOCK, &both, &before);
    host->log(host->ctx, SPH2D_LOG_WARN, "create() waits for a signal");
    sigset_t wait = before;
    sigdelset(&wait, SIGINT);
    sigdelset(&wait, SIGTERM);
    sigsuspend(&wait);
    sigprocmask(SIG_SETMASK, &before, NULL);
    host->error(host->ctx, SPH2D_ERR_INTERNAL, "create() was interrupted");
    (void)state;
    return SPH2D_ERR_INTERNAL;
#elif defined(FX_FAIL_CREATE)
    host->error(host->ctx, SPH2D_ERR_PARAM, "deliberate failure in create()");
    (void)state;
    return SPH2D_ERR_PARAM;
#else
#ifdef FX_NEEDS_HOST_EXT /* a host extension it cannot work without (plugin.h, sph2d_host) */
    if (host->get_extension(host->ctx, FX_NEEDS_HOST_EXT) == NULL) {
        host->error(host->ctx, SPH2D_ERR_UNSUPPORTED,
                    "needs the host extension '" FX_NEEDS_HOST_EXT "', which this host lacks");
        return SPH2D_ERR_UNSUPPORTED;
    }
#endif
#ifdef FX_LOG
    host->log(host->ctx, SPH2D_LOG_WARN, "a warning from create()");
#endif
    double scale = 1.0;
    int rc = host->param_double(host->ctx, "scale", FX_READ_DEFAULT, &scale);
    if (rc != SPH2D_OK)
        return rc;
    *state = calloc(1, sizeof(double));
    return *state ? SPH2D_OK : SPH2D_ERR_NOMEM;
#endif
}

static void fx_destroy(void *state) { free(state); }

static int fx_support(void *state, double *q)
{
    (void)state;
    *q = 1.0;
    return SPH2D_OK;
}

/* a box kernel: w = 1/pi inside the unit disc */
static int fx_eval(void *state, size_t n, const double *q, double *w, double *dw)
{
    (void)state;
    for (size_t k = 0; k < n; k++) {
        if (w)
            w[k] = q[k] < 1.0 ? 0.31830988618379067 : 0.0;
        if (dw)
            dw[k] = 0.0;
    }
    return SPH2D_OK;
}

static const sph2d_param_spec fx_scale = {(uint32_t)(FX_SPEC_SIZE), SPH2D_ABI_VERSION, FX_SPEC_NAME,
                                          SPH2D_PARAM_DOUBLE, SPH2D_PARAM_HAS_MIN, 1.0, NULL, FX_SPEC_MIN,
                                          0.0, "1", "a test parameter"};
static const sph2d_param_spec *const fx_params[] = {&fx_scale, NULL};

static const sph2d_kernel_functions fx_functions = {(uint32_t)(FX_FUNCTIONS_SIZE), SPH2D_ABI_VERSION,
                                                    fx_support, fx_eval};

/* the descriptor, and the bytes a later minor version would have appended to it */
static const struct fx_descriptor {
    sph2d_plugin_descriptor desc;
    unsigned char appended[FX_PAD + 1];
} fx_desc = {{(uint32_t)(FX_SIZE), FX_ABI, FX_KIND, FX_KIND_VERSION, FX_ID, "0.0.1",
              "ABI test fixture", "", fx_params, &fx_functions, fx_create, fx_destroy, NULL},
             {0}};

#ifdef FX_SECOND_ID /* a second plugin in the same object */
static const sph2d_plugin_descriptor fx_desc2 = {
    SPH2D_HEADER(sph2d_plugin_descriptor), SPH2D_KIND_KERNEL, SPH2D_ABI_VERSION, FX_SECOND_ID,
    "0.0.1", "ABI test fixture", "", NULL, &fx_functions, fx_create, fx_destroy, NULL};
static const sph2d_plugin_descriptor *const fx_all[] = {&fx_desc.desc, &fx_desc2};
#else
static const sph2d_plugin_descriptor *const fx_all[] = {&fx_desc.desc};
#endif
static const sph2d_plugin_list fx_list = {sizeof(sph2d_plugin_list), FX_LIST_ABI,
                                          sizeof fx_all / sizeof fx_all[0], fx_all};

SPH2D_PLUGIN_EXPORT const sph2d_plugin_list *FX_ENTRY(uint32_t host_abi_version);
SPH2D_PLUGIN_EXPORT const sph2d_plugin_list *FX_ENTRY(uint32_t host_abi_version)
{
    (void)host_abi_version;
    return &fx_list;
}
