/* sph2d plugin ABI, version 1.2: the one header a kernel, EOS, rheology or contact plugin needs. */
#ifndef SPH2D_PLUGIN_H
#define SPH2D_PLUGIN_H

/*
 * Rules of this ABI (MUST / SHOULD as in RFC 2119).
 *
 * Discovery.  A plugin shared object MUST export exactly one entry symbol, the function
 * SPH2D_ENTRY_SYMBOL, of type sph2d_plugin_entry_fn.  It returns a pointer to a static,
 * const sph2d_plugin_list describing every plugin the object holds (one object may hold
 * several plugins, of any kinds).  The host never looks up any other symbol, and a plugin
 * MUST NOT link against the host library: everything it may call on the host comes in the
 * sph2d_host table handed to create().
 *
 * Versioning.  Every public struct starts with `struct_size` (sizeof the whole struct as
 * the side that filled it was compiled) and `abi_version` (SPH2D_ABI_VERSION at that
 * time).  Evolution is append-only: new fields only go at the end of a struct, and a
 * reader MUST NOT read a field that lies beyond the struct_size it was given.  A host
 * refuses an object whose major version differs from its own, and a struct smaller than
 * the size it had in version 1.0 (SPH2D_*_SIZE_V1_0).  Minor versions add fields only.
 * 1.1 added the contact descriptor's mode, flags and respond().  1.2 gave the former
 * info.reserved a meaning (info.required: host capabilities a plugin needs), checks every
 * parameter spec at load and the defaults a plugin reads against them at create(), and
 * makes this header compile as C++ too.
 *
 * Errors.  Every function that can fail returns an int status (SPH2D_OK or one of the
 * sph2d_status codes), and SHOULD explain a failure with host->error() before returning.
 * A plugin MUST NOT call abort(), exit(), longjmp() or throw across this ABI, and MUST
 * NOT print to stdout/stderr itself (use host->log).
 *
 * State and threads.  create() returns an opaque state owned by the plugin, released by
 * destroy().  The hot calls (kernel evaluate, EOS pressure, rheology pair_terms/stress)
 * MAY be called concurrently from several threads with the same state: they MUST NOT
 * modify the state, and MUST be deterministic (the same inputs give the same outputs,
 * bit for bit).  create(), destroy() and the contact call respond() are called from one
 * thread.
 *
 * Units.  SI throughout, in 2D: mass is kg per metre of depth (kg/m), force N/m, etc.
 * Every field below names its unit in [brackets]; [1] is dimensionless.
 *
 * Ownership.  Input arrays are owned by the host and valid for the duration of the call;
 * output arrays are owned by the host, sized by the host, and written by the plugin.
 * Strings in descriptors are static, owned by the plugin object.
 */

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

/* ------------------------------------------------------------------ versions */

#define SPH2D_ABI_MAJOR_NUM 1 /* the same as plain numbers, for the preprocessor */
#define SPH2D_ABI_MINOR_NUM 2
#define SPH2D_ABI_MAJOR 1u
#define SPH2D_ABI_MINOR 2u
/* major in the high 16 bits, minor in the low 16 bits */
#define SPH2D_ABI_VERSION ((SPH2D_ABI_MAJOR << 16) | SPH2D_ABI_MINOR)
#define SPH2D_ABI_MAJOR_OF(v) ((uint32_t)(v) >> 16)
#define SPH2D_ABI_MINOR_OF(v) ((uint32_t)(v)&0xffffu)

/* The one symbol a plugin object exports. */
#define SPH2D_ENTRY_SYMBOL "sph2d_plugin_entry"

#if defined(__GNUC__)
#define SPH2D_PLUGIN_EXPORT __attribute__((visibility("default")))
#else
#define SPH2D_PLUGIN_EXPORT
#endif

/* Opens every public struct: fill with SPH2D_HEADER(type). */
#define SPH2D_HEADER(type) (uint32_t) sizeof(type), (uint32_t)SPH2D_ABI_VERSION

/* True when a struct given with `size` bytes holds the member `field` of `type`:
 * readers use it before touching a field appended after version 1.0. */
#define SPH2D_HAS_FIELD(type, size, field) \
    ((size) >= offsetof(type, field) + sizeof(((type *)0)->field))

/* ------------------------------------------------------------------ status codes */

typedef enum sph2d_status {
    SPH2D_OK = 0,
    SPH2D_ERR_PARAM = 1,       /* a parameter is missing, of the wrong type or out of range */
    SPH2D_ERR_NOMEM = 2,       /* an allocation failed */
    SPH2D_ERR_DOMAIN = 3,      /* an input value lies outside the law's domain (e.g. rho <= 0) */
    SPH2D_ERR_UNSUPPORTED = 4, /* the call or capability is not provided */
    SPH2D_ERR_INTERNAL = 5,    /* anything else; the message says what */
    SPH2D_ERR_ABI = 6          /* version or layout mismatch */
} sph2d_status;

