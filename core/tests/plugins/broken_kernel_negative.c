/* check-plugin fixture: a kernel negative near its support's end, N (1 - a q^2) w_Wendland with
 * a = 0.3 and N = 1 / (1 - a 5/9) = 1.2 (the Wendland's second moment is 5/9): normalised and
 * compact, but w < 0 for q > 1.83 and dw/dq > 0 before q = 2: the positivity check fails. */
#define LF_ID "kernel_negative"
#define LF_KIND LF_KERNEL
#define LF_W(q) (1.2 * (1.0 - 0.3 * (q) * (q)) * lf_wendland_w(q))
#define LF_DW(q) (1.2 * (-0.6 * (q) * lf_wendland_w(q) + (1.0 - 0.3 * (q) * (q)) * lf_wendland_dw(q)))
#include "law_fixture.h"
