/* rng.c - Philox4x32-10 counter-based random numbers (Salmon et al., SC'11, "Parallel random
 * numbers: as easy as 1, 2, 3"), uniform and normal variates.
 *
 * Key = the 64-bit seed; counter = (64-bit block index, stream id, 0). Different streams of one
 * seed use disjoint counters, so they are independent sequences by the design of Philox. */
#include <math.h>

#include "quadsmc_wind.h"
#include "sim_internal.h"
#include "../lanes/normal_lane.h"
#include "../lanes/philox_lane.h"

/* Philox4x32-10: lanes/philox_lane.h at one lane (the batch kernel's lanes run the same rounds). */
void qs_philox4x32_10(const uint32_t counter[4], const uint32_t key[2], uint32_t out[4])
{
    qs_lane_u64 ctr[4], k[2];
    int i;
    for (i = 0; i < 4; ++i)
        ctr[i] = counter[i];
    k[0] = key[0];
    k[1] = key[1];
    qs_lane_philox4x32_10(ctr, k);
    for (i = 0; i < 4; ++i)
        out[i] = (uint32_t)ctr[i];
}

/* Key = seed, counter = (block 0, stream, 0); nothing buffered. */
void qs_rng_init(qs_rng *rng, uint64_t seed, uint32_t stream)
{
    rng->key[0] = (uint32_t)(seed & 0xFFFFFFFFu);
    rng->key[1] = (uint32_t)(seed >> 32);
    rng->counter[0] = 0u;
    rng->counter[1] = 0u;
    rng->counter[2] = stream;
    rng->counter[3] = 0u;
    rng->buffer[0] = rng->buffer[1] = rng->buffer[2] = rng->buffer[3] = 0u;
    rng->buffered = 0;
    rng->has_spare = 0;
    rng->spare_normal = 0.0;
}

/* Next word of the current block; a new block (and a 64-bit counter increment) every 4 words. */
uint32_t qs_rng_next_u32(qs_rng *rng)
{
    if (rng->buffered <= 0) {
        qs_philox4x32_10(rng->counter, rng->key, rng->buffer);
        rng->counter[0] += 1u;
        if (rng->counter[0] == 0u)
            rng->counter[1] += 1u;
        rng->buffered = 4;
    }
    rng->buffered -= 1;
    return rng->buffer[3 - rng->buffered];
}

/* (k + 1/2) 2^-52 with k the top 52 of 64 bits: exact, in [2^-53, 1 - 2^-53]. */
double qs_rng_uniform_from_bits(uint32_t hi, uint32_t lo)
{
    const uint64_t k = ((uint64_t)hi << 20) | (uint64_t)(lo >> 12);
    return ((double)k + 0.5) * QS_RNG_TWO_POW_M52;
}

/* Uniform on (0, 1) from the next two words. */
double qs_rng_uniform(qs_rng *rng)
{
    const uint32_t hi = qs_rng_next_u32(rng);
    const uint32_t lo = qs_rng_next_u32(rng);
    return qs_rng_uniform_from_bits(hi, lo);
}

/* Box-Muller on the uniforms of words (w0, w1) and (w2, w3): r = sqrt(-2 ln u1), first
 * r cos 2 pi u2, second r sin 2 pi u2; |z| <= 8.57 since u1 >= 2^-53. The one evaluation of the
 * pair for qs_rng_normal (and the kernel's lanes in float). In double it is lanes/normal_lane.h
 * at one lane, as the kernel's turbulence is at W lanes (the core's own log, sine and cosine:
 * the same bits whatever the host's libm); the float build (whose simulations fly no
 * turbulence) keeps libm's in double. */
void qs_rng_normal_pair(uint32_t w0, uint32_t w1, uint32_t w2, uint32_t w3, double *first,
                        double *second)
{
#ifdef QS_USE_FLOAT
    const double u1 = qs_rng_uniform_from_bits(w0, w1);
    const double u2 = qs_rng_uniform_from_bits(w2, w3);
    const double r = sqrt(-2.0 * log(u1));
    *second = r * sin(QS_RNG_TWO_PI * u2);
    *first = r * cos(QS_RNG_TWO_PI * u2);
#else
    const qs_lane_u64 w[4] = {w0, w1, w2, w3};
    qs_lane_normal_pair(w, first, second);
#endif
}

double qs_rng_normal(qs_rng *rng)
{
    uint32_t w[4];
    double first;
    int i;
    if (rng->has_spare) {
        rng->has_spare = 0;
        return rng->spare_normal;
    }
    for (i = 0; i < 4; ++i)
        w[i] = qs_rng_next_u32(rng);
    qs_rng_normal_pair(w[0], w[1], w[2], w[3], &first, &rng->spare_normal);
    rng->has_spare = 1;
    return first;
}
