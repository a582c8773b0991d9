/* pid.c - the PX4 multicopter cascade (quadsmc_flight.h; docs/controllers.md, section "pid"),
 * after PX4's PositionControl (src/modules/mc_pos_control/PositionControl), written in this
 * project's frames (world z up, body z up) and SI units (PX4's normalised thrust is m a here):
 *
 *   position P:      v_sp = v_d + K_pos (p_d - p)
 *   velocity PID:    a_sp = a_d + K_vp e_v + i_v - K_vd LPF(d/dt (v - v_d)),  e_v = v_sp - v
 *   thrust vector:   b = normalise(a_x, a_y, g [+ a_z when not decoupled]), tilted back to at
 *                    most tilt_max from e_z;  T = max(m (g + a_z) / b_z, T_min);  F = T b
 *   vertical priority (thrust limited to T_max): F_z <= sqrt(T_max^2 - min(|F_xy|, margin)^2),
 *                    then |F_xy| <= sqrt(T_max^2 - F_z^2) (the horizontal is cut, not F_z)
 *   anti-windup:     vertical, conditional integration: e_v,z is not integrated while F_z is
 *                    at T_min and e_v,z <= 0, or at T_max and e_v,z >= 0; horizontal, PX4's
 *                    tracking anti-windup (Rundqwist 1990): the integrated error is
 *                    e_v,xy - (2 / K_vp) (a_sp,xy - F_xy / m), which bleeds the integrator
 *                    while the tilt or thrust limit cuts the acceleration; |i_v| bounded per axis
 *   integration:     i_v += K_vi e dt (forward Euler, after the output, as PX4)
 * The thrust command is |F| (PX4's thrust_body), the attitude setpoint is built from F / |F| and
 * the reference's yaw, and the attitude and rate loops follow in pid_attitude.c.
 *
 * The D term differentiates v - v_d, the measured velocity less the reference's, where PX4
 * differentiates the measured velocity alone: the same for set-points, and on a path it does not
 * oppose the acceleration feed-forward. T_min and T_max: thrust_min m g and thrust_max times the
 * rotors' full thrust n k_eta w_max^2 (and at least n k_eta w_min^2); without rotors (the
 * paper's plant, whose thrust has no bound) only T_min applies.
 * Written once over the lane type (lanes/pid_lane.h) and run here at one lane. */
#include "flight_internal.h"
#include "../lanes/pid_lane.h"

void qs_pid_reset(qs_pid_memory *memory)
{
    int i;
    for (i = 0; i < 3; ++i) {
        memory->velocity_integral[i] = memory->velocity_error[i] = 0;
        memory->velocity_error_rate[i] = 0;
        memory->rate_integral[i] = memory->rate[i] = memory->angular_acceleration[i] = 0;
    }
}

/* lanes/pid_lane.h at one lane */
void qs_pid_update(const qs_pid_params *p, const qs_vehicle_model *model, const qs_mixer *mixer,
                   qs_pid_memory *memory, int first, qs_real dt, const qs_measurement *m,
                   const qs_setpoint *sp, qs_command *out, qs_real diag[12])
{
    qs_lane_pid_update(p, model, mixer, memory, first, dt, m, sp, out, diag);
}
