/* rng.c - Philox4x32-10 counter-based random numbers (Salmon et al., SC'11, "Parallel random
 * numbers: as easy as 1, 2, 3"), uniform and normal variates.
 *
 * Key = the 64-bit seed; counter = (64-bit block index, stream id, 0). Different streams of one
 * seed use disjoint counters, so they are independent sequences by the design of Philox. */
#include <math.h>

#include "quadsmc_wind.h"

static const uint32_t PHILOX_M0 = 0xD2511F53u;   /* Random123 PHILOX_M4x32_0 */
static const uint32_t PHILOX_M1 = 0xCD9E8D57u;   /* Random123 PHILOX_M4x32_1 */
static const uint32_t PHILOX_W0 = 0x9E3779B9u;   /* golden ratio, key bump of word 0 */
static const uint32_t PHILOX_W1 = 0xBB67AE85u;   /* sqrt(3) - 1, key bump of word 1 */
static const double TWO_PI = 6.283185307179586476925286766559;
static const double TWO_POW_M52 = 1.0 / 4503599627370496.0;

/* Philox4x32 round: two 32x32->64 multiplies, then the Feistel-like mix with the key. */
static void philox_round(uint32_t ctr[4], const uint32_t key[2])
{
    const uint64_t prod0 = (uint64_t)PHILOX_M0 * (uint64_t)ctr[0];
    const uint64_t prod1 = (uint64_t)PHILOX_M1 * (uint64_t)ctr[2];
    const uint32_t hi0 = (uint32_t)(prod0 >> 32), lo0 = (uint32_t)prod0;
    const uint32_t hi1 = (uint32_t)(prod1 >> 32), lo1 = (uint32_t)prod1;
    const uint32_t c1 = ctr[1], c3 = ctr[3];
    ctr[0] = hi1 ^ c1 ^ key[0];
    ctr[1] = lo1;
    ctr[2] = hi0 ^ c3 ^ key[1];
    ctr[3] = lo0;
}

/* Philox4x32-10: ten rounds, the key bumped by the Weyl constants between rounds. */
void qs_philox4x32_10(const uint32_t counter[4], const uint32_t key[2], uint32_t out[4])
{
    uint32_t ctr[4], k[2];
    int round;
    ctr[0] = counter[0];
    ctr[1] = counter[1];
    ctr[2] = counter[2];
    ctr[3] = counter[3];
    k[0] = key[0];
    k[1] = key[1];
    for (round = 0; round < 10; ++round) {
        if (round > 0) {
            k[0] += PHILOX_W0;
            k[1] += PHILOX_W1;
        }
        philox_round(ctr, k);
    }
    out[0] = ctr[0];
    out[1] = ctr[1];
    out[2] = ctr[2];
    out[3] = ctr[3];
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
    return ((double)k + 0.5) * TWO_POW_M52;
}

/* Uniform on (0, 1) from the next two words. */
double qs_rng_uniform(qs_rng *rng)
{
    const uint32_t hi = qs_rng_next_u32(rng);
    const uint32_t lo = qs_rng_next_u32(rng);
    return qs_rng_uniform_from_bits(hi, lo);
}

/* Box-Muller: r = sqrt(-2 ln u1), (r cos 2 pi u2, r sin 2 pi u2); |z| <= 8.57 since u1 >= 2^-53. */
double qs_rng_normal(qs_rng *rng)
{
    double u1, u2, r;
    if (rng->has_spare) {
        rng->has_spare = 0;
        return rng->spare_normal;
    }
    u1 = qs_rng_uniform(rng);
    u2 = qs_rng_uniform(rng);
    r = sqrt(-2.0 * log(u1));
    rng->spare_normal = r * sin(TWO_PI * u2);
    rng->has_spare = 1;
    return r * cos(TWO_PI * u2);
}
