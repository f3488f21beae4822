/* The table of core parameters (/parameters of a case file): names, units, defaults, bounds. */
#include <math.h>
#include <stddef.h>
#include <string.h>

#include "layout.h"
#include "sph2d/sph2d.h"

#define MIN SPH2D_PARAM_HAS_MIN
#define MAX SPH2D_PARAM_HAS_MAX
#define POS (SPH2D_PARAM_HAS_MIN | SPH2D_PARAM_MIN_EXCLUSIVE)
#define REQ SPH2D_PARAM_REQUIRED
#define ROW(nm, ty, fl, def, dstr, lo, hi, un, desc, field, ch)                                   \
    {{SPH2D_HEADER(sph2d_param_spec), nm, ty, fl, def, dstr, lo, hi, un, desc},                  \
     offsetof(sph2d_params, field), ch}
#define DBL SPH2D_PARAM_DOUBLE
#define INT SPH2D_PARAM_INT
#define STR SPH2D_PARAM_STRING

static const sph2d_core_param table[] = {
    ROW("h", DBL, POS | REQ, 0, NULL, 0, 0, "m", "smoothing length", h, NULL),
    ROW("dx", DBL, POS | REQ, 0, NULL, 0, 0, "m", "initial particle spacing", dx, NULL),
    ROW("gravity_x", DBL, 0, 0.0, NULL, 0, 0, "m s-2", "body force per unit mass, x", gravity_x, NULL),
    ROW("gravity_y", DBL, 0, -9.81, NULL, 0, 0, "m s-2", "body force per unit mass, y", gravity_y, NULL),
    ROW("domain_xmin", DBL, REQ, 0, NULL, 0, 0, "m", "domain lower x bound", domain_xmin, NULL),
    ROW("domain_xmax", DBL, REQ, 0, NULL, 0, 0, "m", "domain upper x bound", domain_xmax, NULL),
    ROW("domain_ymin", DBL, REQ, 0, NULL, 0, 0, "m", "domain lower y bound", domain_ymin, NULL),
    ROW("domain_ymax", DBL, REQ, 0, NULL, 0, 0, "m", "domain upper y bound", domain_ymax, NULL),
    ROW("t_end", DBL, POS | REQ, 0, NULL, 0, 0, "s", "end time", t_end, NULL),
    ROW("output_interval", DBL, POS | REQ, 0, NULL, 0, 0, "s", "time between frames",
        output_interval, NULL),
    ROW("probe_interval", DBL, MIN, 0.0, NULL, 0, 0, "s",
        "time between probe/diagnostic samples (0: output_interval)", probe_interval, NULL),
    /* published SPH runs take 0.1 to 0.4 (Monaghan 1992: 0.3; SPHYSICS, DualSPHysics: 0.2);
     * 1e-3 leaves room for any time-convergence study, and below it a run only steps longer */
    ROW("cfl", DBL, MIN | MAX, 0.2, NULL, 1e-3, 1, "1", "Courant number of the variable step", cfl, NULL),
    ROW("dt_fixed", DBL, MIN, 0.0, NULL, 0, 0, "s", "fixed time step (0: variable)", dt_fixed, NULL),
    ROW("dt_min", DBL, MIN, 0.0, NULL, 0, 0, "s", "a variable step below this is an instability",
        dt_min, NULL),
    ROW("integrator", STR, 0, 0, "symplectic", 0, 0, "", "time integrator", integrator,
        "symplectic|verlet"),
    ROW("verlet_euler_every", INT, MIN, 40, NULL, 1, 0, "1", "Verlet: an Euler step every N steps",
        verlet_euler_every, NULL),
    ROW("sigma", INT, MIN | MAX, 2, NULL, 1, 2, "1",
        "sigma form: 2 Monaghan (1992), 1 Colagrossi & Landrini (2003)", sigma, NULL),
    ROW("delta_sph", DBL, MIN | MAX, 0.0, NULL, 0, 1, "1",
        "delta-SPH density diffusion coefficient, 0 off", delta_sph, NULL),
    ROW("delta_sph_variant", STR, 0, 0, "molteni", 0, 0, "",
        "delta-SPH form: Molteni & Colagrossi 2009, Fourtakas et al. 2019 (hydrostatic part removed) "
        "or Antuono et al. 2010 (renormalised gradients removed)",
        delta_sph_variant, "molteni|fourtakas|antuono"),
    ROW("shepard_every", INT, MIN, 0, NULL, 0, 0, "1", "Shepard density filter every N steps, 0 off",
        shepard_every, NULL),
    ROW("reorder_every", INT, MIN, 1, NULL, 1, 0, "1", "sort particle storage by cell every N steps",
        reorder_every, NULL),
    ROW("hydrostatic_init", INT, MIN | MAX, 0, NULL, 0, 1, "1",
        "1: initial density from the hydrostatic pressure below hydrostatic_surface_y "
        "(fluid, and walls with fluid in their support)",
        hydrostatic_init, NULL),
    ROW("hydrostatic_surface_y", DBL, 0, 0.0, NULL, 0, 0, "m", "free-surface height for the hydrostatic start",
        hydrostatic_surface_y, NULL),
    ROW("boundary_rho_min_factor", DBL, MIN | MAX, 1.0, NULL, 0, 1, "1",
        "boundary density kept >= factor * rho0 (no suction by walls), 0 off",
        boundary_rho_min_factor, NULL),
    ROW("boundary_model", STR, 0, 0, "dynamic", 0, 0, "",
        "wall model: dynamic boundary particles (SPHYSICS), Adami, Hu & Adams 2012 "
        "(wall pressure extrapolated from the fluid), or mdbc, English et al. 2021 (wall "
        "density extrapolated from a ghost node mirrored across the wall; needs normals)",
        boundary_model, "dynamic|adami|mdbc"),
    ROW("wall_viscosity", INT, MIN | MAX, 1, NULL, 0, 1, "1",
        "1: the rheology's pair terms (artificial viscosity) act between fluid and boundary "
        "particles as between fluid ones (SPHYSICS: a friction along walls); 0: not, the walls "
        "are free-slip and act on the fluid through pressure only",
        wall_viscosity, NULL),
    ROW("energy_work", INT, MIN | MAX, 0, NULL, 0, 1, "1",
        "1: the work the rheology's pair terms take is summed over the particles at every "
        "force evaluation (the diagnostics' edis; 5-10% of a step on one thread), 0: not "
        "(edis is NaN)",
        energy_work, NULL),
};

const sph2d_core_param *sph2d_core_params(size_t *n)
{
    *n = sizeof table / sizeof table[0];
    return table;
}

int sph2d_params_defaults_sized(sph2d_params *p, size_t size)
{
    if (size != sizeof *p)
        return sph2d_layout_exact("sph2d_params", size, sizeof *p, NULL);
    memset(p, 0, sizeof *p);
    for (size_t k = 0; k < sizeof table / sizeof table[0]; k++) {
        const sph2d_core_param *row = &table[k];
        char *field = (char *)p + row->offset;
        if (row->spec.type == SPH2D_PARAM_DOUBLE)
            *(double *)field = row->spec.default_value;
        else /* INT, and string enums stored as their index (0 = first choice) */
            *(int64_t *)field = (int64_t)row->spec.default_value;
    }
    return SPH2D_OK;
}
