/* harness.c - the emulated check on QEMU's mps2-an386 (Cortex-M4F), run by check.py:
 *
 *  1. calibration: SysTick ticks of a loop of known length, so that check.py can turn ticks into
 *     instructions (measure.c);
 *  2. replays: for each case of cases.c, the controller inputs of a host double-precision flight
 *     (read from a host file by semihosting) go through qs_controller_update_split and, on a
 *     rigid body, qs_command_to_rotor_speeds, each timed and its stack depth measured; the same
 *     tick goes through the firmware example's flight_task_step (examples/firmware), whose
 *     command and rotor speeds must be the same bits; the answers go back to a host file;
 *  3. closed loops: qs_simulate flown on the target in float, its records written back (not in a
 *     trace run, whose instruction trace gives check.py the instruction mix for its cycle estimate).
 *
 * Output words per replayed tick (HARNESS_OUTPUT_WORDS, little-endian 32-bit):
 *   0 status, 1 command kind, 2 saturated (ints); 3 thrust, 4-6 torque, 7-18 diag, 19-21 moment,
 *   22-29 rotor speeds (floats); 30 update ticks, 31 mixer ticks, 32 task ticks, 33 update stack
 *   bytes, 34 mixer stack bytes (unsigned); 35 1 when the firmware example agreed bit for bit.
 * Console lines (parsed by check.py): "calibration LOOP_INSTRUCTIONS TICKS EMPTY_TICKS",
 * "replay NAME TICKS", "loop NAME STATUS RECORDS STACK_BYTES", "done". */
#include <string.h>

#include "harness.h"
#include "measure.h"
#include "semihost.h"
#include "flight_task.h"

enum {
    MAX_TICKS = 6001,       /* 5 s at 1 kHz */
    MAX_RECORDS = 4001,     /* 3 s recorded every 10 steps of 1 ms */
    UPDATE_WINDOW = 4096,   /* bytes of stack painted below a replayed call */
    LOOP_WINDOW = 32768     /* and below a closed loop */
};

#define NOINIT __attribute__((section(".noinit")))
static NOINIT uint32_t input_words[MAX_TICKS * HARNESS_INPUT_WORDS];
static NOINIT uint32_t output_words[MAX_TICKS * HARNESS_OUTPUT_WORDS];
static NOINIT qs_record records[MAX_RECORDS];

static void put_text(const char *s)
{
    sh_write0(s);
}

static void put_unsigned(uint32_t v)
{
    char buffer[12];
    int i = 11;
    buffer[i] = 0;
    do {
        buffer[--i] = (char)('0' + v % 10);
        v /= 10;
    } while (v);
    sh_write0(buffer + i);
}

static float word_float(uint32_t w)
{
    float f;
    memcpy(&f, &w, sizeof f);
    return f;
}

static uint32_t float_word(float f)
{
    uint32_t w;
    memcpy(&w, &f, sizeof w);
    return w;
}

static int read_file(const char *path, uint32_t *words, size_t capacity, size_t *n_words)
{
    const int h = sh_open(path, 0);
    long length;
    if (h < 0)
        return -1;
    length = sh_file_length(h);
    if (length < 0 || (size_t)length > capacity * 4 || length % 4 != 0) {
        sh_close(h);
        return -1;
    }
    *n_words = sh_read(h, words, (size_t)length) / 4;
    sh_close(h);
    return *n_words * 4 == (size_t)length ? 0 : -1;
}

static int write_file(const char *path, const void *data, size_t n_bytes)
{
    const int h = sh_open(path, 1);
    size_t written;
    if (h < 0)
        return -1;
    written = sh_write(h, data, n_bytes);
    sh_close(h);
    return written == n_bytes ? 0 : -1;
}

/* A loop of 2 n + 3 instructions between the two SysTick reads (subs/bne per turn). */
__attribute__((noinline)) static uint32_t timed_loop(uint32_t n)
{
    uint32_t start = measure_ticks();
    __asm__ volatile("1: subs %0, %0, #1\n\tbne 1b" : "+r"(n) : : "cc");
    return measure_ticks_since(start);
}

