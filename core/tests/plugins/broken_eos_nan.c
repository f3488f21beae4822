/* check-plugin fixture: an EOS returning NaN, its c above 1.05 rho0 (as a square root of a
 * negative number would): the checks that ask for c there (finite, sound_speed, determinism)
 * fail, saying what it returned. */
#define LF_ID "eos_nan"
#define LF_KIND LF_EOS
#define LF_C(rho) ((rho) > 1.05 * LF_RHO0 ? NAN : lf_tait_c(rho))
#include "law_fixture.h"
