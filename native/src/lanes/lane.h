/* lane.h - QS_W flights side by side: qs_lane holds one qs_real per flight (a "lane"), so that the
 * per-step mathematics is written once and compiled for every width (docs/lanes.md).
 *
 * QS_W = 1 (the default, and the only width of the C99 builds, the float build and the flight code
 * for microcontrollers): qs_lane is qs_real itself and every operation below is the plain scalar
 * one. QS_W > 1 (the lane kernels, compiled once per ISA level with GCC or Clang): qs_lane is a GCC
 * vector of QS_W qs_reals. In both, + - * / and the comparisons are C's operators (a scalar operand
 * is broadcast), and where flights may take different paths the code computes both and selects,
 * lane by lane, without a branch (qs_lane_select). Floating-point contraction must be off
 * (-ffp-contract=off): an FMA in one build and not in another would change the last bits.
 *
 * Masks (qs_lane_mask): what a comparison gives: at QS_W = 1 an int 0 or 1, at QS_W > 1 an integer
 * vector of 0 or all ones per lane; combine them with & | only (not && ||, not !). */
#ifndef QUADSMC_LANE_H
#define QUADSMC_LANE_H

#include <math.h>
#include <stdint.h>
#include <string.h>

#include "quadsmc_config.h"

#ifndef QS_W
#define QS_W 1
#endif

/* The unsigned integer of qs_real's width, for the sign and exponent bits. */
#ifdef QS_USE_FLOAT
typedef uint32_t qs_real_bits;
typedef int32_t qs_real_int;
#define QS_REAL_SIGN_SHIFT 31
#else
typedef uint64_t qs_real_bits;
typedef int64_t qs_real_int;
#define QS_REAL_SIGN_SHIFT 63
#endif

#if QS_W == 1

typedef qs_real qs_lane;
typedef qs_real_bits qs_lane_bits;
typedef int qs_lane_mask;

/* mask ? a : b, lane by lane */
static inline qs_lane qs_lane_select(qs_lane_mask mask, qs_lane a, qs_lane b)
{
    return mask ? a : b;
}

static inline qs_lane_bits qs_lane_as_bits(qs_lane x)
{
    qs_lane_bits b;
    memcpy(&b, &x, sizeof b);
    return b;
}

static inline qs_lane qs_lane_from_bits(qs_lane_bits b)
{
    qs_lane x;
    memcpy(&x, &b, sizeof x);
    return x;
}

/* a mask from its integer form: 0 -> none, anything else -> all (for qs_lane_select) */
static inline qs_lane_mask qs_lane_mask_of_bits(qs_lane_bits b)
{
    return b != 0;
}

static inline qs_lane qs_lane_sqrt(qs_lane x)
{
    return QS_SQRT(x);
}

static inline qs_lane qs_lane_splat(qs_real x)
{
    return x;
}

static inline qs_real qs_lane_get(qs_lane x, int lane)
{
    (void)lane;
    return x;
}

static inline void qs_lane_set(qs_lane *x, int lane, qs_real value)
{
    (void)lane;
    *x = value;
}

/* 1 if any lane of the mask is set */
static inline int qs_lane_any(qs_lane_mask mask)
{
    return mask != 0;
}

/* the mask's lanes as the bits of an unsigned (bit k: lane k) */
static inline unsigned qs_lane_mask_bits(qs_lane_mask mask)
{
    return mask != 0;
}

/* 1 if lane `lane` of the mask is set */
static inline int qs_lane_mask_get(qs_lane_mask mask, int lane)
{
    (void)lane;
    return mask != 0;
}

/* lane `lane` of the mask set (on not 0) or cleared */
static inline void qs_lane_mask_set(qs_lane_mask *mask, int lane, int on)
{
    (void)lane;
    *mask = on != 0;
}

/* the mask's complement (a mask of one lane is 0 or 1, so not ~) */
static inline qs_lane_mask qs_lane_mask_not(qs_lane_mask mask)
{
    return !mask;
}

/* the mask whose lane k is set where bit k of flags is (qs_lane_mask_bits' inverse) */
static inline qs_lane_mask qs_lane_mask_from_flags(unsigned flags)
{
    return (int)(flags & 1);
}

