/* isa.c - the lane kernels' levels (sim/lanes_levels.h): which this build has and this processor
 * runs, chosen at run time (docs/lanes.md). */
#include "lanes_levels.h"

static const int LANE_WIDTH[QS_ISA_LEVELS] = {1, 2, 4, 8};

int qs_isa_available(void)
{
    int mask = 1 << QS_ISA_SCALAR;
#if QS_LANES_X86
    __builtin_cpu_init();
    mask |= 1 << QS_ISA_SSE2;   /* the x86-64 baseline */
    if (__builtin_cpu_supports("x86-64-v3"))
        mask |= 1 << QS_ISA_AVX2;
    if (__builtin_cpu_supports("x86-64-v4"))
        mask |= 1 << QS_ISA_AVX512;
#endif
    return mask;
}

int qs_isa_best(void)
{
    const int mask = qs_isa_available();
    int level = QS_ISA_LEVELS - 1;
    while (level > 0 && !(mask & (1 << level)))
        --level;
    return level;
}

int qs_isa_lane_width(int level)
{
    return level >= 0 && level < QS_ISA_LEVELS ? LANE_WIDTH[level] : 0;
}

qs_lanes_kernel qs_isa_kernel(int level)
{
    if (level < 0 || level >= QS_ISA_LEVELS || !(qs_isa_available() & (1 << level)))
        return NULL;
    switch (level) {
#if QS_LANES_X86
    case QS_ISA_SSE2:
        return qs_lanes_fly_sse2;
    case QS_ISA_AVX2:
        return qs_lanes_fly_avx2;
    case QS_ISA_AVX512:
        return qs_lanes_fly_avx512;
#endif
    default:
        return qs_lanes_fly_scalar;
    }
}
