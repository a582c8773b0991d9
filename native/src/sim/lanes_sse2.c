/* lanes_sse2.c - the batch kernel at 2 lanes (SSE2, -march=x86-64: lanes/fly_lanes.h), where
 * lanes_levels.h compiles it. */
#include "lanes_levels.h"
#if QS_LANES_X86
#pragma GCC target("arch=x86-64")
QS_LANES_ZERO_BY_STORES
/* GCC 12's SLP vectorizer forms, in the paper laws' tick, a two-lane select on 64-bit integer
 * lanes that SSE2 cannot compare, and then stops with an internal compiler error
 * (gimple_expand_vec_cond_expr) once the lane atan2 is in the unit. The kernel's vectors are
 * written by hand; the scalar parts lose nothing worth having, and no value changes (SLP does
 * not reassociate). */
#pragma GCC optimize("no-tree-slp-vectorize")
#define QS_W 2
#define QS_LANES_ENTRY qs_lanes_fly_sse2
#include "../lanes/fly_lanes.h"
#else
typedef int qs_lanes_sse2_not_compiled;   /* ISO C: a translation unit is not empty */
#endif
