/* check-plugin fixture: an EOS whose c is not sqrt(dp/drho) (c0 at every density, where Tait's
 * is c0 (rho/rho0)^3): the sound-speed check fails. */
#define LF_ID "eos_sound"
#define LF_KIND LF_EOS
#define LF_C(rho) ((void)(rho), LF_C0)
#include "law_fixture.h"
