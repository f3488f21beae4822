/* check-plugin fixture: a correct laminar viscosity (Lo & Shao 2002), visc_ab = 4 nu x_ab.grad W /
 * ((rho_a + rho_b)(r^2 + 0.01 h^2)) = 4 nu F r^2 / ((rho_a + rho_b)(r^2 + 0.01 h^2)), nu = 1e-2
 * m2 s-1, without Pi_ab: every check passes, the viscosity one included. */
#define LF_ID "laminar"
#define LF_KIND LF_RHEOLOGY
#define LF_NU 1e-2
#define LF_PI(b, i) 0.0
#define LF_VISC(b, i) (4.0 * LF_NU * (b)->f[i] * (b)->r2[i] / (((b)->rho_a + (b)->rho_b[i]) * ((b)->r2[i] + 0.01 * (b)->h * (b)->h)))
#include "law_fixture.h"