/* Layout checks that compile as C11 and as C++11 and later (plugins may be written in C++). */
#ifdef __cplusplus
#define SPH2D_STATIC_ASSERT(cond, msg) static_assert(cond, msg)
#else
#define SPH2D_STATIC_ASSERT(cond, msg) _Static_assert(cond, msg)
#endif

/* The particle kinds a plugin sees (sph2d_pair_batch kind_a and kind_b, the case file's
 * /particles/kind): a fluid particle (continuity, momentum, EOS), or a boundary particle (a
 * fixed wall, or a rigid body's surface; its density and pressure come from the wall
 * model).  Later phases (solid, granular) take new values: a plugin MUST treat a kind it does
 * not know like a boundary, or refuse it with an error. */
enum { SPH2D_PARTICLE_FLUID = 0, SPH2D_PARTICLE_BOUNDARY = 1 };

/* Host capabilities a plugin can require (sph2d_plugin_info.required): a host refuses a
 * plugin requiring a bit it does not know, rather than run it wrong.  ABI 1.2 defines none:
 * a plugin needing a feature of a later host sets that host's bit. */
#define SPH2D_HOST_CAPABILITIES 0u

/* Plugin kinds. */
typedef enum sph2d_kind {
    SPH2D_KIND_KERNEL = 1,   /* smoothing kernel W(q) */
    SPH2D_KIND_EOS = 2,      /* equation of state p(rho) */
    SPH2D_KIND_RHEOLOGY = 3, /* viscous / deviatoric stress */
    SPH2D_KIND_CONTACT = 4   /* solid-solid contact resolution */
} sph2d_kind;

/* Log levels for host->log. */
typedef enum sph2d_log_level {
    SPH2D_LOG_DEBUG = 0,
    SPH2D_LOG_INFO = 1,
    SPH2D_LOG_WARN = 2,
    SPH2D_LOG_ERROR = 3
} sph2d_log_level;

/* ------------------------------------------------------------------ parameters */

typedef enum sph2d_param_type {
    SPH2D_PARAM_DOUBLE = 1, /* IEEE double; an integer value in the case file is accepted */
    SPH2D_PARAM_INT = 2,    /* 64-bit signed integer */
    SPH2D_PARAM_STRING = 3  /* UTF-8 string */
} sph2d_param_type;

/* Bits of sph2d_param_spec.flags: which bounds apply to a numeric parameter. */
#define SPH2D_PARAM_HAS_MIN 0x1u       /* value >= min */
#define SPH2D_PARAM_HAS_MAX 0x2u       /* value <= max */
#define SPH2D_PARAM_MIN_EXCLUSIVE 0x4u /* with HAS_MIN: value > min */
#define SPH2D_PARAM_REQUIRED 0x8u      /* no default: the case file must give it */

/* One parameter a plugin accepts.  The host checks a case's plugin parameters against
 * this list before create(): an unknown name, a wrong type or a value out of bounds is
 * refused with a message naming the parameter, so create() sees only valid values. */
typedef struct sph2d_param_spec {
    uint32_t struct_size;       /* sizeof(sph2d_param_spec) */
    uint32_t abi_version;       /* SPH2D_ABI_VERSION */
    const char *name;           /* lower_snake_case, unique within the plugin */
    uint32_t type;              /* sph2d_param_type */
    uint32_t flags;             /* SPH2D_PARAM_* bits */
    double default_value;       /* default of a DOUBLE or INT parameter [unit] */
    const char *default_string; /* default of a STRING parameter, or NULL */
    double min;                 /* lower bound when SPH2D_PARAM_HAS_MIN [unit] */
    double max;                 /* upper bound when SPH2D_PARAM_HAS_MAX [unit] */
    const char *unit;           /* SI unit, "1" when dimensionless, "" for strings */
    const char *description;    /* one line */
} sph2d_param_spec;

/* ------------------------------------------------------------------ the host table */

/* Callbacks the host gives a plugin.  The table and its ctx stay valid from create()
 * until destroy() returns; the plugin MAY keep the pointer in its state.  All callbacks
 * are safe to call from any thread. */
