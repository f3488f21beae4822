/* check-plugin fixture: a correct Newtonian stress law, S = 2 rho nu (D - tr(D) I / 2) with
 * D = (L + L^T)/2, nu = 1e-2 m2 s-1: every check passes. */
#define LF_ID "newtonian"
#define LF_KIND LF_RHEOLOGY
#define LF_NU 1e-2
#define LF_STRESS(g, s)                                                                      \
    ((s)[0] = LF_NU * ((g)[0] - (g)[3]), (s)[1] = LF_NU * ((g)[1] + (g)[2]),                  \
     (s)[2] = LF_NU * ((g)[3] - (g)[0]))
#include "law_fixture.h"
