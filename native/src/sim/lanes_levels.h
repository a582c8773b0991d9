/* lanes_levels.h - which lane kernels this build compiles (sim/lanes_<level>.c) and their entry
 * points: the scalar level (one lane) everywhere; SSE2 (2 lanes), AVX2 (x86-64-v3, 4 lanes) and
 * AVX-512 (x86-64-v4, 8 lanes) on x86-64 with GCC in double, each compiled for its level by a
 * target pragma and chosen at run time from the processor (isa.c). */
#ifndef QUADSMC_LANES_LEVELS_H
#define QUADSMC_LANES_LEVELS_H

#include "quadsmc.h"

#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__) && !defined(QS_USE_FLOAT)
#define QS_LANES_X86 1
#else
#define QS_LANES_X86 0
#endif

/* In the kernels, a loop that zeroes a small array of lanes stays stores: GCC would make it a
 * memset, a `rep stos` at these sizes, whose start-up costs more than the stores and which keeps
 * the array out of registers (the rigid body's wrench, the laws' diagnostics; docs/lanes.md).
 * Bits are not concerned. Each sim/lanes_<level>.c says it before the kernel. */
#if QS_LANES_X86
#define QS_LANES_ZERO_BY_STORES _Pragma("GCC optimize(\"no-tree-loop-distribute-patterns\")")
#else
#define QS_LANES_ZERO_BY_STORES
#endif

typedef int (*qs_lanes_kernel)(const qs_scenario *const sc[], int count,
                               qs_record *const records[], size_t capacity, size_t record_every,
                               qs_run_summary *const summaries[]);

int qs_lanes_fly_scalar(const qs_scenario *const sc[], int count, qs_record *const records[],
                        size_t capacity, size_t record_every, qs_run_summary *const summaries[]);
#if QS_LANES_X86
int qs_lanes_fly_sse2(const qs_scenario *const sc[], int count, qs_record *const records[],
                      size_t capacity, size_t record_every, qs_run_summary *const summaries[]);
int qs_lanes_fly_avx2(const qs_scenario *const sc[], int count, qs_record *const records[],
                      size_t capacity, size_t record_every, qs_run_summary *const summaries[]);
int qs_lanes_fly_avx512(const qs_scenario *const sc[], int count, qs_record *const records[],
                        size_t capacity, size_t record_every, qs_run_summary *const summaries[]);
#endif

/* The kernel of a level this build has and the processor runs, else NULL (isa.c). */
qs_lanes_kernel qs_isa_kernel(int level);

/* Whether a flight can fly in the lane kernels (the paper's plant or the rigid body, a valid
 * configuration), and whether two such flights can share a group (the same controller, of the
 * same form for the paper's laws, the same plant model and rotor count, the same steps of the
 * same size) (batch.c). */
int qs_lanes_cover(const qs_scenario *sc);
int qs_lanes_group_fits(const qs_scenario *first, const qs_scenario *other);

#endif /* QUADSMC_LANES_LEVELS_H */
