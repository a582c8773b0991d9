/* batch.c - N independent runs on a pool of POSIX threads. The flights the lane kernels cover
 * (lanes_levels.h) are put in groups of up to W compatible flights and flown side by side at the
 * chosen ISA level; the rest run one by one on qs_simulate. Each flight writes only its own slice
 * of the outputs and its result does not depend on its neighbours (docs/lanes.md), so the results
 * are the same for any thread count, any level and the same as N single runs. The threads take
 * the units in turn from one queue, so that a thread which runs faster (or is not preempted)
 * takes more of them and none waits while work is left. A caller's cancel flag is read before
 * each group or run, so a batch stops within one group per thread of the flag being set. */
#include <pthread.h>
#include <stdlib.h>

#include "lanes_levels.h"
#include "sim_internal.h"

enum { BATCH_THREADS_FAILED = -1, BATCH_CANCELLED = -2, BATCH_NO_LEVEL = -3 };
enum { OPEN_GROUPS = 16 };   /* groups being filled at once (flights of different shapes mixed) */

/* A unit of work: count flights (1 .. W) whose indices are order[first .. first + count), in
 * lanes when lanes is set. */
typedef struct {
    size_t first;
    int count;
    int lanes;
} batch_unit;

/* The next unit to start, shared by the threads of a batch. */
typedef struct {
    pthread_mutex_t lock;
    size_t next;
} batch_queue;

typedef struct {
    const qs_scenario *scenarios;
    const size_t *order;
    const batch_unit *units;
    size_t n_units;
    batch_queue *queue;       /* the units not yet started */
    qs_lanes_kernel kernel;
    qs_record *records;       /* n * records_per_run, or NULL */
    size_t records_per_run;
    size_t record_every;
    qs_run_summary *summaries;
    const volatile int *cancel;   /* stop before the next unit when *cancel != 0; may be NULL */
    int cancelled;            /* set when this slice stopped before its last unit */
} batch_slice;

static void run_unit(const batch_slice *b, const batch_unit *u)
{
    const qs_scenario *sc[8];
    qs_record *rec[8];
    qs_run_summary *sum[8];
    int k;
    for (k = 0; k < u->count; ++k) {
        const size_t i = b->order[u->first + (size_t)k];
        sc[k] = &b->scenarios[i];
        rec[k] = b->records ? b->records + i * b->records_per_run : NULL;
        sum[k] = &b->summaries[i];
    }
    if (u->lanes) {
        b->kernel(sc, u->count, rec, b->records_per_run, b->record_every, sum);
        return;
    }
    qs_simulate(sc[0], rec[0], b->records_per_run, b->record_every, sum[0]);
}

/* The queue's next unit, or n_units when none is left. */
static size_t take_unit(batch_queue *q, size_t n_units)
{
    size_t u;
    pthread_mutex_lock(&q->lock);
    u = q->next < n_units ? q->next++ : n_units;
    pthread_mutex_unlock(&q->lock);
    return u;
}

static void *run_slice(void *arg)
{
    batch_slice *b = (batch_slice *)arg;
    for (;;) {
        size_t u;
        const int stop = b->cancel && *b->cancel;
        u = take_unit(b->queue, b->n_units);
        if (u == b->n_units)
            break;
        if (stop) {   /* a unit was left: the batch is not whole */
            b->cancelled = 1;
            break;
        }
        run_unit(b, &b->units[u]);
    }
    return NULL;
}

/* Whether flight i can fly in lanes with these outputs: covered, and with room for its records. */
static int flies_in_lanes(const qs_scenario *sc, const qs_record *records, size_t records_per_run,
                          size_t record_every)
{
    if (!qs_lanes_cover(sc))
        return 0;
    return !records || (record_every > 0
                        && records_per_run >= qs_record_count(&sc->sim, record_every));
}

/* The units of a batch: groups of up to `width` compatible covered flights, in the order their
 * first flight comes (up to OPEN_GROUPS shapes filled at once), and single runs. Returns the
 * number of units; *in_lanes gets the number of flights in groups. */
static size_t plan_units(const qs_scenario *scenarios, size_t n, int width,
                         const qs_record *records, size_t records_per_run, size_t record_every,
                         size_t *order, batch_unit *units, size_t *in_lanes)
{
    size_t open[OPEN_GROUPS];   /* indices into units of the groups being filled */
    size_t *members = order;    /* the units' flights are written here in unit order at the end */
    size_t n_units = 0, n_open = 0, i, lanes = 0, u, next;
    size_t *unit_of = malloc(n * sizeof *unit_of);
    if (!unit_of)
        return 0;
    for (i = 0; i < n; ++i) {
        const qs_scenario *sc = &scenarios[i];
        size_t g, found = OPEN_GROUPS;
        if (!flies_in_lanes(sc, records, records_per_run, record_every)) {
            units[n_units].count = 1;
            units[n_units].lanes = 0;
            unit_of[i] = n_units++;
            continue;
        }
        ++lanes;
        for (g = 0; g < n_open; ++g)
            if (qs_lanes_group_fits(&scenarios[units[open[g]].first], sc)) {
                found = g;
                break;
            }
        if (found == OPEN_GROUPS) {
            if (n_open == OPEN_GROUPS) {   /* the oldest open group is closed */
                for (g = 1; g < n_open; ++g)
                    open[g - 1] = open[g];
                --n_open;
            }
            units[n_units].first = i;   /* a flight index while planning */
            units[n_units].count = 0;
            units[n_units].lanes = 1;
            open[n_open] = n_units++;
            found = n_open++;
        }
        unit_of[i] = open[found];
        if (++units[open[found]].count == width) {
            for (g = found + 1; g < n_open; ++g)
                open[g - 1] = open[g];
            --n_open;
        }
    }
    /* each unit's flights contiguous in `order`, in their batch order */
    next = 0;
    for (u = 0; u < n_units; ++u) {
        const int count = units[u].count;
        units[u].count = 0;
        units[u].first = next;
        next += (size_t)count;
    }
    for (i = 0; i < n; ++i) {
        batch_unit *unit = &units[unit_of[i]];
        members[unit->first + (size_t)unit->count++] = i;
    }
    free(unit_of);
    *in_lanes = lanes;
    return n_units;
}