typedef struct sph2d_host {
    uint32_t struct_size; /* sizeof(sph2d_host) */
    uint32_t abi_version; /* SPH2D_ABI_VERSION */
    void *ctx;            /* host-owned and opaque: pass it back as the first argument */

    /* Parameter lookup by name (meaningful during create() only).  When the case gives
     * the parameter, *out receives its value; otherwise *out receives `def`.  Returns
     * SPH2D_ERR_PARAM, and records a message naming the parameter, when the value given
     * has another type.  A string returned in *out is host-owned and stays valid until
     * destroy(). */
    int (*param_double)(void *ctx, const char *name, double def, double *out);
    int (*param_int)(void *ctx, const char *name, int64_t def, int64_t *out);
    int (*param_string)(void *ctx, const char *name, const char *def, const char **out);

    /* A line of log output (no trailing newline needed); level is sph2d_log_level. */
    void (*log)(void *ctx, int level, const char *message);

    /* Records why the call about to return `status` failed.  The host prefixes it with the
     * plugin's id and shows it to the user; the message is copied. */
    void (*error)(void *ctx, int status, const char *message);
} sph2d_host;

/* ------------------------------------------------------------------ common descriptor */

/* Opens every kind-specific descriptor (it is their first member). */
typedef struct sph2d_plugin_info {
    uint32_t struct_size;   /* sizeof the whole kind-specific descriptor */
    uint32_t abi_version;   /* SPH2D_ABI_VERSION the plugin was built with */
    uint32_t kind;          /* sph2d_kind */
    uint32_t required;      /* host capabilities it needs (SPH2D_HOST_CAPABILITIES), 0 for
                               none.  Before ABI 1.2 this was `reserved`, always 0: objects
                               built then load unchanged, and a source that set
                               `.reserved = 0` drops that line (0 is what it gets) */
    const char *id;         /* [a-z0-9_-]+, unique per kind among loaded plugins */
    const char *version;    /* the plugin's own version, e.g. "1.2.0" */
    const char *description; /* one line */
    const char *reference;  /* the publication the law comes from (and equation), or "" */
    /* The parameters it accepts: NULL-terminated array, static; NULL when none. */
    const sph2d_param_spec *const *params;

    /* Makes an instance.  Reads its parameters through host->param_*, stores *state.
     * MAY keep `host`.  On failure returns non-zero after host->error(); *state is then
     * ignored and destroy() not called. */
    int (*create)(const sph2d_host *host, void **state);
    /* Releases an instance made by create().  MUST accept NULL. */
    void (*destroy)(void *state);
} sph2d_plugin_info;

/* ------------------------------------------------------------------ kernel */

/* A smoothing kernel in 2D.  With q = r/h, the host uses
 *     W(r, h) = w(q) / h^2            [m^-2]
 *     dW/dr   = (dw/dq)(q) / h^3      [m^-3]
 * so w MUST include the 2D normalisation: the integral of w(|x|) over the plane is 1.
 * The host samples evaluate() once, at start, into a table it interpolates in its inner
 * loop; evaluate() is not on the hot path. */
typedef struct sph2d_kernel_plugin {
    sph2d_plugin_info info; /* info.kind == SPH2D_KIND_KERNEL */

    /* The support radius in units of h [1]: w(q) = 0 for q >= *q_max. */
    int (*support)(void *state, double *q_max);
    /* w(q) [1] and dw/dq [1] for n values q >= 0 [1].  Either output MAY be NULL. */
    int (*evaluate)(void *state, size_t n, const double *q, double *w, double *dwdq);
} sph2d_kernel_plugin;

/* ------------------------------------------------------------------ equation of state */

/* p(rho) for one phase.  Called on arrays of particles (batched). */
typedef struct sph2d_eos_plugin {
    sph2d_plugin_info info; /* info.kind == SPH2D_KIND_EOS */

    /* Reference density rho0 [kg m^-3] and reference sound speed c0 [m s^-1] of the
     * instance: the host uses them for the time step, diagnostics and initial state. */
    int (*reference)(void *state, double *rho0, double *c0);
    /* Pressure p [Pa] and sound speed c [m s^-1] for n densities rho [kg m^-3].
     * c MAY be NULL (only p wanted).  Returns SPH2D_ERR_DOMAIN for rho <= 0 or NaN. */
    int (*pressure)(void *state, size_t n, const double *rho, double *p, double *c);
    /* The inverse: density rho [kg m^-3] for n pressures p [Pa] (hydrostatic start).
     * Returns SPH2D_ERR_DOMAIN where no density gives that pressure. */
    int (*density)(void *state, size_t n, const double *p, double *rho);
    /* OPTIONAL (NULL allowed): specific internal energy e(rho) = integral from rho0 to rho
     * of p/rho'^2 drho' [J kg^-1], for the energy diagnostics.  When NULL the host
     * integrates p/rho^2 numerically through pressure(). */
    int (*internal_energy)(void *state, size_t n, const double *rho, double *e);
} sph2d_eos_plugin;

