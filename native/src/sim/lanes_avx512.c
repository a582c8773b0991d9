/* lanes_avx512.c - the batch kernel at 8 lanes (AVX-512, -march=x86-64-v4: lanes/fly_lanes.h), where
 * lanes_levels.h compiles it. */
#include "lanes_levels.h"
#if QS_LANES_X86
#pragma GCC target("arch=x86-64-v4")
QS_LANES_ZERO_BY_STORES
#define QS_W 8
#define QS_LANES_ENTRY qs_lanes_fly_avx512
#include "../lanes/fly_lanes.h"
#else
typedef int qs_lanes_avx512_not_compiled;   /* ISO C: a translation unit is not empty */
#endif
