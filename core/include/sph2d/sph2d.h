/* sph2d core API: errors, parameters, cases, plugins, simulation and output files. */
#ifndef SPH2D_SPH2D_H
#define SPH2D_SPH2D_H

#include <stddef.h>
#include <stdint.h>
#include <stdio.h>

#include "sph2d/plugin.h"

#ifdef __cplusplus
extern "C" {
#endif

#define SPH2D_VERSION "0.1.0"
#define SPH2D_CASE_FORMAT_VERSION 2   /* /format_version of the case files this core reads */
#define SPH2D_OUTPUT_FORMAT_VERSION 2 /* /format_version of the output files it writes */

/* ------------------------------------------------------------------ layouts */

/* The structs a caller allocates and the library fills or reads are sized, so that a caller
 * built against another sph2d.h is refused (SPH2D_ERR_ABI, naming both sizes) instead of
 * having memory past its struct written:
 *   - the functions that take sph2d_params, sph2d_case, sph2d_diagnostics,
 *     sph2d_body_sample or sph2d_provenance are macros passing sizeof the type as the
 *     caller's header declares it to a `_sized` function, which refuses any size other than
 *     its own before it touches the struct; a sph2d_case also records its size
 *     (struct_size, set by sph2d_case_init and sph2d_case_read), which every function
 *     taking a case checks, so a case not made by this library's functions is refused too;
 *   - sph2d_run_options will grow: sph2d_run and sph2d_resume accept any size from its first
 *     layout's (SPH2D_RUN_OPTIONS_SIZE_V0) on: fields beyond a smaller struct take their
 *     defaults (sph2d_run_options_init), and a larger one is accepted when its bytes beyond
 *     this library's fields are all zero (what sph2d_run_options_init of a newer header
 *     leaves there).
 * sph2d_error's layout is fixed.  A layout change that these rules do not absorb changes
 * the library's soname (libsph2d.so.N).  Other languages call the `_sized` functions with
 * the sizes of this header. */

/* ------------------------------------------------------------------ errors */

/* Core status codes, beyond the plugin ones of sph2d_status (which the core also uses). */
enum {
    SPH2D_ERR_INPUT = 16,       /* bad case file, option or parameter: exit 2 */
    SPH2D_ERR_IO = 17,          /* a file could not be read or written: exit 1 */
    SPH2D_ERR_UNSTABLE = 18,    /* NaN/inf or a particle left the domain: exit 3 */
    SPH2D_ERR_INTERRUPTED = 19, /* SIGINT/SIGTERM: exit 130/143 */
    SPH2D_ERR_PLUGIN = 20       /* a plugin could not be loaded or failed: exit 2 at set-up */
};

/* The message of the first failure.  Functions that take a sph2d_error* fill it when they
 * return non-zero; a NULL pointer is allowed (message dropped). */
typedef struct sph2d_error {
    int code;           /* status code, 0 when no error */
    char message[2048]; /* one line naming the file, the field and the value */
} sph2d_error;

/* Records code and message (printf format) unless an error is already recorded; returns code. */
int sph2d_error_set(sph2d_error *err, int code, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));
void sph2d_error_clear(sph2d_error *err);
/* The process exit code for a status: 0 ok, 2 input/plugin, 3 unstable, 1 otherwise. */
int sph2d_exit_code(int status);
/* A short name for a status code ("input error", ...). */
const char *sph2d_status_name(int status);

/* ------------------------------------------------------------------ log */

/* Where the library's messages go: those the plugins log through host->log (with `source`
 * "<kind> <id>", e.g. "eos tait") at their level (SPH2D_LOG_DEBUG .. SPH2D_LOG_ERROR).  The
 * library never writes to stdout or stderr itself: without a handler the messages are
 * dropped.  Process-wide; set it before making simulations (sph2d's CLI prints warnings and
 * errors on stderr, and every level with SPH2D_VERBOSE=1).  The handler may be called from
 * several threads at once. */
typedef void (*sph2d_log_fn)(void *user, int level, const char *source, const char *message);
void sph2d_set_log_handler(sph2d_log_fn fn, void *user);

/* ------------------------------------------------------------------ parameter sets */

/* A typed name -> value map: a plugin's parameters as the case file gives them. */
typedef struct sph2d_paramset sph2d_paramset;

