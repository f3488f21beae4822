/* check-plugin fixture: a kernel not compact (Wendland's without the clamp of 1 - q/2 at 0, so
 * that w > 0 again beyond q_max = 2): the compact-support check fails. */
#define LF_ID "kernel_compact"
#define LF_KIND LF_KERNEL
#define LF_W(q) (LF_WC * pow(1.0 - 0.5 * (q), 4.0) * (2.0 * (q) + 1.0))
#define LF_DW(q) (-5.0 * LF_WC * (q) * pow(1.0 - 0.5 * (q), 3.0))
#include "law_fixture.h"
