/* check-plugin fixture: a kernel whose derivative is wrong (-4 instead of -35/(4 pi) / (7/(4 pi))
 * = -5 in dw/dq = -5 C q (1 - q/2)^3): the gradient check and the gradient moment fail. */
#define LF_ID "kernel_grad"
#define LF_KIND LF_KERNEL
#define LF_DW(q) (0.8 * lf_wendland_dw(q))
#include "law_fixture.h"
