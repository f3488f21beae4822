/* ABI fixture: a kernel whose create() logs a warning through host->log. */
#define FX_ID "logs"
#define FX_LOG 1
#include "fixture.h"
