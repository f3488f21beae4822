/* sph2d plugin ABI, version 2.0: the one header a kernel, EOS, rheology or contact plugin needs.
 * What changed between versions: docs/plugin-abi.md, "Changes". */
#ifndef SPH2D_PLUGIN_H
#define SPH2D_PLUGIN_H

/*
 * Rules of this ABI (MUST / SHOULD as in RFC 2119).
 *
 * Discovery.  A plugin shared object MUST export exactly one entry symbol, the function
 * SPH2D_ENTRY_SYMBOL, of type sph2d_plugin_entry_fn.  It returns a pointer to a static,
 * const sph2d_plugin_list of every plugin the object holds (any number, of any kinds).  The
 * host never looks up another symbol, and a plugin MUST NOT link against the host library:
 * what it may call on the host comes in the sph2d_host table handed to create().
 *
 * Two tables a plugin.  A plugin is described by a sph2d_plugin_descriptor (its id, version,
 * kind, parameters, create() and destroy()), which points at the function table of its kind
 * (sph2d_kernel_functions, sph2d_eos_functions, sph2d_rheology_functions or
 * sph2d_contact_functions).  Each has its own struct_size, so either can grow without the
 * other.
 *
 * Versioning.  Every public struct starts with `struct_size` (sizeof the struct as the side
 * that filled it was compiled) and `abi_version` (SPH2D_ABI_VERSION then).  Structs grow only
 * at their end, in minor versions; a reader MUST NOT read a field beyond the struct_size it
 * was given (SPH2D_HAS_FIELD), and a host refuses a struct smaller than its layout of 2.0
 * (the SPH2D_*_SIZE_2_0 sizes below, derived from the layouts) and an object of another major
 * version.  Arrays of structs are strided by a size the filler gives, so that their elements
 * may grow too.
 *
 * Extensions.  A capability that not every plugin of a kind has (a rheology's per-particle
 * stress, an EOS's internal energy) is not a field of the kind's table: the host asks the
 * instance for it by a versioned string id, get_extension(state, "sph2d.rheology.stress/1"),
 * and receives a table that starts with struct_size and abi_version, or NULL when the
 * instance does not provide it.  A later capability is a new id (or the same name with a
 * higher /N), never a reshaped struct.  The host offers its own capabilities the same way
 * (sph2d_host.get_extension).  The ids this version defines are the SPH2D_EXT_* macros.
 *
 * Errors.  Every function that can fail returns an int status (SPH2D_OK or a sph2d_status
 * code), and SHOULD say why with host->error() before returning.  A plugin MUST NOT call
 * abort(), exit() or longjmp(), let a C++ exception leave a call, or print to stdout or
 * stderr (host->log is for messages).
 *
 * State and threads.  create() returns an opaque state owned by the plugin, released by
 * destroy().  Each function pointer below says from where the host calls it:
 *   [one thread]  never concurrently with any other call on the same state;
 *   [concurrent]  from several threads at once with the same state: the call MUST NOT
 *                 modify the state (or MUST synchronise what it modifies), and MUST be
 *                 deterministic: the same inputs give the same outputs, bit for bit.
 * The hot calls are concurrent; create(), destroy(), queries and contact responses are
 * one-thread calls.
 *
 * Materials.  A case has materials (a fluid phase, a granular medium, a solid); every
 * particle, wall and body belongs to one, by its index in the case (0, 1, ...).  Each
 * material has its own EOS instance and its own rheology instance: an EOS or per-particle
 * rheology call sees only the particles of its instance's material; a pair call sees pairs
 * whose particle a is of its material, and the material of every b.
 *
 * Units.  SI throughout, in 2D: mass is kg per metre of depth (kg/m), force N/m, etc.
 * Every field below names its unit in [brackets]; [1] is dimensionless.
 *
 * Ownership.  Input arrays are the host's and valid for the duration of the call; output
 * arrays are the host's, sized by the host, and written by the plugin.  Strings and tables
 * in descriptors and extensions are static, owned by the plugin object.
 */

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