/* ------------------------------------------------------------------ rheology */

/* What a rheology instance needs and gives, filled by its query() call. */
#define SPH2D_RHEO_PAIR_TERMS 0x1u     /* provides pair_terms() (Pi_ab and/or visc_ab) */
#define SPH2D_RHEO_NEEDS_GRADIENT 0x2u /* stress() wants the velocity gradient */
#define SPH2D_RHEO_STRESS 0x4u         /* provides stress() (per-particle deviatoric S) */
#define SPH2D_RHEO_STRESS_RATE 0x8u    /* with STRESS: stress() returns dS/dt, which the host
                                          integrates (elasticity, Jaumann rate); without it,
                                          stress() returns S itself (viscous laws) */
#define SPH2D_RHEO_ARTIFICIAL_STRESS 0x10u /* stress() also returns Monaghan's (2000)
                                              artificial stress R; the host adds
                                              (R_a + R_b) f_ab^n with f = W(r)/W(dx) */

typedef struct sph2d_rheology_caps {
    uint32_t struct_size;           /* sizeof(sph2d_rheology_caps), set by the host */
    uint32_t abi_version;           /* set by the host */
    uint32_t flags;                 /* SPH2D_RHEO_* bits, set by the plugin */
    uint32_t reserved;              /* 0 */
    double max_kinematic_viscosity; /* upper bound of nu for the viscous dt limit
                                       dt <= 0.125 h^2 / nu [m^2 s^-1]; 0 if none */
    double artificial_stress_n;     /* exponent n of f_ab^n, with ARTIFICIAL_STRESS [1] */
} sph2d_rheology_caps;

/* Particle a and a block of n of its neighbours b, for pair_terms().  Vectors are
 * x_ab = x_a - x_b and v_ab = v_a - v_b.  The kernel gradient is grad_a W_ab = x_ab * F_ab,
 * with F_ab = (dW/dr)/r <= 0. */
typedef struct sph2d_pair_block {
    uint32_t struct_size; /* sizeof(sph2d_pair_block) */
    uint32_t abi_version; /* SPH2D_ABI_VERSION */
    size_t n;             /* pairs in the block */
    double h;             /* smoothing length [m] */
    double rho_a;         /* density of a [kg m^-3] */
    double p_a;           /* pressure of a [Pa] */
    double c_a;           /* sound speed of a [m s^-1] */
    uint32_t kind_a;      /* particle kind of a (SPH2D_PARTICLE_FLUID, _BOUNDARY, ...) */
    uint32_t reserved;    /* 0 */
    const double *dx, *dy;   /* x_ab [m], n each */
    const double *r2;        /* |x_ab|^2 [m^2] */
    const double *dvx, *dvy; /* v_ab [m s^-1] */
    const double *rho_b;     /* [kg m^-3] */
    const double *p_b;       /* [Pa] */
    const double *c_b;       /* [m s^-1] */
    const double *mass_b;    /* [kg m^-1] */
    const double *f;         /* F_ab [m^-4] */
    const uint8_t *kind_b;   /* particle kind of each b (SPH2D_PARTICLE_*) */
} sph2d_pair_block;

/* Outputs of pair_terms(), n each, host-owned.  The host adds to a's acceleration
 *     dv_a/dt += - sum_b m_b pi_ab grad_a W_ab  +  sum_b m_b visc_ab v_ab
 * so pi [m^5 kg^-1 s^-2] is an artificial-viscosity-like term (Monaghan 1992) and visc
 * [m^2 kg^-1 s^-1] a coefficient on v_ab (laminar viscosity, Lo & Shao 2002).  The host
 * zeroes both before the call; a plugin writes the ones it provides. */
typedef struct sph2d_pair_terms {
    uint32_t struct_size; /* sizeof(sph2d_pair_terms) */
    uint32_t abi_version; /* SPH2D_ABI_VERSION */
    double *pi;           /* Pi_ab */
    double *visc;         /* coefficient on v_ab */
} sph2d_pair_terms;

/* n particles for stress().  Tensors are 2D symmetric, stored xx, xy, yy. */
typedef struct sph2d_particle_block {
    uint32_t struct_size; /* sizeof(sph2d_particle_block) */
    uint32_t abi_version; /* SPH2D_ABI_VERSION */
    size_t n;             /* particles in the block */
    double time;          /* simulated time [s] */
    double dt;            /* time step [s] */
    double h;             /* smoothing length [m] */
    const double *rho;    /* [kg m^-3] */
    const double *p;      /* [Pa] */
    /* velocity gradient d v_i / d x_j [s^-1], with NEEDS_GRADIENT (else NULL) */
    const double *dudx, *dudy, *dvdx, *dvdy;
    /* current deviatoric stress S [Pa], host-owned per-particle state */
    const double *sxx, *sxy, *syy;
} sph2d_particle_block;