__attribute__((noinline)) static uint32_t timed_nothing(void)
{
    const uint32_t start = measure_ticks();
    return measure_ticks_since(start);
}

static void unpack_tick(const uint32_t *w, qs_real time[3], qs_measurement *m, qs_setpoint *sp)
{
    int i, k = 0;
    for (i = 0; i < 3; ++i) time[i] = word_float(w[k++]);
    for (i = 0; i < 3; ++i) m->position[i] = word_float(w[k++]);
    for (i = 0; i < 3; ++i) m->velocity[i] = word_float(w[k++]);
    for (i = 0; i < 3; ++i) m->euler[i] = word_float(w[k++]);
    for (i = 0; i < 3; ++i) m->euler_rate[i] = word_float(w[k++]);
    for (i = 0; i < 9; ++i) m->rotation[i] = word_float(w[k++]);
    for (i = 0; i < 3; ++i) m->body_rate[i] = word_float(w[k++]);
    for (i = 0; i < 3; ++i) m->specific_force[i] = word_float(w[k++]);
    for (i = 0; i < 3; ++i) sp->position[i] = word_float(w[k++]);
    for (i = 0; i < 3; ++i) sp->velocity[i] = word_float(w[k++]);
    for (i = 0; i < 3; ++i) sp->acceleration[i] = word_float(w[k++]);
    for (i = 0; i < 3; ++i) sp->jerk[i] = word_float(w[k++]);
    for (i = 0; i < 3; ++i) sp->snap[i] = word_float(w[k++]);
    sp->yaw = word_float(w[k++]);
    sp->yaw_rate = word_float(w[k++]);
    sp->yaw_acceleration = word_float(w[k++]);
}

/* Whether the firmware example's command and rotor speeds are the direct calls' bits. */
static int same_bits(const qs_command *a, const qs_command *b, const qs_real *speed_a,
                     const qs_real *speed_b, int status_a, int status_b)
{
    return status_a == status_b && a->kind == b->kind
           && memcmp(&a->thrust, &b->thrust, sizeof a->thrust) == 0
           && memcmp(a->torque, b->torque, sizeof a->torque) == 0
           && memcmp(speed_a, speed_b, 8 * sizeof *speed_a) == 0;
}

/* A trace run (check.py's cycle estimate, under QEMU's instruction trace) finds a file
 * "trace-run" beside the inputs: the replays call only the controller and the mixer (no stack
 * painting, no firmware example), and the closed loops are skipped. */
static int trace_run(void)
{
    const int h = sh_open("trace-run", 0);
    if (h < 0)
        return 0;
    sh_close(h);
    return 1;
}

