/* ABI fixture: a kernel requiring a host capability no host of ABI 1.2 has. */
#define FX_ID "needs_host"
#define FX_REQUIRED 0x100u
#include "fixture.h"