/* Outputs of stress(), n each, host-owned. */
typedef struct sph2d_stress_out {
    uint32_t struct_size;   /* sizeof(sph2d_stress_out) */
    uint32_t abi_version;   /* SPH2D_ABI_VERSION */
    double *sxx, *sxy, *syy; /* S [Pa], or dS/dt [Pa s^-1] with STRESS_RATE */
    double *rxx, *rxy, *ryy; /* artificial stress R [Pa], with ARTIFICIAL_STRESS (else NULL) */
    double *nu;              /* effective kinematic viscosity [m^2 s^-1] (MAY be NULL) */
} sph2d_stress_out;

/* The viscous / deviatoric part of the stress tensor sigma = -p I + S. */
typedef struct sph2d_rheology_plugin {
    sph2d_plugin_info info; /* info.kind == SPH2D_KIND_RHEOLOGY */

    /* What the instance needs and provides (called once after create()). */
    int (*query)(void *state, sph2d_rheology_caps *caps);
    /* Pair terms for a block (SPH2D_RHEO_PAIR_TERMS); NULL when not provided. */
    int (*pair_terms)(void *state, const sph2d_pair_block *block, sph2d_pair_terms *out);
    /* Per-particle stress (SPH2D_RHEO_STRESS); NULL when not provided. */
    int (*stress)(void *state, const sph2d_particle_block *block, sph2d_stress_out *out);
} sph2d_rheology_plugin;

/* ------------------------------------------------------------------ contact */

/* Solid-solid contact between rigid bodies and walls (Cebron & Sigrist section 4.1).
 *
 * ABI 1.1 made this part real.  In 1.0 the descriptor had one per-body call, resolve(),
 * that no host ever made; 1.1 appends a batched call, respond(), and the law's mode, so
 * that kernel, EOS and rheology plugins built against 1.0 still load unchanged.  A contact
 * descriptor smaller than SPH2D_CONTACT_PLUGIN_SIZE_V1_1 (built against 1.0) is refused.
 * The 1.0 types sph2d_body_state, sph2d_contact_in and sph2d_contact_out stay declared so
 * that 1.0 sources compile; the host never uses them, and `resolve` SHOULD be NULL.
 *
 * What the host does.  It finds the contacts (core/src/bodies/contact_detect.c): for every
 * free body, the wall (the boundary particles of no body) and every other body whose
 * surface lies within one particle spacing of the body's outline.  One contact per pair of
 * sides, at the point of the body's outline nearest to the other side's nearest boundary
 * particle.  The other side's surface is taken half a spacing beyond its particles'
 * centres, where the case builders put the face (a wall's particles, like a body's shells,
 * start dx/2 inside it), so gap = 0 is the seed's criterion "distance between the body's
 * and the wall's particles equal to the initial spacing".  Then:
 *   - an IMPULSE law is called once per time step, after the step, with the state at its
 *     end; the host sets each movable side's velocity (and, with SPH2D_CONTACT_SHIFTS, its
 *     centre) to what the law returns, and places the body's particles again;
 *   - a FORCE law is called at every force evaluation of the step, with the state of that
 *     evaluation; the host adds the force at the contact point (and its moment) to the
 *     body's load, and the opposite to the other side's when it is a free body.
 * With several contacts on one body in a batch, each response is computed from the same
 * state (the batch's), and the host adds up their changes.  A fixed degree of freedom of a
 * body (its case's `fixed` mask) is never changed, whatever the law returns.
 * A response that is not finite, or a status other than SPH2D_OK, stops the run (the host
 * names the plugin, the body and the step; the frames written so far stay readable). */

#define SPH2D_CONTACT_WALL (-1) /* sph2d_contact_side.body of the walls */

/* How a law acts (sph2d_contact_plugin.mode). */
typedef enum sph2d_contact_mode {
    SPH2D_CONTACT_IMPULSE = 1, /* returns corrected velocities after the step */
    SPH2D_CONTACT_FORCE = 2    /* returns a force in every force evaluation */
} sph2d_contact_mode;

/* Bits of sph2d_contact_plugin.flags. */
#define SPH2D_CONTACT_SHIFTS 0x1u /* IMPULSE: the law also returns position corrections */

