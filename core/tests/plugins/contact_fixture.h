/* A contact law built for the tests, shaped by macros set before inclusion: its id, its
 * answer (CF_RESPOND, a function of (state, batch, out)), its parameters (CF_PARAMS) and
 * create (CF_CREATE, optional), its function table's size, mode and flags. */
#include <math.h>
#include <stddef.h>
#include <string.h>

#include "sph2d/plugin.h"

#ifndef CF_ID
#define CF_ID "fixture"
#endif
#ifndef CF_SIZE /* the function table's struct_size */
#define CF_SIZE sizeof(sph2d_contact_functions)
#endif
#ifndef CF_MODE
#define CF_MODE SPH2D_CONTACT_IMPULSE
#endif
#ifndef CF_FLAGS
#define CF_FLAGS 0u
#endif

#ifndef CF_CREATE
#define CF_CREATE cf_create
/* The state is the host table, for the answer's error messages. */
static int cf_create(const sph2d_host *host, void **state)
{
    *state = (void *)host;
    return SPH2D_OK;
}
#else
static int CF_CREATE(const sph2d_host *host, void **state);
#endif

#ifdef CF_CREATE_ALLOCATES
static void cf_destroy(void *state) { free(state); }
#else
static void cf_destroy(void *state) { (void)state; }
#endif

static int CF_RESPOND(void *state, const sph2d_contact_batch *batch, sph2d_contact_response *out);

static const sph2d_contact_functions cf_functions = {(uint32_t)CF_SIZE, SPH2D_ABI_VERSION, CF_MODE,
                                                    CF_FLAGS, CF_RESPOND};
static const sph2d_plugin_descriptor cf_plugin = {
    SPH2D_HEADER(sph2d_plugin_descriptor), SPH2D_KIND_CONTACT, SPH2D_ABI_VERSION, CF_ID, "0.0.1",
    "a contact law of the tests", "", CF_PARAMS, &cf_functions, CF_CREATE, cf_destroy, NULL};
SPH2D_DEFINE_SINGLE_ENTRY(cf_plugin)