sph2d_paramset *sph2d_paramset_create(void);
void sph2d_paramset_free(sph2d_paramset *ps);
sph2d_paramset *sph2d_paramset_copy(const sph2d_paramset *ps);
/* Set (or replace) a value; name and string are copied.  0 or SPH2D_ERR_NOMEM. */
int sph2d_paramset_set_double(sph2d_paramset *ps, const char *name, double v);
int sph2d_paramset_set_int(sph2d_paramset *ps, const char *name, int64_t v);
int sph2d_paramset_set_string(sph2d_paramset *ps, const char *name, const char *v);
size_t sph2d_paramset_count(const sph2d_paramset *ps);
/* Entry i (0 <= i < count), in insertion order: its name and sph2d_param_type. */
const char *sph2d_paramset_name(const sph2d_paramset *ps, size_t i);
int sph2d_paramset_type(const sph2d_paramset *ps, size_t i);
/* Index of `name`, or -1. */
long sph2d_paramset_find(const sph2d_paramset *ps, const char *name);
double sph2d_paramset_get_double(const sph2d_paramset *ps, size_t i); /* INT promoted */
int64_t sph2d_paramset_get_int(const sph2d_paramset *ps, size_t i);
const char *sph2d_paramset_get_string(const sph2d_paramset *ps, size_t i);
/* Marks / tells whether entry i was looked up (unknown-parameter detection). */
void sph2d_paramset_mark_used(sph2d_paramset *ps, size_t i);
int sph2d_paramset_used(const sph2d_paramset *ps, size_t i);

/* Checks every entry of `ps` against a NULL-terminated spec list: unknown names, wrong
 * types, out-of-bounds values and missing REQUIRED ones are refused with a message that
 * begins with `where`.  When `where` ends in an HDF5 group path ("case.h5: /plugins/eos"),
 * the parameter is named by its field's path ("case.h5: /plugins/eos/rho0 = -1: must be >
 * 0 [kg m-3]"), else by its name ("lib.so: parameter 'rho0' = -1: ...").  `owner` (may be
 * NULL) names whose parameters they are ("eos 'tait'").  Returns 0 or SPH2D_ERR_INPUT. */
int sph2d_params_check(const sph2d_paramset *ps, const sph2d_param_spec *const *specs,
                       const char *where, const char *owner, sph2d_error *err);
/* Checks one numeric value against a spec's bounds; same message style. */
int sph2d_param_check_value(const sph2d_param_spec *spec, double v, const char *where,
                            sph2d_error *err);

/* ------------------------------------------------------------------ cases */

/* Particle kinds (the /particles/kind array). */
enum {
    SPH2D_FLUID = SPH2D_PARTICLE_FLUID,      /* fluid particle: continuity, momentum, EOS */
    SPH2D_BOUNDARY = SPH2D_PARTICLE_BOUNDARY /* boundary particle: a fixed wall, or part of body k when
                          /particles/body = k >= 0; continuity and EOS (dynamic boundary,
                          SPHYSICS), or pressure from the fluid (boundary_model adami, mdbc) */
};
#define SPH2D_N_KINDS 2

enum { SPH2D_INTEGRATOR_SYMPLECTIC = 0, SPH2D_INTEGRATOR_VERLET = 1 };
/* delta-SPH: Molteni & Colagrossi (2009); with the hydrostatic density difference taken
 * out of the diffused field (Fourtakas et al. 2019), which keeps a resting tank at rest; or
 * with the renormalised density gradients taken out (Antuono et al. 2010, the delta-SPH of
 * Marrone et al. 2011), which diffuses only the second-order part of any density field. */
enum { SPH2D_DELTA_MOLTENI = 0, SPH2D_DELTA_FOURTAKAS = 1, SPH2D_DELTA_ANTUONO = 2 };
/* Wall boundary model: SPHYSICS dynamic boundary particles (continuity and EOS on the wall
 * particles), or Adami, Hu & Adams (2012) (wall pressure extrapolated from the fluid, eq. 27,
 * wall density from it through the EOS inverse, eq. 28). */
enum { SPH2D_BOUNDARY_MODEL_DYNAMIC = 0, SPH2D_BOUNDARY_MODEL_ADAMI = 1, SPH2D_BOUNDARY_MODEL_MDBC = 2 };

/* The core parameters: the attributes of /parameters (docs/case-format.md).  Each field
 * has a row in sph2d_core_params() giving its name, type, unit, default and bounds. */