/* One side of a contact. */
typedef struct sph2d_contact_side {
    int32_t body;        /* the body's index in the case (/bodies order), or SPH2D_CONTACT_WALL */
    uint32_t movable;    /* 1 for a free body; 0 for the walls and imposed bodies, which the
                            contact does not move (their inverse mass and inertia are 0) */
    double x, y;         /* centre of mass G [m]; the walls: the contact point */
    double vx, vy;       /* velocity of G [m s^-1] (0 for the walls) */
    double omega;        /* angular velocity, counter-clockwise [rad s^-1] */
    double inv_mass;     /* 1/M [m kg^-1], 0 when not movable */
    double inv_inertia;  /* 1/I_G [(kg m)^-1], 0 when not movable or its rotation is fixed */
    double fx, fy;       /* its load without contact: fluid, gravity and the case's external
                            load, at the last force evaluation [N m^-1] */
    double torque;       /* the moment of that load about G [N] */
} sph2d_contact_side;

/* One contact found by the host. */
typedef struct sph2d_contact_pair {
    double px, py;          /* contact point, on the body's outline [m] */
    double nx, ny;          /* unit normal, from the other side towards the body [1] */
    double gap;             /* distance between the surfaces along n, < 0 when they
                               overlap [m]; the host reports gap < spacing */
    sph2d_contact_side a;   /* the body (always a free body with an outline) */
    sph2d_contact_side b;   /* the other side: SPH2D_CONTACT_WALL or another body */
} sph2d_contact_pair;

/* A law's answer to one contact.  The host fills the velocities with the pair's and zeroes
 * the rest before the call, so a law that leaves a contact alone may skip it. */
typedef struct sph2d_contact_response {
    uint32_t active;           /* 1 when the law acted on this contact (reported in output) */
    uint32_t reserved;         /* 0 */
    double vx_a, vy_a, omega_a; /* IMPULSE: the body's corrected velocities */
    double vx_b, vy_b, omega_b; /* IMPULSE: the other side's (ignored when not movable) */
    double sx_a, sy_a;         /* SHIFTS: displacement of the body's centre [m] */
    double sx_b, sy_b;         /* SHIFTS: the other side's (ignored when not movable) */
    double fx, fy;             /* FORCE: force on the body at the contact point [N m^-1];
                                  the other side receives -F at the same point */
    double torque;             /* FORCE: an extra couple on the body [N] (rolling
                                  resistance, say); the other side receives its opposite */
} sph2d_contact_response;

/* The contacts of one call.  Arrays are strided: element i of `pairs` is at byte offset
 * i * pair_size, of `out` at i * response_size (use the accessors below), so that the
 * element structs may grow at their ends in later minor versions. */
typedef struct sph2d_contact_batch {
    uint32_t struct_size;            /* sizeof(sph2d_contact_batch) */
    uint32_t abi_version;            /* SPH2D_ABI_VERSION */
    size_t n;                        /* contacts in the batch (>= 1) */
    size_t pair_size;                /* sizeof(sph2d_contact_pair) as the host filled it */
    size_t response_size;            /* sizeof(sph2d_contact_response) likewise */
    const sph2d_contact_pair *pairs; /* n, host-owned */
    double time;                     /* simulated time of the state [s] */
    double dt;                       /* the step's time step [s] */
    double spacing;                  /* the case's initial particle spacing dx [m] */
    double gravity_x, gravity_y;     /* [m s^-2] */
    uint32_t stage;                  /* FORCE: which force evaluation of the step (0, 1);
                                        IMPULSE: 0 */
    uint32_t reserved;               /* 0 */
} sph2d_contact_batch;

static inline const sph2d_contact_pair *sph2d_contact_pair_at(const sph2d_contact_batch *b,
                                                              size_t i)
{
    return (const sph2d_contact_pair *)(const void *)((const char *)b->pairs + i * b->pair_size);
}

static inline sph2d_contact_response *sph2d_contact_response_at(const sph2d_contact_batch *b,
                                                                sph2d_contact_response *out,
                                                                size_t i)
{
    return (sph2d_contact_response *)(void *)((char *)out + i * b->response_size);
}

/* The velocity of side q's material point (px, py): V + omega e_z x (p - G) [m s^-1]. */
static inline void sph2d_contact_point_velocity(const sph2d_contact_side *q, double px, double py,
                                                double *ux, double *uy)
{
    *ux = q->vx - q->omega * (py - q->y);
    *uy = q->vy + q->omega * (px - q->x);
}

