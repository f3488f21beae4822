/* check-plugin fixture: a rheology creating energy (Monaghan's Pi_ab with the wrong sign, so that
 * approaching pairs are pushed together): the dissipation check fails. */
#define LF_ID "rheology_sign"
#define LF_KIND LF_RHEOLOGY
#define LF_PI(b, i) (-lf_monaghan_pi(b, i))
#include "law_fixture.h"