typedef struct sph2d_params {
    double h;                     /* smoothing length [m] */
    double dx;                    /* initial particle spacing [m] */
    double gravity_x, gravity_y;  /* body force per unit mass [m s^-2] */
    double domain_xmin, domain_xmax, domain_ymin, domain_ymax; /* a particle outside is lost [m] */
    double t_end;                 /* end time [s] */
    double output_interval;       /* time between frames [s] */
    double probe_interval;        /* time between probe and diagnostics samples [s] */
    double cfl;                   /* Courant number of the variable time step [1] */
    double dt_fixed;              /* fixed time step, 0 for variable [s] */
    double dt_min;                /* a variable step below this is an instability [s] */
    int64_t integrator;           /* SPH2D_INTEGRATOR_* (the attribute is a string) */
    int64_t verlet_euler_every;   /* Verlet: an Euler step every N steps [1] */
    int64_t sigma;                /* 2 Monaghan (1992), 1 Colagrossi & Landrini (2003) */
    double delta_sph;             /* delta-SPH density diffusion coefficient, 0 = off [1] */
    int64_t delta_sph_variant;    /* SPH2D_DELTA_* (the attribute is a string) */
    int64_t shepard_every;        /* Shepard density filter every N steps, 0 = off */
    int64_t reorder_every;        /* sort particle storage by cell every N steps */
    int64_t hydrostatic_init;     /* 1: initial density from the hydrostatic pressure */
    double hydrostatic_surface_y; /* free-surface height for hydrostatic_init [m] */
    double boundary_rho_min_factor; /* boundary density kept >= factor * rho0, 0 = off [1] */
    int64_t boundary_model;       /* SPH2D_BOUNDARY_MODEL_* (the attribute is a string) */
    int64_t wall_viscosity;       /* 1: the rheology's pair terms act between fluid and walls too;
                                     0: they do not (free-slip walls) */
    int64_t energy_work;          /* 1: the pair terms' work is summed (diagnostics edis) */
} sph2d_params;

/* A row of the core parameter table: the spec and where the value lives. */
typedef struct sph2d_core_param {
    sph2d_param_spec spec; /* name, type, default, bounds, unit, description */
    size_t offset;         /* offsetof(sph2d_params, field) */
    const char *choices;   /* for string-valued enums: "symplectic|verlet", else NULL */
} sph2d_core_param;

/* The table of core parameters, `*n` rows. */
const sph2d_core_param *sph2d_core_params(size_t *n);
/* Sets every field of `p` to its default (SPH2D_ERR_ABI for another layout). */
int sph2d_params_defaults_sized(sph2d_params *p, size_t size);
#define sph2d_params_defaults(p) sph2d_params_defaults_sized((p), sizeof(sph2d_params))

/* A plugin chosen by a case (/plugins/<kind>). */
typedef struct sph2d_plugin_choice {
    char id[64];            /* plugin id, "" when the case has none of this kind */
    char *file;             /* explicit shared object to load first, or NULL (owned) */
    sph2d_paramset *params; /* its parameters (owned, never NULL after sph2d_case_init) */
} sph2d_plugin_choice;

/* Rigid bodies (/bodies/<k>, docs/case-format.md): a set of boundary particles moving as one
 * rigid body, with its centre of gravity G, angle theta, velocity of G and angular velocity.
 * Its motion is imposed (velocity series of G and omega, interpolated by GSL) or free
 * (Oger et al. 2006; Cebron & Sigrist section 2.4: dV/dt = F/M + g, domega/dt = M_G/I_G with
 * F and M_G the force and torque of the fluid on the body's particles).  The body frame has
 * its origin at G and turns with the body; at t = 0 its axes are the case's turned by
 * `angle`: a point of body-frame coordinates (u, v) is at G(t) + R(theta(t)) (u, v). */
enum { SPH2D_BODY_IMPOSED = 0, SPH2D_BODY_FREE = 1 };
enum { SPH2D_INTERP_LINEAR = 0, SPH2D_INTERP_CUBIC = 1 }; /* gsl_interp_linear, _cspline */
/* A free body's degrees of freedom held fixed (bit mask): such a velocity component keeps
 * its initial value whatever the loads (a wedge that may only fall: X | ROTATION). */
enum { SPH2D_DOF_X = 1, SPH2D_DOF_Y = 2, SPH2D_DOF_ROTATION = 4 };