/* Runs scenarios[0..n) on `threads` threads (<= 1: in the calling thread), the flights the lanes
 * cover at ISA level `level` (QS_ISA_BEST: the best this processor has). records, when not NULL,
 * holds records_per_run records for each run, every record_every-th plant step (see
 * qs_record_count). cancel, when not NULL, is read (a volatile access) before each group or run;
 * once the caller sets it non-zero no further one starts. *in_lanes (when not NULL) gets the
 * number of flights flown in lanes. Returns -3 when the level is not available here, -2 when the
 * flag stopped the batch before every run was done (the summaries of the runs not done are left
 * as they were), -1 when threads or memory could not be had, else the number of runs whose
 * status is not QS_OK and not a domain exit (a configuration or capacity error). */
int qs_batch_run_isa(const qs_scenario *scenarios, size_t n, int threads, int level,
                     qs_record *records, size_t records_per_run, size_t record_every,
                     qs_run_summary *summaries, const volatile int *cancel, size_t *in_lanes)
{
    enum { MAX_THREADS = 256 };
    pthread_t handles[MAX_THREADS];
    batch_slice slices[MAX_THREADS];
    batch_queue queue;
    const int chosen = level == QS_ISA_BEST ? qs_isa_best() : level;
    const qs_lanes_kernel kernel = qs_isa_kernel(chosen);
    size_t t, count, started = 0, n_units, lanes = 0;
    size_t *order;
    batch_unit *units;
    int errors = 0, cancelled = 0;

    if (in_lanes)
        *in_lanes = 0;
    if (!kernel)
        return BATCH_NO_LEVEL;
    if (n == 0)
        return 0;
    order = malloc(n * sizeof *order);
    units = malloc(n * sizeof *units);
    n_units = order && units ? plan_units(scenarios, n, qs_isa_lane_width(chosen), records,
                                          records_per_run, record_every, order, units, &lanes)
                             : 0;
    if (n_units == 0) {
        free(order);
        free(units);
        return BATCH_THREADS_FAILED;
    }
    count = threads < 1 ? 1 : (size_t)threads;
    if (count > MAX_THREADS)
        count = MAX_THREADS;
    if (count > n_units)
        count = n_units;
    queue.next = 0;
    if (pthread_mutex_init(&queue.lock, NULL) != 0) {
        free(order);
        free(units);
        return BATCH_THREADS_FAILED;
    }
    for (t = 0; t < count; ++t) {
        slices[t].scenarios = scenarios;
        slices[t].order = order;
        slices[t].units = units;
        slices[t].n_units = n_units;
        slices[t].queue = &queue;
        slices[t].kernel = kernel;
        slices[t].records = records;
        slices[t].records_per_run = records_per_run;
        slices[t].record_every = record_every;
        slices[t].summaries = summaries;
        slices[t].cancel = cancel;
        slices[t].cancelled = 0;
    }
    if (count == 1) {
        run_slice(&slices[0]);
    } else {
        for (t = 0; t < count; ++t) {
            if (pthread_create(&handles[t], NULL, run_slice, &slices[t]) != 0)
                break;
            ++started;
        }
        for (t = 0; t < started; ++t)
            pthread_join(handles[t], NULL);
    }
    pthread_mutex_destroy(&queue.lock);
    free(order);
    free(units);
    if (count > 1 && started < count)
        return BATCH_THREADS_FAILED;
    for (t = 0; t < count; ++t)
        cancelled |= slices[t].cancelled;
    if (cancelled)
        return BATCH_CANCELLED;
    if (in_lanes)
        *in_lanes = lanes;
    for (t = 0; t < n; ++t)
        errors += summaries[t].status >= QS_ERROR_CAPACITY;
    return errors;
}

int qs_batch_run(const qs_scenario *scenarios, size_t n, int threads, qs_record *records,
                 size_t records_per_run, size_t record_every, qs_run_summary *summaries,
                 const volatile int *cancel)
{
    return qs_batch_run_isa(scenarios, n, threads, QS_ISA_BEST, records, records_per_run,
                            record_every, summaries, cancel, NULL);
}
