/* batch.c - N independent runs on a pool of POSIX threads. Each run is qs_simulate on its own
 * scenario (own parameters and seed) writing its own slice of the outputs, so the results are the
 * same for any thread count and the same as N single runs. A caller's cancel flag is read before
 * each run, so a batch stops within one run per thread of the flag being set. */
#include <pthread.h>

#include "sim_internal.h"

enum { BATCH_THREADS_FAILED = -1, BATCH_CANCELLED = -2 };

typedef struct {
    const qs_scenario *scenarios;
    size_t n;
    size_t stride;            /* run i is done by the thread with index i % stride */
    size_t first;
    qs_record *records;       /* n * records_per_run, or NULL */
    size_t records_per_run;
    size_t record_every;
    qs_run_summary *summaries;
    const volatile int *cancel;   /* stop before the next run when *cancel != 0; may be NULL */
    int cancelled;            /* set when this slice stopped before its last run */
} batch_slice;

static void *run_slice(void *arg)
{
    batch_slice *b = (batch_slice *)arg;
    size_t i;
    for (i = b->first; i < b->n; i += b->stride) {
        qs_record *rec = b->records ? b->records + i * b->records_per_run : NULL;
        if (b->cancel && *b->cancel) {
            b->cancelled = 1;
            break;
        }
        qs_simulate(&b->scenarios[i], rec, b->records_per_run, b->record_every, &b->summaries[i]);
    }
    return NULL;
}

/* Runs scenarios[0..n) on `threads` threads (<= 1: in the calling thread). records, when not
 * NULL, holds records_per_run records for each run, every record_every-th plant step (see
 * qs_record_count). cancel, when not NULL, is read (a volatile access) before each run; once the
 * caller sets it non-zero no further run starts. Returns -2 when the flag stopped the batch
 * before every run was done (the summaries of the runs not done are left as they were), -1 when
 * threads could not be started, else the number of runs whose status is not QS_OK and not a
 * domain exit (a configuration or capacity error). */
int qs_batch_run(const qs_scenario *scenarios, size_t n, int threads, qs_record *records,
                 size_t records_per_run, size_t record_every, qs_run_summary *summaries,
                 const volatile int *cancel)
{
    enum { MAX_THREADS = 256 };
    pthread_t handles[MAX_THREADS];
    batch_slice slices[MAX_THREADS];
    size_t t, count, started = 0;
    int errors = 0, cancelled = 0;

    count = threads < 1 ? 1 : (size_t)threads;
    if (count > MAX_THREADS)
        count = MAX_THREADS;
    if (count > n)
        count = n ? n : 1;
    for (t = 0; t < count; ++t) {
        slices[t].scenarios = scenarios;
        slices[t].n = n;
        slices[t].stride = count;
        slices[t].first = t;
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
        if (started < count)
            return BATCH_THREADS_FAILED;
    }
    for (t = 0; t < count; ++t)
        cancelled |= slices[t].cancelled;
    if (cancelled)
        return BATCH_CANCELLED;
    for (t = 0; t < n; ++t)
        errors += summaries[t].status >= QS_ERROR_CAPACITY;
    return errors;
}