typedef struct sph2d_body {
    char *name;                 /* for messages and outputs (owned, may be NULL) */
    int motion;                 /* SPH2D_BODY_IMPOSED or SPH2D_BODY_FREE */
    double cx, cy;              /* G at t = 0 (imposed: the point the series' velocity is of) [m] */
    double angle;               /* theta at t = 0 [rad] */
    double vx, vy, omega;       /* free: initial velocity of G [m s^-1] and angular velocity
                                   [rad s^-1] (imposed: taken from the series) */
    double mass;                /* M [kg m^-1]: > 0 for a free body; 0 = not given (imposed) */
    double inertia;             /* I_G about G [kg m]: likewise */
    int fixed;                  /* free: SPH2D_DOF_* mask of the components held at their initial value */
    double fx_ext, fy_ext;      /* free: constant external force besides fluid and gravity [N m^-1] */
    double torque_ext;          /* free: constant external torque about G [N] */
    /* imposed motion: velocity series of G and omega (owned; n = 0 for a free body) */
    size_t n;                   /* samples; 1 = constant velocity */
    double *t, *svx, *svy, *somega; /* [s], [m s^-1], [m s^-1], [rad s^-1] */
    int interpolation;          /* SPH2D_INTERP_* */
    int hold;                   /* 1: the series is held at its end values outside [t0, tn] (the
                                   legacy /motions); 0: it must cover [0, t_end] */
    /* outline: a closed polygon in the body frame around the body's particles, along which the
     * MLS pressure is integrated into a second force estimate (n_outline = 0: none) */
    size_t n_outline;
    double *ox, *oy;            /* vertices [m] (owned) */
    double outline_support;     /* the pressure samples' reach, kernel supports, in [1, 4] */
    double outline_inset;       /* the pressure samples sit this far outside the outline, along
                                   its normal, in the fluid (0: on it) [m] */
} sph2d_body;

/* The run's reach in time, for the checks at set-up (docs/case-format.md):
 * - a run may take at most SPH2D_STEP_BUDGET steps, t_end / dt: the validation suite's
 *   finest runs take about 1e5 and a long study 1e7, so a budget of 1e9 is never reached by a
 *   real one, and a step that would need more (cfl 1e-300, dt_fixed 1e-12 s) is refused
 *   instead of stepping for years;
 * - an imposed series' times lie within SPH2D_SERIES_REACH t_end of t = 0 (beyond, the
 *   integral that places the body loses its metres to round-off) and are spaced at least
 *   t_end / SPH2D_STEP_BUDGET apart, the shortest step a run can take (a finer sample is never
 *   seen, and a cubic spline through it overflows). */
#define SPH2D_STEP_BUDGET 1e9
#define SPH2D_SERIES_REACH 1e6
/* An outline's pressure samples are at most SPH2D_OUTLINE_DS_DX dx apart along it
 * (body_surface.c); a body's outline may have at most SPH2D_OUTLINE_SAMPLES_MAX of them. */
#define SPH2D_OUTLINE_DS_DX 0.5
#define SPH2D_OUTLINE_SAMPLES_MAX 1e6

/* Probes (/probes): point pressure probes and vertical water-height gauges. */
#define SPH2D_PROBE_SUPPORT_MAX 4 /* largest /probes/pressure/support (kernel supports) */
typedef struct sph2d_probes {
    size_t n_pressure;
    double *px, *py; /* probe positions [m] (owned) */
    char **pname;    /* names (owned) */
    double *psupport; /* each probe's reach in kernel supports, in [1, SPH2D_PROBE_SUPPORT_MAX]
                       * (owned; NULL: all 1) */
    int32_t *pbody;   /* the body each probe moves with, -1 fixed; px, py of a probe on a body
                       * are its body-frame coordinates (owned; NULL: all fixed) */
    size_t n_height;
    double *hx;      /* gauge abscissa [m] */
    double *hy0, *hy1; /* the vertical segment searched for the free surface [m] */
    char **hname;
} sph2d_probes;

/* Pressure probe k's reach in kernel supports (1 where the case gives none). */
static inline double sph2d_probe_support(const sph2d_probes *p, size_t k)
{
    return p->psupport ? p->psupport[k] : 1.0;
}

