/* check-plugin fixture: an EOS not monotone, Tait's p minus 0.7 rho0 c0^2 (rho/rho0 - 1), whose
 * dp/drho = c0^2 ((rho/rho0)^6 - 0.7) < 0 below 0.942 rho0; its c = sqrt(|dp/drho|) and its
 * inverse Tait's.  A law that falls has there no sound speed and no inverse: monotone,
 * sound_speed and inverse fail. */
#define LF_ID "eos_monotone"
#define LF_KIND LF_EOS
#define LF_P(rho) (lf_tait_p(rho) - 0.7 * LF_RHO0 * LF_C0 * LF_C0 * ((rho) / LF_RHO0 - 1.0))
#define LF_C(rho) (LF_C0 * sqrt(fabs(pow((rho) / LF_RHO0, 6.0) - 0.7)))
#include "law_fixture.h"