static int replay(const harness_replay *c, int trace)
{
    size_t n_words, n, i;
    qs_controller_memory memory;
    flight_task task;
    int j;
    if (read_file(c->input, input_words, sizeof input_words / 4, &n_words) != 0
        || n_words < 3 || input_words[0] != HARNESS_MAGIC
        || (n_words - 3) % HARNESS_INPUT_WORDS != 0) {
        put_text("harness: cannot read ");
        put_text(c->input);
        put_text("\n");
        return -1;
    }
    n = input_words[1];
    if (n != (n_words - 3) / HARNESS_INPUT_WORDS || n > MAX_TICKS || input_words[2] != c->rate_hz)
        return -1;
    qs_controller_reset(&memory);
    qs_controller_prepare(c->params, &memory, word_float(input_words[3 + 2]));   /* dt */
    flight_task_init(&task, c->params, c->rate_hz, c->mixed);
    for (i = 0; i < n; ++i) {
        const uint32_t *in = input_words + 3 + i * HARNESS_INPUT_WORDS;
        uint32_t *out = output_words + i * HARNESS_OUTPUT_WORDS;
        qs_real time[3], diag[12], moment[3] = {0, 0, 0}, speed[8], task_speed[8];
        qs_measurement m;
        qs_setpoint sp;
        qs_command command, task_command;
        uint32_t start, sp_now, update_ticks, mixer_ticks = 0, task_ticks, update_stack;
        uint32_t mixer_stack = 0;
        int status, task_status, saturated = 0;
        unpack_tick(in, time, &m, &sp);
        for (j = 0; j < 8; ++j)
            speed[j] = 0;

        if (!trace)
            measure_paint_stack(UPDATE_WINDOW);
        sp_now = measure_stack_pointer();
        start = measure_ticks();
        status = qs_controller_update_split(c->params, &memory, time[0], time[1], time[2], &m,
                                            &sp, &command, diag);
        update_ticks = measure_ticks_since(start);
        update_stack = measure_painted_depth(sp_now, UPDATE_WINDOW);
        if (status == QS_OK && c->mixed) {
            if (!trace)
                measure_paint_stack(UPDATE_WINDOW);
            sp_now = measure_stack_pointer();
            start = measure_ticks();
            saturated = qs_command_to_rotor_speeds(c->params, &m, &command, moment, speed);
            mixer_ticks = measure_ticks_since(start);
            mixer_stack = measure_painted_depth(sp_now, UPDATE_WINDOW);
        }
        start = measure_ticks();
        task_status = trace ? status
                            : flight_task_step(&task, c->first_tick + (uint32_t)i, &m, &sp,
                                               &task_command, task_speed);
        task_ticks = measure_ticks_since(start);
        if (trace) {
            task_command = command;
            memcpy(task_speed, speed, sizeof speed);
        }

        out[0] = (uint32_t)status;
        out[1] = (uint32_t)command.kind;
        out[2] = (uint32_t)saturated;
        out[3] = float_word(command.thrust);
        for (j = 0; j < 3; ++j) out[4 + j] = float_word(command.torque[j]);
        for (j = 0; j < 12; ++j) out[7 + j] = float_word(diag[j]);
        for (j = 0; j < 3; ++j) out[19 + j] = float_word(moment[j]);
        for (j = 0; j < 8; ++j) out[22 + j] = float_word(speed[j]);
        out[30] = update_ticks;
        out[31] = mixer_ticks;
        out[32] = task_ticks;
        out[33] = update_stack;
        out[34] = mixer_stack;
        out[35] = (uint32_t)same_bits(&command, &task_command, speed, task_speed, status,
                                      task_status);
    }
    if (write_file(c->output, output_words, n * HARNESS_OUTPUT_WORDS * 4) != 0)
        return -1;
    put_text("replay ");
    put_text(c->name);
    put_text(" ");
    put_unsigned((uint32_t)n);
    put_text("\n");
    return 0;
}

static int closed_loop(const harness_loop *c)
{
    qs_run_summary summary;
    uint32_t sp_now, depth;
    const size_t needed = qs_record_count(&c->scenario->sim, c->record_every);
    if (needed == 0 || needed > MAX_RECORDS)
        return -1;
    measure_paint_stack(LOOP_WINDOW);
    sp_now = measure_stack_pointer();
    qs_simulate(c->scenario, records, MAX_RECORDS, c->record_every, &summary);
    depth = measure_painted_depth(sp_now, LOOP_WINDOW);
    if (write_file(c->output, records, summary.n_records * sizeof records[0]) != 0)
        return -1;
    put_text("loop ");
    put_text(c->name);
    put_text(" ");
    put_unsigned((uint32_t)summary.status);
    put_text(" ");
    put_unsigned((uint32_t)summary.n_records);
    put_text(" ");
    put_unsigned(depth);
    put_text("\n");
    return 0;
}

int main(void)
{
    const int trace = trace_run();
    int i;
    if (!trace)   /* a running SysTick would cut the trace's blocks at its deadlines */
        measure_init();
    put_text("calibration 20003 ");
    put_unsigned(timed_loop(10000));
    put_text(" ");
    put_unsigned(timed_nothing());
    put_text("\n");
    for (i = 0; i < HARNESS_N_REPLAYS; ++i)
        if (replay(&HARNESS_REPLAYS[i], trace) != 0) {
            put_text("harness: replay failed\n");
            return 1;
        }
    for (i = 0; i < HARNESS_N_LOOPS && !trace; ++i)
        if (closed_loop(&HARNESS_LOOPS[i]) != 0) {
            put_text("harness: closed loop failed\n");
            return 1;
        }
    put_text("done\n");
    return 0;
}