typedef struct sph2d_case {
    size_t struct_size; /* sizeof(sph2d_case), set by sph2d_case_init and sph2d_case_read */
    int format_version;
    char *title;  /* owned, may be NULL */
    char *source; /* the file it was read from, for messages (owned, may be NULL) */
    size_t n;    /* particles */
    /* particle arrays, n each (owned): */
    double *x, *y;   /* position [m] */
    double *vx, *vy; /* velocity [m s^-1] */
    double *rho;     /* density [kg m^-3] (replaced at start with hydrostatic_init) */
    double *mass;    /* mass [kg m^-1] */
    uint8_t *kind;   /* SPH2D_FLUID / SPH2D_BOUNDARY */
    int32_t *body;   /* index into bodies, -1 = none (a fixed wall or fluid) */
    double *nx, *ny; /* a boundary particle's vector to the wall surface it stands for [m]
                        (/particles/normal_x, normal_y; NULL when the case has none): its
                        ghost node, mirrored across the wall, is at x + 2 n */
    sph2d_params params;
    sph2d_plugin_choice kernel, eos, rheology, contact;
    size_t n_bodies;
    sph2d_body *bodies; /* owned */
    int legacy_motions; /* the bodies came from /motions and /particles/motion (the imposed
                           motions of earlier files), which messages then name */
    sph2d_probes probes;
} sph2d_case;

/* Zeroes the case and sets parameter defaults and empty parameter sets (SPH2D_ERR_ABI, the
 * case untouched, for another layout). */
int sph2d_case_init_sized(sph2d_case *c, size_t size);
#define sph2d_case_init(c) sph2d_case_init_sized((c), sizeof(sph2d_case))
/* Allocates the particle arrays for n particles (zeroed, body = -1). */
int sph2d_case_alloc_particles(sph2d_case *c, size_t n);
/* Allocates zeroed wall normals nx, ny for the case's c->n particles (replacing any). */
int sph2d_case_alloc_normals(sph2d_case *c);
void sph2d_case_free(sph2d_case *c);
/* Reads and checks a case file.  Every bad input gives one message naming the file,
 * field and value, and SPH2D_ERR_INPUT (or SPH2D_ERR_IO when unreadable). */
int sph2d_case_read_sized(const char *path, sph2d_case *c, size_t size, sph2d_error *err);
#define sph2d_case_read(path, c, err) sph2d_case_read_sized((path), (c), sizeof(sph2d_case), (err))
/* Checks the physical consistency of a case already in memory (what _read checks after
 * parsing): shapes, finiteness, positivity, particles inside the domain, probes. */
int sph2d_case_check(const sph2d_case *c, const char *where, sph2d_error *err);
/* Writes a case file (tests, benchmark). */
int sph2d_case_write(const char *path, const sph2d_case *c, sph2d_error *err);
/* Rewrites a case file of an earlier format, or one written without checksums, in the
 * current format (`sph2d convert`); exit-code statuses as sph2d_case_read. */
int sph2d_case_convert(const char *in, const char *out, sph2d_error *err);
/* Prints a summary of a case or output file (what `sph2d info` shows). */
int sph2d_file_info(const char *path, FILE *out, sph2d_error *err);

/* ------------------------------------------------------------------ plugins */

/* The plugins found, and the objects refused with their reasons. */
typedef struct sph2d_registry sph2d_registry;

sph2d_registry *sph2d_registry_create(void);
void sph2d_registry_free(sph2d_registry *r);
/* Loads every plugin of one shared object.  A refusal is recorded (see _refused) and
 * returned as SPH2D_ERR_PLUGIN with the reason in err.  The file is checked before the
 * dynamic loader sees it: only a regular file is opened (without blocking: a FIFO never
 * waits for a writer), and its ELF headers must describe this build's kind of shared object
 * lying inside the file (one cut short would be mapped past its end: SIGBUS). */
int sph2d_registry_load_file(sph2d_registry *r, const char *path, sph2d_error *err);
/* Loads every *.so of a folder (refusals recorded, not returned); a missing folder is
 * skipped.  Returns 0. */
int sph2d_registry_load_dir(sph2d_registry *r, const char *dir);
/* The standard search: each folder of `extra` (colon-separated, may be NULL), then of
 * $SPH2D_PLUGIN_PATH, then the plugin folder of the build or install tree.  Returns 0, or
 * SPH2D_ERR_INPUT when a folder of `extra` or $SPH2D_PLUGIN_PATH cannot be read (recorded as
 * a refusal under "the extra plugin folders" or "SPH2D_PLUGIN_PATH"; the rest is loaded). */
