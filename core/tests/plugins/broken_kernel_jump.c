/* check-plugin fixture: a kernel whose w jumps at q = 1 (Wendland's with its inner piece 2%
 * too high, as a piecewise kernel with one wrong constant would be), its dw/dq Wendland's:
 * the gradient check sees the jump; the normalisation is 1.7% off. */
#define LF_ID "kernel_jump"
#define LF_KIND LF_KERNEL
#define LF_W(q) ((q) < 1.0 ? 1.02 * lf_wendland_w(q) : lf_wendland_w(q))
#include "law_fixture.h"
