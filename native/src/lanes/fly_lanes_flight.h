/* fly_lanes_flight.h - what the batch kernel (fly_lanes.h) keeps of each flight outside the lane
 * vectors, and a lane of the state as the scalar core holds it; the kernel's plant
 * (fly_lanes_plant.h) and ticks (fly_lanes_ticks.h) share them. Compiled once per ISA level with
 * the kernel. */
#ifndef QUADSMC_FLY_LANES_FLIGHT_H
#define QUADSMC_FLY_LANES_FLIGHT_H

#include "../sim/sim_internal.h"
#include "metrics_lane.h"

/* What a group keeps per flight outside the lane vectors. */
typedef struct {
    const qs_scenario *sc;
    qs_run_metrics metrics;
    qs_wind_state wind;
    qs_sensor_state sensor;
    qs_setpoint sp;
    qs_held_command held;
    qs_real input[8];
    size_t wind_every, n_records;
    qs_record *records;
    qs_run_summary *summary;
    int status;
} lane_flight;

/* Lane k of the state (n reals) as the scalar core holds it. */
static void state_of_lane(const qs_lane *x, int n, int k, qs_real *out)
{
    int i;
    for (i = 0; i < n; ++i)
        out[i] = qs_lane_get(x[i], k);
}

#endif /* QUADSMC_FLY_LANES_FLIGHT_H */