int sph2d_registry_load_search_path(sph2d_registry *r, const char *extra);
/* Checks a colon-separated list of plugin folders (NULL and empty entries allowed): 0, or
 * SPH2D_ERR_INPUT naming `label` (e.g. "SPH2D_PLUGIN_PATH"), the list and the first entry
 * that is not a folder that can be read.  To refuse a search before loading anything. */
int sph2d_plugin_folders_check(const char *label, const char *folders, sph2d_error *err);
size_t sph2d_registry_count(const sph2d_registry *r);
/* 1 when a load ran out of memory, so that a plugin may be missing from the registry. */
int sph2d_registry_incomplete(const sph2d_registry *r);
/* Plugin i's descriptor (checked at load: its function table, ->functions, is of its kind and
 * of at least ABI 2.0's size), and the file it came from. */
const sph2d_plugin_descriptor *sph2d_registry_get(const sph2d_registry *r, size_t i,
                                                  const char **file);
size_t sph2d_registry_refused_count(const sph2d_registry *r);
/* Refusal i: the reason, and the file. */
const char *sph2d_registry_refused(const sph2d_registry *r, size_t i, const char **file);
/* The descriptor of the plugin of that kind and id, or NULL. */
const sph2d_plugin_descriptor *sph2d_registry_find(const sph2d_registry *r, int kind,
                                                   const char *id, const char **file);
const char *sph2d_kind_name(int kind); /* "kernel", "eos", "rheology", "contact", "?" */

/* A created plugin instance: descriptor, state and the host table given to it. */
typedef struct sph2d_instance sph2d_instance;

/* Finds (loading choice->file first when set), checks the parameters against the
 * plugin's spec list and creates an instance.  `where` prefixes messages. */
int sph2d_instance_create(sph2d_registry *r, int kind, const sph2d_plugin_choice *choice,
                          const char *where, sph2d_instance **out, sph2d_error *err);
void sph2d_instance_free(sph2d_instance *inst);
const sph2d_plugin_descriptor *sph2d_instance_descriptor(const sph2d_instance *inst);
/* Its kind's function table (descriptor->functions: a sph2d_kernel_functions for a kernel,
 * and so on). */
const void *sph2d_instance_functions(const sph2d_instance *inst);
/* The instance's extension of id `id` (plugin.h, SPH2D_EXT_*), asked for once after create()
 * and checked then (its struct_size at least ABI 2.0's, its major version 2), or NULL when
 * the instance has none of that id or the host does not know the id. */
const void *sph2d_instance_extension(const sph2d_instance *inst, const char *id);
void *sph2d_instance_state(const sph2d_instance *inst);
const char *sph2d_instance_file(const sph2d_instance *inst);
const sph2d_paramset *sph2d_instance_params(const sph2d_instance *inst);
/* Turns a failed plugin call's status into an error naming the plugin and its message. */
int sph2d_instance_fail(const sph2d_instance *inst, int status, const char *call, sph2d_error *err);

/* ------------------------------------------------------------------ output files */

/* Diagnostics of one sample (/series/diagnostics). */
typedef struct sph2d_diagnostics {
    double time;     /* [s] */
    int64_t step;    /* steps done */
    double dt;       /* last time step [s] */
    double ekin;     /* kinetic energy of the fluid [J m^-1] */
    double epot;     /* potential energy of the fluid, -m g.x [J m^-1] */
    double eint;     /* internal (EOS) energy of the fluid [J m^-1] */
    double mass;     /* total fluid mass [kg m^-1] */
    double vmax;     /* max fluid speed [m s^-1] */
    double px, py;   /* momentum of the fluid, sum m v [kg s^-1] */
    double edis;     /* work the pair terms (artificial viscosity, viscous laws) took from
                        particles and bodies since t = 0, -integral sum m v.a_visc dt [J m^-1];
                        NaN unless the parameter energy_work is 1 */
    double econtact; /* work the contact law took from the bodies since t = 0 [J m^-1] */
} sph2d_diagnostics;

/* One body at one sample (/series/bodies). */
typedef struct sph2d_body_sample {
    double x, y, angle;        /* G [m] and theta [rad] */
    double vx, vy, omega;      /* velocity of G [m s^-1], angular velocity [rad s^-1] */
    double fx, fy, torque;     /* force [N m^-1] and torque about G [N] of the fluid on the body's
                                  particles, from the step's last force evaluation */
    double fx_p, fy_p, torque_p; /* the same from the MLS pressure integrated over the outline,
                                    -integral p n dl, at the sample's state (NaN without one) */
    double fx_c, fy_c, torque_c; /* the contact law's load: a force law's at the last force
                                    evaluation, an impulse law's momentum change over the last
                                    step divided by dt; 0 without contact */
    double contacts;             /* contacts the law acted on then */
} sph2d_body_sample;