/* ABI 1.0's per-body contact types: never used by a host (see above). */
typedef struct sph2d_body_state {
    uint32_t struct_size; /* sizeof(sph2d_body_state) */
    uint32_t abi_version; /* SPH2D_ABI_VERSION */
    double mass;          /* [kg m^-1] */
    double inertia;       /* about the centre of mass [kg m] */
    double x, y;          /* centre of mass [m] */
    double theta;         /* orientation [rad] */
    double vx, vy;        /* velocity of the centre of mass [m s^-1] */
    double omega;         /* angular velocity, counter-clockwise [rad s^-1] */
} sph2d_body_state;

typedef struct sph2d_contact_in {
    uint32_t struct_size;    /* sizeof(sph2d_contact_in) */
    uint32_t abi_version;    /* SPH2D_ABI_VERSION */
    sph2d_body_state body;   /* the body */
    double nx, ny;           /* unit contact normal [1] */
    double px, py;           /* contact point [m] */
    double distance;         /* gap [m] */
    double contact_distance; /* [m] */
    double fx, fy;           /* [N m^-1] */
    double torque;           /* [N] */
    double dt;               /* [s] */
    double time;             /* [s] */
} sph2d_contact_in;

typedef struct sph2d_contact_out {
    uint32_t struct_size;  /* sizeof(sph2d_contact_out) */
    uint32_t abi_version;  /* SPH2D_ABI_VERSION */
    sph2d_body_state body; /* [SI] */
    double fx, fy;         /* [N m^-1] */
    double torque;         /* [N] */
    uint32_t in_contact;   /* [1] */
    uint32_t reserved;     /* 0 */
} sph2d_contact_out;

typedef struct sph2d_contact_plugin {
    sph2d_plugin_info info; /* info.kind == SPH2D_KIND_CONTACT */

    /* ABI 1.0, never called: SHOULD be NULL. */
    int (*resolve)(void *state, const sph2d_contact_in *in, sph2d_contact_out *out);

    /* ---- ABI 1.1 ---- */
    uint32_t mode;  /* sph2d_contact_mode */
    uint32_t flags; /* SPH2D_CONTACT_* bits */
    /* The law on a batch of contacts: writes out[i] for each pair i (strided, see
     * sph2d_contact_batch).  Deterministic; called from one thread. */
    int (*respond)(void *state, const sph2d_contact_batch *batch, sph2d_contact_response *out);
} sph2d_contact_plugin;

/* ------------------------------------------------------------------ entry */

/* What the entry symbol returns: every plugin in the object. */
typedef struct sph2d_plugin_list {
    uint32_t struct_size; /* sizeof(sph2d_plugin_list) */
    uint32_t abi_version; /* SPH2D_ABI_VERSION the object was built with */
    size_t count;         /* entries in `plugins` */
    /* Each points at a kind-specific descriptor (which starts with sph2d_plugin_info). */
    const sph2d_plugin_info *const *plugins;
} sph2d_plugin_list;

/* The entry symbol's type.  `host_abi_version` lets an object built for several ABI
 * versions pick one; it MAY return NULL to refuse the host. */
typedef const sph2d_plugin_list *(*sph2d_plugin_entry_fn)(uint32_t host_abi_version);

/* Defines the entry symbol of an object whose plugins are in the static list `list`: it
 * returns &list to a host of the same major ABI version and NULL to any other. */
#ifdef __cplusplus
#define SPH2D_EXTERN_C extern "C"
#else
#define SPH2D_EXTERN_C
#endif
#define SPH2D_DEFINE_ENTRY(list)                                                              \
    SPH2D_EXTERN_C SPH2D_PLUGIN_EXPORT const sph2d_plugin_list *sph2d_plugin_entry(           \
        uint32_t host_abi_version);                                                           \
    SPH2D_EXTERN_C SPH2D_PLUGIN_EXPORT const sph2d_plugin_list *sph2d_plugin_entry(           \
        uint32_t host_abi_version)                                                            \
    {                                                                                         \
        return SPH2D_ABI_MAJOR_OF(host_abi_version) == SPH2D_ABI_MAJOR ? &(list) : NULL;      \
    }

/* The list and entry symbol of an object holding the one plugin `descriptor` (a
 * kind-specific descriptor, whose first member is `info`). */
#define SPH2D_DEFINE_SINGLE_ENTRY(descriptor)                                                 \
    static const sph2d_plugin_info *const sph2d_single_plugins_[] = {&(descriptor).info};     \
    static const sph2d_plugin_list sph2d_single_list_ = {SPH2D_HEADER(sph2d_plugin_list), 1,  \
                                                         sph2d_single_plugins_};              \
    SPH2D_DEFINE_ENTRY(sph2d_single_list_)

/* ------------------------------------------------------------------ sizes at 1.0 */

/* A struct smaller than these is refused: they are the layouts of ABI 1.0 on LP64 and
 * never change (a contact descriptor needs the 1.1 layout: see "contact" above). */
