/* ABI fixture: an object built for plugin ABI 1.2, as a 1.x source compiled then is.  Its
 * entry answers a host of major 1 with its 1.2 list and any other host with NULL, so a 2.0
 * host must ask again as a 1.x host to name the version in its refusal.  The few 1.2 layouts
 * it needs are written out here (plugin.h 1.2: sph2d_plugin_info, sph2d_kernel_plugin,
 * sph2d_plugin_list); only the fixed-size types come from the 2.0 header. */
#include <stddef.h>
#include <stdint.h>

#include "sph2d/plugin.h" /* SPH2D_PLUGIN_EXPORT, SPH2D_OK */

#define V1_2 ((1u << 16) | 2u)

typedef struct v1_host v1_host; /* never dereferenced: create() does not read parameters */

typedef struct v1_plugin_info { /* 1.2's common descriptor, the first member of each kind's */
    uint32_t struct_size, abi_version, kind, required;
    const char *id, *version, *description, *reference;
    const void *const *params;
    int (*create)(const v1_host *host, void **state);
    void (*destroy)(void *state);
} v1_plugin_info;

typedef struct v1_kernel_plugin {
    v1_plugin_info info;
    int (*support)(void *state, double *q_max);
    int (*evaluate)(void *state, size_t n, const double *q, double *w, double *dwdq);
} v1_kernel_plugin;

typedef struct v1_plugin_list {
    uint32_t struct_size, abi_version;
    size_t count;
    const v1_plugin_info *const *plugins;
} v1_plugin_list;

static int old_create(const v1_host *host, void **state)
{
    (void)host;
    *state = NULL;
    return SPH2D_OK;
}

static void old_destroy(void *state) { (void)state; }

static int old_support(void *state, double *q_max)
{
    (void)state;
    *q_max = 1.0;
    return SPH2D_OK;
}

/* a box kernel: w = 1/pi inside the unit disc */
static int old_evaluate(void *state, size_t n, const double *q, double *w, double *dwdq)
{
    (void)state;
    for (size_t k = 0; k < n; k++) {
        if (w)
            w[k] = q[k] < 1.0 ? 0.31830988618379067 : 0.0;
        if (dwdq)
            dwdq[k] = 0.0;
    }
    return SPH2D_OK;
}

static const v1_kernel_plugin old_kernel = {
    {sizeof(v1_kernel_plugin), V1_2, 1u /* kernel */, 0u, "old_box", "1.0.0",
     "a kernel built for ABI 1.2", "", NULL, old_create, old_destroy},
    old_support,
    old_evaluate};
static const v1_plugin_info *const old_all[] = {&old_kernel.info};
static const v1_plugin_list old_list = {sizeof(v1_plugin_list), V1_2, 1, old_all};

SPH2D_PLUGIN_EXPORT const void *sph2d_plugin_entry(uint32_t host_abi_version);
SPH2D_PLUGIN_EXPORT const void *sph2d_plugin_entry(uint32_t host_abi_version)
{
    return (host_abi_version >> 16) == 1u ? &old_list : NULL; /* 1.2's SPH2D_DEFINE_ENTRY */
}
