/* philox_lane.h - Philox4x32-10 (Salmon et al., SC'11) over lanes: QS_W blocks at once, one per
 * lane, each with its own counter and key. Integer arithmetic only, so a lane's block is the same
 * bits as the one-lane function's; sim/rng.c's qs_philox4x32_10 is this at QS_W = 1, and the
 * batch kernel draws the next block of a group's turbulence streams with it (dryden_lane.h's
 * turbulence_pairs).
 *
 * A lane holds each 32-bit word in a 64-bit integer (qs_lane_u64): the round's 32 x 32 -> 64-bit
 * products are then one unsigned multiply of the low halves per lane (pmuludq; GCC 12 does not
 * find it in the C form). */
#ifndef QUADSMC_PHILOX_LANE_H
#define QUADSMC_PHILOX_LANE_H

#include <stdint.h>

#include "lane.h"

#define QS_PHILOX_M0 0xD2511F53u   /* Random123 PHILOX_M4x32_0 */
#define QS_PHILOX_M1 0xCD9E8D57u   /* Random123 PHILOX_M4x32_1 */
#define QS_PHILOX_W0 0x9E3779B9u   /* golden ratio, key bump of word 0 */
#define QS_PHILOX_W1 0xBB67AE85u   /* sqrt(3) - 1, key bump of word 1 */

#if QS_W == 1
typedef uint64_t qs_lane_u64;
#define QS_LANE_U64_SET(v, lane, value) ((void)(lane), (v) = (value))
#define QS_LANE_U64_GET(v, lane) ((void)(lane), (v))
#else
typedef uint64_t qs_lane_u64 __attribute__((vector_size(QS_W * sizeof(uint64_t))));
#define QS_LANE_U64_SET(v, lane, value) ((v)[lane] = (value))
#define QS_LANE_U64_GET(v, lane) ((v)[lane])
#endif

/* a's low 32 bits times m, the full 64-bit product, lane by lane */
#if QS_W == 8 && defined(__AVX512F__)
#include <immintrin.h>
static inline qs_lane_u64 qs_lane_mul_lo32(qs_lane_u64 a, uint32_t m)
{
    return (qs_lane_u64)_mm512_mul_epu32((__m512i)a, _mm512_set1_epi64((long long)m));
}
#elif QS_W == 4 && defined(__AVX2__)
#include <immintrin.h>
static inline qs_lane_u64 qs_lane_mul_lo32(qs_lane_u64 a, uint32_t m)
{
    return (qs_lane_u64)_mm256_mul_epu32((__m256i)a, _mm256_set1_epi64x((long long)m));
}
#elif QS_W == 2 && defined(__SSE2__)
#include <emmintrin.h>
static inline qs_lane_u64 qs_lane_mul_lo32(qs_lane_u64 a, uint32_t m)
{
    return (qs_lane_u64)_mm_mul_epu32((__m128i)a, _mm_set1_epi64x((long long)m));
}
#else
static inline qs_lane_u64 qs_lane_mul_lo32(qs_lane_u64 a, uint32_t m)
{
    return (a & 0xFFFFFFFFu) * (uint64_t)m;
}
#endif

/* Ten rounds on ctr (each word < 2^32 in its lane), the key bumped by the Weyl constants between
 * rounds: ctr <- Philox4x32-10(ctr, key), lane by lane. */
static inline void qs_lane_philox4x32_10(qs_lane_u64 ctr[4], const qs_lane_u64 key[2])
{
    const uint64_t low = 0xFFFFFFFFu;
    qs_lane_u64 k0 = key[0], k1 = key[1], c0 = ctr[0], c1 = ctr[1], c2 = ctr[2], c3 = ctr[3];
    int round;
    for (round = 0; round < 10; ++round) {
        const qs_lane_u64 prod0 = qs_lane_mul_lo32(c0, QS_PHILOX_M0);
        const qs_lane_u64 prod1 = qs_lane_mul_lo32(c2, QS_PHILOX_M1);
        if (round > 0) {
            k0 = (k0 + QS_PHILOX_W0) & low;
            k1 = (k1 + QS_PHILOX_W1) & low;
        }
        c0 = (prod1 >> 32) ^ c1 ^ k0;
        c2 = (prod0 >> 32) ^ c3 ^ k1;
        c1 = prod1 & low;
        c3 = prod0 & low;
    }
    ctr[0] = c0;
    ctr[1] = c1;
    ctr[2] = c2;
    ctr[3] = c3;
}

#endif /* QUADSMC_PHILOX_LANE_H */