/* What made an output file (/provenance). */
typedef struct sph2d_provenance_plugin {
    const char *kind, *id, *version, *file;
    const sph2d_paramset *params;
} sph2d_provenance_plugin;

typedef struct sph2d_provenance {
    const char *case_path; /* the case file */
    int threads;           /* OpenMP threads */
    size_t n_plugins;
    sph2d_provenance_plugin plugins[8];
} sph2d_provenance;

typedef struct sph2d_output sph2d_output;

/* Creates an output file (refused when it exists unless overwrite), writes the provenance,
 * the parameters, the probes' description and empty series. */
int sph2d_output_open_sized(const char *path, int overwrite, const sph2d_case *c,
                            const sph2d_provenance *prov, size_t prov_size, sph2d_output **out,
                            sph2d_error *err);
#define sph2d_output_open(path, overwrite, c, prov, out, err) \
    sph2d_output_open_sized((path), (overwrite), (c), (prov), sizeof(sph2d_provenance), (out), (err))
/* Opens the output file of an interrupted or killed run for `sph2d run --resume`: keeps its
 * frames [0, frames) and the first `rows` rows of its series, drops what came after (the
 * resumed run writes it again) and sets the status back to "running".  SPH2D_ERR_INPUT for a
 * completed run or a file that does not match the case. */
int sph2d_output_resume(const char *path, const sph2d_case *c, size_t frames, uint64_t rows,
                        sph2d_output **out, sph2d_error *err);
/* 1 when path is an output file whose run completed. */
int sph2d_output_completed(const char *path);
/* Writes what HDF5 holds in its cache (the samples since the last frame) to the file. */
int sph2d_output_flush(sph2d_output *o, sph2d_error *err);
/* Series rows and frames written so far. */
uint64_t sph2d_output_rows(const sph2d_output *o);
size_t sph2d_output_frames(const sph2d_output *o);
/* One frame /frames/NNNNNN, particles in the case's order; flushed, XDMF rewritten. */
int sph2d_output_frame(sph2d_output *o, double time, int64_t step, size_t n, const double *x,
                       const double *y, const double *vx, const double *vy, const double *rho,
                       const double *p, const uint8_t *kind, sph2d_error *err);
/* One row of /series/diagnostics, of the probe series (values per probe, NaN when a
 * probe sees no fluid) and of the bodies' series (bodies: the case's n_bodies samples, may
 * be NULL when it has none). */
int sph2d_output_sample_sized(sph2d_output *o, const sph2d_diagnostics *d, size_t d_size,
                              const double *pressure, const double *height,
                              const sph2d_body_sample *bodies, size_t body_size, sph2d_error *err);
#define sph2d_output_sample(o, d, pressure, height, bodies, err)                                \
    sph2d_output_sample_sized((o), (d), sizeof(sph2d_diagnostics), (pressure), (height), (bodies), \
                              sizeof(sph2d_body_sample), (err))
/* Records the end (status, message, steps, wall time) and closes; o is freed.  Always
 * closes, even when it returns an error. */
int sph2d_output_close(sph2d_output *o, int status, const char *message, int64_t steps,
                       double wall_time_s, sph2d_error *err);

/* ------------------------------------------------------------------ simulation */

typedef struct sph2d_sim sph2d_sim;

/* Makes a simulation from a checked case: creates the plugin instances, samples the
 * kernel, sets the hydrostatic density, computes the initial pressure. */
int sph2d_sim_create(const sph2d_case *c, sph2d_registry *r, sph2d_sim **out, sph2d_error *err);
void sph2d_sim_free(sph2d_sim *s);
/* Advances one time step.  SPH2D_ERR_UNSTABLE names the step, time and particle. */
int sph2d_sim_step(sph2d_sim *s, sph2d_error *err);
double sph2d_sim_time(const sph2d_sim *s);
int64_t sph2d_sim_steps(const sph2d_sim *s);
double sph2d_sim_dt(const sph2d_sim *s);
size_t sph2d_sim_count(const sph2d_sim *s);
/* Copies the state into arrays of n (case order).  Any pointer may be NULL. */
void sph2d_sim_get_state(const sph2d_sim *s, double *x, double *y, double *vx, double *vy,
                         double *rho, double *p, uint8_t *kind);