#else /* QS_W > 1: GCC vector extensions */

#if !defined(__GNUC__)
#error "QS_W > 1 needs GCC's vector extensions (GCC or Clang)"
#endif
#ifdef QS_USE_FLOAT
#error "the float build is one lane (QS_W = 1): lanes are for the host simulator, in double"
#endif

typedef qs_real qs_lane __attribute__((vector_size(QS_W * sizeof(qs_real))));
typedef qs_real_bits qs_lane_bits __attribute__((vector_size(QS_W * sizeof(qs_real))));
typedef qs_real_int qs_lane_mask __attribute__((vector_size(QS_W * sizeof(qs_real))));

/* a where the mask is set, else b: by the mask's bits, which AVX-512 does in one instruction
 * (vpternlogq) and SSE2 in three; at AVX2 one vblendvpd, which reads each lane's sign bit, the
 * same bits for a mask of 0 or all ones (two instructions fewer per select: GCC 12 does not
 * find the blend in the bit form) */
#if defined(__AVX__) && !defined(__AVX512F__) && QS_W == 4 && !defined(QS_USE_FLOAT)
#include <immintrin.h>
static inline qs_lane qs_lane_select(qs_lane_mask mask, qs_lane a, qs_lane b)
{
    return (qs_lane)_mm256_blendv_pd((__m256d)b, (__m256d)a, (__m256d)mask);
}
#else
static inline qs_lane qs_lane_select(qs_lane_mask mask, qs_lane a, qs_lane b)
{
    const qs_lane_bits m = (qs_lane_bits)mask;
    return (qs_lane)(((qs_lane_bits)a & m) | ((qs_lane_bits)b & ~m));
}
#endif

static inline qs_lane_bits qs_lane_as_bits(qs_lane x)
{
    return (qs_lane_bits)x;
}

static inline qs_lane qs_lane_from_bits(qs_lane_bits b)
{
    return (qs_lane)b;
}

static inline qs_lane_mask qs_lane_mask_of_bits(qs_lane_bits b)
{
    return (qs_lane_mask)(b != 0);
}

/* qs_lane_sqrt: IEEE sqrt lane by lane. qs_lane_mask_bits: the mask's lanes as the bits of an
 * unsigned (bit k: lane k), one instruction where the level has it, so that reading a mask lane by
 * lane (qs_lane_mask_get, qs_lane_any) stays in registers instead of a vector stored and read back
 * a lane at a time. */
#if defined(__AVX512F__) && QS_W == 8 && !defined(QS_USE_FLOAT)
#include <immintrin.h>
static inline qs_lane qs_lane_sqrt(qs_lane x) { return (qs_lane)_mm512_sqrt_pd((__m512d)x); }
static inline unsigned qs_lane_mask_bits(qs_lane_mask mask)
{
    return (unsigned)_mm512_test_epi64_mask((__m512i)mask, (__m512i)mask);
}
#elif defined(__AVX__) && QS_W == 4 && !defined(QS_USE_FLOAT)
#include <immintrin.h>
static inline qs_lane qs_lane_sqrt(qs_lane x) { return (qs_lane)_mm256_sqrt_pd((__m256d)x); }
static inline unsigned qs_lane_mask_bits(qs_lane_mask mask)
{
    return (unsigned)_mm256_movemask_pd((__m256d)mask);   /* a set lane is all ones */
}
#elif defined(__SSE2__) && QS_W == 2 && !defined(QS_USE_FLOAT)
#include <emmintrin.h>
static inline qs_lane qs_lane_sqrt(qs_lane x) { return (qs_lane)_mm_sqrt_pd((__m128d)x); }
static inline unsigned qs_lane_mask_bits(qs_lane_mask mask)
{
    return (unsigned)_mm_movemask_pd((__m128d)mask);
}
#else
static inline qs_lane qs_lane_sqrt(qs_lane x)
{
    int i;
    for (i = 0; i < QS_W; ++i)
        x[i] = QS_SQRT(x[i]);
    return x;
}
static inline unsigned qs_lane_mask_bits(qs_lane_mask mask)
{
    unsigned bits = 0;
    int i;
    for (i = 0; i < QS_W; ++i)
        bits |= (unsigned)(mask[i] != 0) << i;
    return bits;
}
#endif

