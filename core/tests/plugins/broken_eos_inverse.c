/* check-plugin fixture: an EOS whose inverse disagrees with it (the linearised inverse
 * rho0 (1 + p / (rho0 c0^2)) of Tait's p): the inverse check fails. */
#define LF_ID "eos_inverse"
#define LF_KIND LF_EOS
#define LF_RHO(p) (LF_RHO0 * (1.0 + (p) / (LF_RHO0 * LF_C0 * LF_C0)))
#include "law_fixture.h"
