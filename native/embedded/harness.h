/* harness.h - what the emulated check (harness.c) runs, filled by the generated cases.c
 * (check.py): replays of host flights' controller inputs, one per controller case, and closed
 * loops flown on the target. File formats: docs/embedded.md, "The emulated check". */
#ifndef QS_HARNESS_H
#define QS_HARNESS_H

#include "quadsmc.h"

enum {
    HARNESS_INPUT_WORDS = 48,    /* per tick: t_whole, t_fraction, dt, measurement (27),
                                    setpoint (18) */
    HARNESS_OUTPUT_WORDS = 36,   /* per tick: see write_tick in harness.c */
    HARNESS_MAGIC = 0x51534d31   /* "QSM1" */
};

typedef struct {
    const char *name;
    const qs_controller_params *params;
    uint32_t rate_hz;   /* the replayed flight's control rate (the tick's time: flight_task_time) */
    uint32_t first_tick;/* the firmware example's tick counter at the first replayed tick */
    int mixed;          /* 1: the command also goes through the mixer (a rigid-body flight) */
    const char *input;  /* host file of the replayed ticks */
    const char *output; /* host file of the target's answers */
} harness_replay;

typedef struct {
    const char *name;
    const qs_scenario *scenario;
    unsigned record_every;
    const char *output;
} harness_loop;

extern const harness_replay HARNESS_REPLAYS[];
extern const int HARNESS_N_REPLAYS;
extern const harness_loop HARNESS_LOOPS[];
extern const int HARNESS_N_LOOPS;

#endif /* QS_HARNESS_H */