static inline qs_lane qs_lane_splat(qs_real x)
{
    return x - (qs_lane){0};
}

static inline qs_real qs_lane_get(qs_lane x, int lane)
{
    return x[lane];
}

static inline void qs_lane_set(qs_lane *x, int lane, qs_real value)
{
    (*x)[lane] = value;
}

static inline int qs_lane_any(qs_lane_mask mask)
{
    return qs_lane_mask_bits(mask) != 0;
}

static inline int qs_lane_mask_get(qs_lane_mask mask, int lane)
{
    return (int)(qs_lane_mask_bits(mask) >> lane & 1);
}

static inline void qs_lane_mask_set(qs_lane_mask *mask, int lane, int on)
{
    (*mask)[lane] = on ? -1 : 0;
}

static inline qs_lane_mask qs_lane_mask_not(qs_lane_mask mask)
{
    return ~mask;
}

typedef char qs_lane_width_within_flags[QS_W <= 8 ? 1 : -1];   /* a group's flights as bits */

static inline qs_lane_mask qs_lane_mask_from_flags(unsigned flags)
{
    static const qs_real_int bit_of_lane[8] = {1, 2, 4, 8, 16, 32, 64, 128};
    qs_lane_mask bits;
    memcpy(&bits, bit_of_lane, sizeof bits);
    return (bits & (qs_real_int)flags) != 0;
}

#endif /* QS_W */

/* The kernel's pieces that run every step, inlined into it at W lanes (GCC's -O3 leaves them out
 * of line by their size); at one lane the compiler's choice, which keeps the flight code small. */
#if QS_W > 1 && defined(__GNUC__)
#define QS_LANE_STEP static inline __attribute__((always_inline))
#else
#define QS_LANE_STEP static inline
#endif

/* Per-lane fields: lane i of the result is the qs_real at byte offset i * stride from base (a
 * field of an array of structs, or stride sizeof(qs_real) for a plain array); lanes at or beyond
 * count get fill. */
static inline qs_lane qs_lane_gather(const void *base, size_t stride, int count, qs_real fill)
{
    qs_lane v = qs_lane_splat(fill);
    int i;
    for (i = 0; i < QS_W && i < count; ++i) {
        qs_real x;
        memcpy(&x, (const char *)base + (size_t)i * stride, sizeof x);
        qs_lane_set(&v, i, x);
    }
    return v;
}

/* The inverse: lanes 0 .. count - 1 of v to base + i * stride. */
static inline void qs_lane_scatter(qs_lane v, void *base, size_t stride, int count)
{
    int i;
    for (i = 0; i < QS_W && i < count; ++i) {
        const qs_real x = qs_lane_get(v, i);
        memcpy((char *)base + (size_t)i * stride, &x, sizeof x);
    }
}

/* The lanes where some of x[0 .. n) is not finite: v * 0 is 0 for a finite v and NaN for an
 * infinite or NaN one, so one test of the sum covers them (at one lane: 1 when some value is not
 * finite). */
static inline qs_lane_mask qs_lane_nonfinite(const qs_lane *x, int n)
{
    qs_lane probe = qs_lane_splat(0);
    int i;
    for (i = 0; i < n; ++i)
        probe += x[i] * 0;
    return (probe - probe) != 0;
}

/* |x| (the sign bit cleared): at one lane C's fabs, which compilers make one instruction on the
 * floating-point register (through the integer bits GCC took the value to an integer register and
 * back, three instructions and two crossings on the chain); over lanes the bits' AND. */
static inline qs_lane qs_lane_abs(qs_lane x)
{
#if QS_W == 1 && defined(QS_USE_FLOAT)
    return fabsf(x);
#elif QS_W == 1
    return fabs(x);
#else
    const qs_real_bits sign = (qs_real_bits)1 << QS_REAL_SIGN_SHIFT;
    return qs_lane_from_bits(qs_lane_as_bits(x) & ~sign);
#endif
}

#endif /* QUADSMC_LANE_H */
