/* check-plugin fixture: a kernel not normalised (Wendland's times 1.1, its derivative too, as a
 * wrong constant would make it): normalisation and the lattice sums fail. */
#define LF_ID "kernel_norm"
#define LF_KIND LF_KERNEL
#define LF_W(q) (1.1 * lf_wendland_w(q))
#define LF_DW(q) (1.1 * lf_wendland_dw(q))
#include "law_fixture.h"
