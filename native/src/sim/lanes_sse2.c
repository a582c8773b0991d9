/* lanes_sse2.c - the batch kernel at 2 lanes (SSE2, -march=x86-64: lanes/fly_lanes.h), where
 * lanes_levels.h compiles it. */
#include "lanes_levels.h"
#if QS_LANES_X86
#pragma GCC target("arch=x86-64")
QS_LANES_ZERO_BY_STORES
#define QS_W 2
#define QS_LANES_ENTRY qs_lanes_fly_sse2
#include "../lanes/fly_lanes.h"
#else
typedef int qs_lanes_sse2_not_compiled;   /* ISO C: a translation unit is not empty */
#endif