/* ------------------------------------------------------------------ versions */

#define SPH2D_ABI_MAJOR_NUM 2 /* the same as plain numbers, for the preprocessor */
#define SPH2D_ABI_MINOR_NUM 0
#define SPH2D_ABI_MAJOR 2u
#define SPH2D_ABI_MINOR 0u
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

/* True when a struct given with `size` bytes holds the member `field` of `type`: a reader
 * checks it before touching a field appended after 2.0. */
#define SPH2D_HAS_FIELD(type, size, field) \
    ((size) >= offsetof(type, field) + sizeof(((type *)0)->field))

/* The size of `type` up to and including its member `last`: a layout's size at the version
 * whose last member that was (the SPH2D_*_SIZE_2_0 below). */
#define SPH2D_SIZE_TO(type, last) (offsetof(type, last) + sizeof(((type *)0)->last))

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

/* The particle kinds a plugin sees: a fluid particle (continuity, momentum, EOS), or a
 * boundary particle (a fixed wall, or a rigid body's surface; its density and pressure come
 * from the wall model).  What a particle is made of is its material, apart from its kind. */
enum { SPH2D_PARTICLE_FLUID = 0, SPH2D_PARTICLE_BOUNDARY = 1 };

/* Plugin kinds. */
typedef enum sph2d_kind {
    SPH2D_KIND_KERNEL = 1,   /* smoothing kernel W(q) */
    SPH2D_KIND_EOS = 2,      /* equation of state p(rho) of a material */
    SPH2D_KIND_RHEOLOGY = 3, /* the deviatoric stress S of a material */
    SPH2D_KIND_CONTACT = 4   /* solid-solid contact between bodies and walls */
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

/* One parameter a plugin accepts.  The host checks a case's parameters against these at
 * load and before create(): an unknown name, a wrong type or a value out of bounds is
 * refused naming the parameter, so create() sees only valid values; a default a plugin
 * reads in create() must be the spec's. */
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

/* Callbacks the host gives a plugin.  The table and its ctx stay valid from create() until
 * destroy() returns; the plugin MAY keep the pointer in its state. */
typedef struct sph2d_host {
    uint32_t struct_size; /* sizeof(sph2d_host) */
    uint32_t abi_version; /* SPH2D_ABI_VERSION */
    void *ctx;            /* host-owned and opaque: pass it back as the first argument */

    /* [one thread: during create() only] Parameter lookup by name.  When the case gives the
     * parameter, *out receives its value, else `def`.  Returns SPH2D_ERR_PARAM, having
     * recorded a message naming the parameter, when the value given has another type.  A
     * string returned in *out is the host's and stays valid until destroy(). */
    int (*param_double)(void *ctx, const char *name, double def, double *out);
    int (*param_int)(void *ctx, const char *name, int64_t def, int64_t *out);
    int (*param_string)(void *ctx, const char *name, const char *def, const char **out);

    /* [concurrent] A line of log output (no trailing newline needed); level is
     * sph2d_log_level. */
    void (*log)(void *ctx, int level, const char *message);

    /* [concurrent] Records why the call about to return `status` failed.  The host prefixes
     * it with the plugin's id and the case's field and shows it to the user; the message is
     * copied.  The first record of a failing call is kept. */
    void (*error)(void *ctx, int status, const char *message);

    /* [concurrent] A capability of the host by its id (SPH2D_HOST_EXT_*; 2.0 defines
     * none), as a table that starts with struct_size and abi_version, or NULL when this
     * host has none of that id:
     * a plugin that needs one refuses create() with SPH2D_ERR_UNSUPPORTED without it. */
    const void *(*get_extension)(void *ctx, const char *id);
} sph2d_host;

/* ------------------------------------------------------------------ the descriptor */

/* One plugin of an object. */
typedef struct sph2d_plugin_descriptor {
    uint32_t struct_size;    /* sizeof(sph2d_plugin_descriptor) */
    uint32_t abi_version;    /* SPH2D_ABI_VERSION the plugin was built with */
    uint32_t kind;           /* sph2d_kind */
    uint32_t kind_version;   /* SPH2D_ABI_VERSION its function table follows (the same
                                as abi_version unless the object was built for several) */
    const char *id;          /* [a-z0-9_-]+, unique per kind among loaded plugins */
    const char *version;     /* the plugin's own version, e.g. "1.2.0" */
    const char *description; /* one line */
    const char *reference;   /* the publication the law comes from (and equation), or "" */
    /* The parameters it accepts: NULL-terminated array, static; NULL when none. */
    const sph2d_param_spec *const *params;
    /* The function table of its kind: a sph2d_kernel_functions for SPH2D_KIND_KERNEL, and so
     * on; it starts with its own struct_size and abi_version. */
    const void *functions;

    /* [one thread] Makes an instance: reads its parameters through host->param_*, checks
     * them (a value the specs' bounds allow may still be meaningless together with another:
     * refuse it with SPH2D_ERR_PARAM naming both), stores *state.  MAY keep `host`.  On
     * failure returns non-zero after host->error(); *state is then ignored and destroy() not
     * called. */
    int (*create)(const sph2d_host *host, void **state);
    /* [one thread] Releases an instance made by create().  MUST accept NULL. */
    void (*destroy)(void *state);
    /* [one thread, after create()] The instance's extension of id `id` (SPH2D_EXT_*), or
     * NULL when it has none of that id.  The table returned stays valid until destroy().
     * MAY be NULL: no extensions. */
    const void *(*get_extension)(void *state, const char *id);
} sph2d_plugin_descriptor;

/* ------------------------------------------------------------------ kernel */

/* A smoothing kernel in 2D.  With q = r/h, the host uses
 *     W(r, h) = w(q) / h^2            [m^-2]
 *     dW/dr   = (dw/dq)(q) / h^3      [m^-3]
 * so w MUST include the 2D normalisation: the integral of w(|x|) over the plane is 1.  The
 * host samples evaluate() at start, into a table it interpolates in its inner loop. */
typedef struct sph2d_kernel_functions {
    uint32_t struct_size; /* sizeof(sph2d_kernel_functions) */
    uint32_t abi_version; /* SPH2D_ABI_VERSION */
    /* [concurrent] The support radius in units of h [1]: w(q) = 0 for q >= *q_max. */
    int (*support)(void *state, double *q_max);
    /* [concurrent] w(q) [1] and dw/dq [1] for n values q >= 0 [1].  Either output MAY be
     * NULL. */
    int (*evaluate)(void *state, size_t n, const double *q, double *w, double *dwdq);
} sph2d_kernel_functions;

/* ------------------------------------------------------------------ equation of state */

/* n particles of the instance's material, for pressure() and density(). */
typedef struct sph2d_eos_block {
    uint32_t struct_size; /* sizeof(sph2d_eos_block) */
    uint32_t abi_version; /* SPH2D_ABI_VERSION */
    size_t n;             /* particles in the block */
    size_t material;      /* the material's index in the case (for messages) */
    const double *in;     /* pressure(): rho [kg m^-3]; density(): p [Pa]; n each */
} sph2d_eos_block;

/* p(rho) of one material, called on arrays of its particles. */
typedef struct sph2d_eos_functions {
    uint32_t struct_size; /* sizeof(sph2d_eos_functions) */
    uint32_t abi_version; /* SPH2D_ABI_VERSION */
    /* [one thread] Reference density rho0 [kg m^-3] and sound speed c0 [m s^-1] of the
     * instance: the host uses them for the time step, the plausibility of the start and the
     * diagnostics. */
    int (*reference)(void *state, double *rho0, double *c0);
    /* [concurrent] Pressure p [Pa] and sound speed c [m s^-1] for the block's densities.
     * c MAY be NULL (only p wanted).  Returns SPH2D_ERR_DOMAIN for rho <= 0 or NaN. */
    int (*pressure)(void *state, const sph2d_eos_block *block, double *p, double *c);
    /* [one thread] The inverse: density rho [kg m^-3] for the block's pressures (the
     * hydrostatic start).  Returns SPH2D_ERR_DOMAIN where no density gives that pressure. */
    int (*density)(void *state, const sph2d_eos_block *block, double *rho);
} sph2d_eos_functions;

/* Extension SPH2D_EXT_EOS_INTERNAL_ENERGY: the specific internal energy
 * e(rho) = integral from rho0 to rho of p/rho'^2 drho' [J kg^-1], for the energy budget.
 * Without it the host integrates p/rho^2 through pressure(). */
#define SPH2D_EXT_EOS_INTERNAL_ENERGY "sph2d.eos.internal_energy/1"
typedef struct sph2d_eos_internal_energy_ext {
    uint32_t struct_size; /* sizeof(sph2d_eos_internal_energy_ext) */
    uint32_t abi_version; /* SPH2D_ABI_VERSION */
    /* [concurrent] e [J kg^-1] for the block's densities. */
    int (*internal_energy)(void *state, const sph2d_eos_block *block, double *e);
} sph2d_eos_internal_energy_ext;

/* ------------------------------------------------------------------ rheology */

/* The deviatoric stress S of one material, in sigma = -p I + S.  The numerical stabilisation
 * is the host's, not a rheology's: the artificial viscosity (Monaghan 1992) and delta-SPH
 * are case parameters, applied whatever the materials' rheologies are, so that a viscous law
 * adds to them instead of replacing them.  A material without a rheology is inviscid.
 *
 * A rheology gives its stress in one of two ways, or both:
 *   - pair terms (sph2d_rheology_functions.pair_terms): a viscous force summed over pairs,
 *     the way laminar SPH viscosities are written (Morris, Fox & Zhu 1997; Lo & Shao 2002);
 *   - per-particle stress (extension SPH2D_EXT_RHEOLOGY_STRESS): S itself, or its rate dS/dt
 *     which the host integrates, from the velocity gradient the host computes; the host
 *     then adds the divergence of sigma in its momentum equation. */

/* What an instance gives, filled by query(). */
#define SPH2D_RHEO_PAIR_TERMS 0x1u /* provides pair_terms() */

typedef struct sph2d_rheology_caps {
    uint32_t struct_size;           /* sizeof(sph2d_rheology_caps), set by the host */
    uint32_t abi_version;           /* set by the host */
    uint32_t flags;                 /* SPH2D_RHEO_* bits, set by the plugin */
    uint32_t abi_padding;           /* 0: keeps the doubles aligned alike everywhere */
    double max_kinematic_viscosity; /* an upper bound of the pair terms' nu, for the viscous
                                       step limit dt <= 0.125 h^2 / nu [m^2 s^-1]; 0: none */
} sph2d_rheology_caps;

/* Particle a and a block of n of its neighbours b, for pair_terms().  x_ab = x_a - x_b,
 * v_ab = v_a - v_b.  The kernel gradient is grad_a W_ab = x_ab F_ab, F_ab = (dW/dr)/r <= 0. */
typedef struct sph2d_pair_block {
    uint32_t struct_size;    /* sizeof(sph2d_pair_block) */
    uint32_t abi_version;    /* SPH2D_ABI_VERSION */
    size_t n;                /* pairs in the block */
    double h;                /* smoothing length [m] */
    double rho_a;            /* density of a [kg m^-3] */
    double p_a;              /* pressure of a [Pa] */
    double c_a;              /* sound speed of a [m s^-1] */
    uint32_t kind_a;         /* SPH2D_PARTICLE_* of a */
    int32_t material_a;      /* a's material: the instance's */
    const double *dx, *dy;   /* x_ab [m], n each */
    const double *r2;        /* |x_ab|^2 [m^2] */
    const double *dvx, *dvy; /* v_ab [m s^-1] */
    const double *rho_b;     /* [kg m^-3] */
    const double *p_b;       /* [Pa] */
    const double *c_b;       /* [m s^-1] */
    const double *mass_b;    /* [kg m^-1] */
    const double *f;         /* F_ab [m^-4] */
    const uint8_t *kind_b;   /* SPH2D_PARTICLE_* of each b */
    const int32_t *material_b; /* material of each b */
} sph2d_pair_block;

/* Outputs of pair_terms(), n each, host-owned.  The host adds to a's acceleration
 *     dv_a/dt += - sum_b m_b pi_ab grad_a W_ab  +  sum_b m_b visc_ab v_ab
 * so pi [m^5 kg^-1 s^-2] is a term of the form of an artificial viscosity and visc
 * [m^2 kg^-1 s^-1] a coefficient on v_ab (a laminar viscosity).  The host zeroes both
 * before the call; a plugin writes the ones it provides. */
typedef struct sph2d_pair_terms {
    uint32_t struct_size; /* sizeof(sph2d_pair_terms) */
    uint32_t abi_version; /* SPH2D_ABI_VERSION */
    double *pi;           /* Pi_ab */
    double *visc;         /* coefficient on v_ab */
} sph2d_pair_terms;

typedef struct sph2d_rheology_functions {
    uint32_t struct_size; /* sizeof(sph2d_rheology_functions) */
    uint32_t abi_version; /* SPH2D_ABI_VERSION */
    /* [one thread, once after create()] What the instance gives. */
    int (*query)(void *state, sph2d_rheology_caps *caps);
    /* [concurrent] Pair terms for a block (SPH2D_RHEO_PAIR_TERMS); NULL when not provided. */
    int (*pair_terms)(void *state, const sph2d_pair_block *block, sph2d_pair_terms *out);
} sph2d_rheology_functions;

/* Extension SPH2D_EXT_RHEOLOGY_STRESS: the per-particle deviatoric stress.  Tensors are
 * stored xx, xy, yy and zz (plane strain: S_zz is kept, tr S = 0 with it). */
#define SPH2D_EXT_RHEOLOGY_STRESS "sph2d.rheology.stress/1"

#define SPH2D_STRESS_NEEDS_GRADIENT 0x1u /* stress() reads the velocity gradient */
#define SPH2D_STRESS_RATE 0x2u           /* stress() returns dS/dt, which the host integrates
                                            with the step (an elastic law on the Jaumann
                                            rate); without it, S itself (a viscous law) */

typedef struct sph2d_stress_caps {
    uint32_t struct_size; /* sizeof(sph2d_stress_caps), set by the host */
    uint32_t abi_version; /* set by the host */
    uint32_t flags;       /* SPH2D_STRESS_* bits, set by the plugin */
    uint32_t abi_padding; /* 0 */
} sph2d_stress_caps;

/* n particles of the instance's material, for stress(). */
typedef struct sph2d_particle_block {
    uint32_t struct_size; /* sizeof(sph2d_particle_block) */
    uint32_t abi_version; /* SPH2D_ABI_VERSION */
    size_t n;             /* particles in the block */
    size_t material;      /* the material's index in the case */
    double time;          /* simulated time of the state [s] */
    double dt;            /* the step's time step [s] */
    double h;             /* smoothing length [m] */
    const double *rho;    /* [kg m^-3] */
    const double *p;      /* [Pa] */
    const double *c;      /* [m s^-1] */
    /* the velocity gradient d v_i / d x_j [s^-1] with SPH2D_STRESS_NEEDS_GRADIENT, else NULL */
    const double *dudx, *dudy, *dvdx, *dvdy;
    /* the deviatoric stress S now [Pa], the host's per-particle state */
    const double *sxx, *sxy, *syy, *szz;
} sph2d_particle_block;

/* Outputs of stress(), n each, host-owned. */
typedef struct sph2d_stress_out {
    uint32_t struct_size;          /* sizeof(sph2d_stress_out) */
    uint32_t abi_version;          /* SPH2D_ABI_VERSION */
    double *sxx, *sxy, *syy, *szz; /* S [Pa], or dS/dt [Pa s^-1] with SPH2D_STRESS_RATE */
    double *nu;                    /* the effective kinematic viscosity [m^2 s^-1], for the
                                      viscous step limit; the host zeroes it (0: none) */
} sph2d_stress_out;

typedef struct sph2d_rheology_stress_ext {
    uint32_t struct_size; /* sizeof(sph2d_rheology_stress_ext) */
    uint32_t abi_version; /* SPH2D_ABI_VERSION */
    /* [one thread, once after create()] What stress() needs and returns. */
    int (*query)(void *state, sph2d_stress_caps *caps);
    /* [concurrent] S or dS/dt for a block of particles. */
    int (*stress)(void *state, const sph2d_particle_block *block, sph2d_stress_out *out);
} sph2d_rheology_stress_ext;

/* Extension SPH2D_EXT_RHEOLOGY_ARTIFICIAL_STRESS: Monaghan's (2000) artificial stress
 * against the tensile instability; the host adds (R_a + R_b) f_ab^n to the pair's stress
 * term, f_ab = W(r_ab)/W(dx). */
#define SPH2D_EXT_RHEOLOGY_ARTIFICIAL_STRESS "sph2d.rheology.artificial_stress/1"
typedef struct sph2d_artificial_stress_out {
    uint32_t struct_size;    /* sizeof(sph2d_artificial_stress_out) */
    uint32_t abi_version;    /* SPH2D_ABI_VERSION */
    double *rxx, *rxy, *ryy; /* R [Pa], n each */
} sph2d_artificial_stress_out;

typedef struct sph2d_rheology_artificial_stress_ext {
    uint32_t struct_size; /* sizeof(sph2d_rheology_artificial_stress_ext) */
    uint32_t abi_version; /* SPH2D_ABI_VERSION */
    /* [one thread] The exponent n of f_ab^n [1]. */
    int (*exponent)(void *state, double *n);
    /* [concurrent] R for a block of particles (the same block as stress()). */
    int (*artificial_stress)(void *state, const sph2d_particle_block *block,
                             sph2d_artificial_stress_out *out);
} sph2d_rheology_artificial_stress_ext;

/* ------------------------------------------------------------------ contact */

/* Solid-solid contact between rigid bodies and walls (Cebron & Sigrist, section 4.1).
 *
 * What the host does.  For every free body it finds the walls (the boundary particles of no
 * body) and every other body whose surface lies within one particle spacing of the body's
 * outline: one contact per pair of sides, at the point of the body's outline nearest to the
 * other side's nearest boundary particle.  The other side's surface is taken half a spacing
 * beyond its particles' centres, where a wall's face is, so gap = 0 is "the distance between
 * the body's and the wall's particles equals the initial spacing".  Then:
 *   - an IMPULSE law is called once a step, after the step, with the state at its end; the
 *     host sets each movable side's velocity (and with SPH2D_CONTACT_SHIFTS its centre) to
 *     what the law returns, and places the body's particles again;
 *   - a FORCE law is called at every force evaluation of the step, with that evaluation's
 *     state; the host adds the force at the contact point (and its moment) to the body's
 *     load, and the opposite to the other side's when it is a free body.
 * With several contacts on one body in a batch, each response is computed from the batch's
 * state and the host adds up their changes.  A degree of freedom the case fixes is never
 * changed, whatever the law returns.  A response that is not finite, or a status other than
 * SPH2D_OK, stops the run naming the plugin, the body and the step. */

#define SPH2D_CONTACT_WALL (-1) /* sph2d_contact_side.body of the walls */

/* How a law acts (sph2d_contact_functions.mode). */
typedef enum sph2d_contact_mode {
    SPH2D_CONTACT_IMPULSE = 1, /* returns corrected velocities after the step */
    SPH2D_CONTACT_FORCE = 2    /* returns a force in every force evaluation */
} sph2d_contact_mode;

/* Bits of sph2d_contact_functions.flags. */
#define SPH2D_CONTACT_SHIFTS 0x1u /* IMPULSE: the law also returns position corrections */

/* One side of a contact. */
typedef struct sph2d_contact_side {
    uint32_t struct_size; /* sizeof(sph2d_contact_side) */
    uint32_t abi_version; /* SPH2D_ABI_VERSION */
    int32_t body;         /* the body's index in the case, or SPH2D_CONTACT_WALL */
    uint32_t movable;     /* 1 for a free body; 0 for the walls and imposed bodies, which the
                             contact does not move (their inverse mass and inertia are 0) */
    int32_t material;     /* the side's material (the walls': that of the nearest particle) */
    uint32_t abi_padding; /* 0 */
    double x, y;          /* centre of mass G [m]; the walls: the contact point */
    double vx, vy;        /* velocity of G [m s^-1] (0 for the walls) */
    double omega;         /* angular velocity, counter-clockwise [rad s^-1] */
    double inv_mass;      /* 1/M [m kg^-1], 0 when not movable */
    double inv_inertia;   /* 1/I_G [(kg m)^-1], 0 when not movable or its rotation is fixed */
    double fx, fy;        /* its load without contact: fluid, gravity and the case's external
                             load, at the last force evaluation [N m^-1] */
    double torque;        /* the moment of that load about G [N] */
} sph2d_contact_side;

/* One contact found by the host. */
typedef struct sph2d_contact_pair {
    uint32_t struct_size;        /* sizeof(sph2d_contact_pair) */
    uint32_t abi_version;        /* SPH2D_ABI_VERSION */
    double px, py;               /* contact point, on the body's outline [m] */
    double nx, ny;               /* unit normal, from the other side towards the body [1] */
    double gap;                  /* distance between the surfaces along n, < 0 when they
                                    overlap [m]; reported while gap < spacing */
    const sph2d_contact_side *a; /* the body (a free body with an outline) */
    const sph2d_contact_side *b; /* the other side: the walls or another body */
} sph2d_contact_pair;

/* A law's answer to one contact.  The host fills the velocities with the pair's and zeroes
 * the rest before the call, so a law that leaves a contact alone may skip it. */
typedef struct sph2d_contact_response {
    uint32_t struct_size;       /* sizeof(sph2d_contact_response), set by the host */
    uint32_t abi_version;       /* set by the host */
    uint32_t active;            /* 1 when the law acted on this contact (reported in output) */
    uint32_t abi_padding;       /* 0 */
    double vx_a, vy_a, omega_a; /* IMPULSE: the body's corrected velocities */
    double vx_b, vy_b, omega_b; /* IMPULSE: the other side's (ignored when not movable) */
    double sx_a, sy_a;          /* SHIFTS: displacement of the body's centre [m] */
    double sx_b, sy_b;          /* SHIFTS: the other side's (ignored when not movable) */
    double fx, fy;              /* FORCE: force on the body at the contact point [N m^-1];
                                   the other side receives -F at the same point */
    double torque;              /* FORCE: an extra couple on the body [N] (rolling
                                   resistance, say); the other side receives its opposite */
} sph2d_contact_response;

/* The contacts of one call.  Element i of `pairs` is at byte offset i * pair_size, of `out`
 * at i * response_size (the accessors below), so that the elements may grow. */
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
    uint32_t abi_padding;            /* 0 */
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

typedef struct sph2d_contact_functions {
    uint32_t struct_size; /* sizeof(sph2d_contact_functions) */
    uint32_t abi_version; /* SPH2D_ABI_VERSION */
    uint32_t mode;        /* sph2d_contact_mode */
    uint32_t flags;       /* SPH2D_CONTACT_* bits */
    /* [one thread] The law on a batch of contacts: writes out[i] for each pair i (strided,
     * see sph2d_contact_batch).  Deterministic. */
    int (*respond)(void *state, const sph2d_contact_batch *batch, sph2d_contact_response *out);
} sph2d_contact_functions;

/* ------------------------------------------------------------------ entry */

/* What the entry symbol returns: every plugin in the object. */
typedef struct sph2d_plugin_list {
    uint32_t struct_size; /* sizeof(sph2d_plugin_list) */
    uint32_t abi_version; /* SPH2D_ABI_VERSION the object was built with */
    size_t count;         /* entries in `plugins` */
    const sph2d_plugin_descriptor *const *plugins;
} sph2d_plugin_list;

/* The entry symbol's type.  `host_abi_version` lets an object built for several ABI versions
 * pick one; it returns NULL to refuse the host.  A host MAY call it more than once (with
 * other versions, to tell an old object's version in its message). */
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

/* The list and entry symbol of an object holding the one plugin `descriptor`. */
#define SPH2D_DEFINE_SINGLE_ENTRY(descriptor)                                                 \
    static const sph2d_plugin_descriptor *const sph2d_single_plugins_[] = {&(descriptor)};    \
    static const sph2d_plugin_list sph2d_single_list_ = {SPH2D_HEADER(sph2d_plugin_list), 1,  \
                                                         sph2d_single_plugins_};              \
    SPH2D_DEFINE_ENTRY(sph2d_single_list_)

/* ------------------------------------------------------------------ sizes at 2.0 */

/* The smallest size a host accepts for each struct a plugin fills: its layout at 2.0. */
#define SPH2D_PLUGIN_LIST_SIZE_2_0 SPH2D_SIZE_TO(sph2d_plugin_list, plugins)
#define SPH2D_PLUGIN_DESCRIPTOR_SIZE_2_0 SPH2D_SIZE_TO(sph2d_plugin_descriptor, get_extension)
#define SPH2D_PARAM_SPEC_SIZE_2_0 SPH2D_SIZE_TO(sph2d_param_spec, description)
#define SPH2D_KERNEL_FUNCTIONS_SIZE_2_0 SPH2D_SIZE_TO(sph2d_kernel_functions, evaluate)
#define SPH2D_EOS_FUNCTIONS_SIZE_2_0 SPH2D_SIZE_TO(sph2d_eos_functions, density)
#define SPH2D_EOS_INTERNAL_ENERGY_EXT_SIZE_2_0 \
    SPH2D_SIZE_TO(sph2d_eos_internal_energy_ext, internal_energy)
#define SPH2D_RHEOLOGY_FUNCTIONS_SIZE_2_0 SPH2D_SIZE_TO(sph2d_rheology_functions, pair_terms)
#define SPH2D_RHEOLOGY_STRESS_EXT_SIZE_2_0 SPH2D_SIZE_TO(sph2d_rheology_stress_ext, stress)
#define SPH2D_RHEOLOGY_ARTIFICIAL_STRESS_EXT_SIZE_2_0 \
    SPH2D_SIZE_TO(sph2d_rheology_artificial_stress_ext, artificial_stress)
#define SPH2D_CONTACT_FUNCTIONS_SIZE_2_0 SPH2D_SIZE_TO(sph2d_contact_functions, respond)
/* and for what a host fills, the size a plugin may read without SPH2D_HAS_FIELD */
#define SPH2D_HOST_SIZE_2_0 SPH2D_SIZE_TO(sph2d_host, get_extension)

#ifdef __cplusplus
}
#endif
#endif /* SPH2D_PLUGIN_H */