#if UINTPTR_MAX == 0xffffffffffffffffu
#define SPH2D_PLUGIN_LIST_SIZE_V1_0 24u
#define SPH2D_PLUGIN_INFO_SIZE_V1_0 72u
#define SPH2D_PARAM_SPEC_SIZE_V1_0 72u
#define SPH2D_HOST_SIZE_V1_0 56u
#define SPH2D_KERNEL_PLUGIN_SIZE_V1_0 88u
#define SPH2D_EOS_PLUGIN_SIZE_V1_0 104u
#define SPH2D_RHEOLOGY_PLUGIN_SIZE_V1_0 96u
#define SPH2D_CONTACT_PLUGIN_SIZE_V1_0 80u
#define SPH2D_CONTACT_PLUGIN_SIZE_V1_1 96u /* the first contact layout a host calls */

SPH2D_STATIC_ASSERT(sizeof(sph2d_plugin_list) == SPH2D_PLUGIN_LIST_SIZE_V1_0, "plugin_list layout");
SPH2D_STATIC_ASSERT(sizeof(sph2d_plugin_info) == SPH2D_PLUGIN_INFO_SIZE_V1_0, "plugin_info layout");
SPH2D_STATIC_ASSERT(sizeof(sph2d_param_spec) == SPH2D_PARAM_SPEC_SIZE_V1_0, "param_spec layout");
SPH2D_STATIC_ASSERT(sizeof(sph2d_host) == SPH2D_HOST_SIZE_V1_0, "host layout");
SPH2D_STATIC_ASSERT(sizeof(sph2d_kernel_plugin) == SPH2D_KERNEL_PLUGIN_SIZE_V1_0, "kernel layout");
SPH2D_STATIC_ASSERT(sizeof(sph2d_eos_plugin) == SPH2D_EOS_PLUGIN_SIZE_V1_0, "eos layout");
SPH2D_STATIC_ASSERT(sizeof(sph2d_rheology_plugin) == SPH2D_RHEOLOGY_PLUGIN_SIZE_V1_0, "rheology layout");
SPH2D_STATIC_ASSERT(sizeof(sph2d_contact_plugin) == SPH2D_CONTACT_PLUGIN_SIZE_V1_1, "contact layout");
SPH2D_STATIC_ASSERT(offsetof(sph2d_contact_plugin, mode) == SPH2D_CONTACT_PLUGIN_SIZE_V1_0, "1.1 appended");
SPH2D_STATIC_ASSERT(sizeof(sph2d_rheology_caps) == 32, "rheology_caps layout");
SPH2D_STATIC_ASSERT(sizeof(sph2d_pair_block) == 144, "pair_block layout");
SPH2D_STATIC_ASSERT(sizeof(sph2d_pair_terms) == 24, "pair_terms layout");
SPH2D_STATIC_ASSERT(sizeof(sph2d_particle_block) == 112, "particle_block layout");
SPH2D_STATIC_ASSERT(sizeof(sph2d_stress_out) == 64, "stress_out layout");
SPH2D_STATIC_ASSERT(sizeof(sph2d_body_state) == 72, "body_state layout");
SPH2D_STATIC_ASSERT(sizeof(sph2d_contact_in) == 168, "contact_in layout");
SPH2D_STATIC_ASSERT(sizeof(sph2d_contact_out) == 112, "contact_out layout");
SPH2D_STATIC_ASSERT(sizeof(sph2d_contact_side) == 88, "contact_side layout");
SPH2D_STATIC_ASSERT(sizeof(sph2d_contact_pair) == 216, "contact_pair layout");
SPH2D_STATIC_ASSERT(sizeof(sph2d_contact_response) == 112, "contact_response layout");
SPH2D_STATIC_ASSERT(sizeof(sph2d_contact_batch) == 88, "contact_batch layout");
SPH2D_STATIC_ASSERT(offsetof(sph2d_kernel_plugin, info) == 0, "info first");
SPH2D_STATIC_ASSERT(offsetof(sph2d_eos_plugin, info) == 0, "info first");
SPH2D_STATIC_ASSERT(offsetof(sph2d_rheology_plugin, info) == 0, "info first");
SPH2D_STATIC_ASSERT(offsetof(sph2d_contact_plugin, info) == 0, "info first");
SPH2D_STATIC_ASSERT(offsetof(sph2d_plugin_info, create) == 56, "create offset");
SPH2D_STATIC_ASSERT(offsetof(sph2d_host, param_double) == 16, "host callbacks offset");
#endif

#ifdef __cplusplus
}
#endif
#endif /* SPH2D_PLUGIN_H */