int sph2d_sim_diagnostics_sized(sph2d_sim *s, sph2d_diagnostics *d, size_t size, sph2d_error *err);
#define sph2d_sim_diagnostics(s, d, err) sph2d_sim_diagnostics_sized((s), (d), sizeof(sph2d_diagnostics), (err))
/* Probe values now: pressure[n_pressure] [Pa] and height[n_height] [m] (either may be NULL). */
int sph2d_sim_probes(sph2d_sim *s, double *pressure, double *height, sph2d_error *err);
/* The bodies now: out[n_bodies] (position, velocity, both estimates of the fluid's load). */
int sph2d_sim_bodies_sized(sph2d_sim *s, sph2d_body_sample *out, size_t size, sph2d_error *err);
#define sph2d_sim_bodies(s, out, err) sph2d_sim_bodies_sized((s), (out), sizeof(sph2d_body_sample), (err))
/* Provenance of the instances (valid while s lives; SPH2D_ERR_ABI for another layout). */
int sph2d_sim_provenance_sized(const sph2d_sim *s, sph2d_provenance *prov, size_t size, sph2d_error *err);
#define sph2d_sim_provenance(s, prov, err) sph2d_sim_provenance_sized((s), (prov), sizeof(sph2d_provenance), (err))
/* The build of the pair loop a simulation created now runs: "x86-64-v3" or "baseline"
 * (results agree between builds to rounding, and are bitwise reproducible within one;
 * SPH2D_PAIR_LOOP=base in the environment selects the baseline; sph2d_sim_create refuses
 * another non-empty value with SPH2D_ERR_INPUT, and this function then names the automatic
 * choice). */
const char *sph2d_pair_loop_build(void);

/* Called at each sample of sph2d_run: time, end time, steps, the last dt. */
typedef void (*sph2d_progress_fn)(void *user, double time, double t_end, int64_t steps);

/* Fill with sph2d_run_options_init (the defaults below), then set what differs. */
typedef struct sph2d_run_options {
    int threads;                  /* OpenMP threads, 0 = default */
    int overwrite;                /* replace an existing output file */
    const char *case_path;        /* for provenance */
    const volatile int *stop;     /* when *stop becomes non-zero, stop after the step */
    sph2d_progress_fn progress;   /* may be NULL */
    void *progress_user;
    int64_t max_steps;            /* stop after this many steps, 0 = run to t_end */
    int write_output;             /* 0: no output file (benchmark) */
    int checkpoint;               /* 1: after each frame, the restart file OUT.restart.h5 that
                                     sph2d_resume continues from (removed once completed) */
    /* fields appended later go here, each with its default in sph2d_run_options_init */
} sph2d_run_options;

/* The first layout's size: a smaller struct is refused (LP64). */
#define SPH2D_RUN_OPTIONS_SIZE_V0 56u
/* The defaults: threads 0, overwrite 0, no case path, no stop flag, no progress, max_steps 0,
 * write_output 1, checkpoint 1. */
void sph2d_run_options_init(sph2d_run_options *opt);

/* Runs a case to its end time, writing frames and series to out_path.  On an instability
 * or interrupt the file keeps every completed frame and records the status. */
int sph2d_run_sized(const sph2d_case *c, sph2d_registry *r, const char *out_path,
                    const sph2d_run_options *opt, size_t opt_size, sph2d_error *err);
#define sph2d_run(c, r, out_path, opt, err) \
    sph2d_run_sized((c), (r), (out_path), (opt), sizeof(sph2d_run_options), (err))
/* Continues the run whose output is out_path from its restart file (the last frame written
 * with a checkpoint), reading the case file the run started from (refused when it changed
 * since).  The final state is the one the run would have reached uninterrupted, bit for bit.
 * opt->overwrite and opt->case_path are not used. */
int sph2d_resume_sized(const char *out_path, sph2d_registry *r, const sph2d_run_options *opt,
                       size_t opt_size, sph2d_error *err);
#define sph2d_resume(out_path, r, opt, err) \
    sph2d_resume_sized((out_path), (r), (opt), sizeof(sph2d_run_options), (err))

#ifdef __cplusplus
}
#endif
#endif /* SPH2D_SPH2D_H */
