/* check-plugin fixture: a stress law with a sign error, S_xy = rho nu (du/dy - dv/dx) (the
 * vorticity, where the strain rate du/dy + dv/dx belongs): right in a simple shear, but not zero
 * for a rigid rotation and not objective. */
#define LF_ID "stress_rotation"
#define LF_KIND LF_RHEOLOGY
#define LF_NU 1e-2
#define LF_STRESS(g, s)                                                                      \
    ((s)[0] = LF_NU * ((g)[0] - (g)[3]), (s)[1] = LF_NU * ((g)[1] - (g)[2]),                  \
     (s)[2] = LF_NU * ((g)[3] - (g)[0]))
#include "law_fixture.h"
