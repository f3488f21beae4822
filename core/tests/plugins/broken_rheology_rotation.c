/* check-plugin fixture: a rheology not zero for rigid rotation, a drag on v_ab from the upwind
 * neighbours only (x_ab . e_x > 0).  On the lattice a law that is symmetric (visc_ab = visc_ba)
 * and objective gives zero for a rigid rotation by symmetry, so this one also fails those:
 * rigid_rotation, objectivity and pair_symmetry fail. */
#define LF_ID "rheology_rotation"
#define LF_KIND LF_RHEOLOGY
#define LF_VISC(b, i) ((b)->dx[i] > 0.0 ? -0.1 * (b)->c_a * (b)->h / ((b)->rho_a * ((b)->r2[i] + 0.01 * (b)->h * (b)->h)) : 0.0)
#include "law_fixture.h"
