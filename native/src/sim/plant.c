/* plant.c - the plant interface of the simulation loop: one state array and one input array for
 * either plant, the paper's model of eq. (1) (paper_plant.c) or the rigid-body multirotor
 * (rigid_body.c), so that the loop, RK4, recording and metrics do not care which one flies. */
#include "sim_internal.h"
#include "../lanes/paper_plant_lane.h"
#include "../lanes/rigid_body_lane.h"

static int is_rigid(const qs_scenario *sc)
{
    return sc->plant_model == QS_PLANT_RIGID_BODY;
}

/* The configuration the loop can fly: a known plant, and on the rigid body a rotor layout the
 * controller's mixer shares. */
int qs_plant_valid(const qs_scenario *sc)
{
    const int n = sc->vehicle.rotors.n_rotors;
    if (sc->plant_model == QS_PLANT_PAPER)
        return 1;
    return is_rigid(sc) && n >= 4 && n <= QS_MAX_ROTORS && sc->controller.mixer.n_rotors == n;
}

/* The initial state from the paper-convention state0 (and, on the rigid body, rotor_speed0):
 * q from R(eta), w = W(eta) eta_dot. */
void qs_plant_initial_state(const qs_scenario *sc, qs_real *x)
{
    const qs_real *s0 = sc->sim.state0;
    qs_real R[9];
    int i;
    if (!is_rigid(sc)) {
        for (i = 0; i < QS_NSTATE; ++i)
            x[i] = s0[i];
        return;
    }
    for (i = 0; i < 3; ++i) {
        x[QS_RB_X + i] = s0[QS_X + i];
        x[QS_RB_V + i] = s0[QS_X_DOT + i];
    }
    qs_rotation_from_euler(&s0[QS_THETA], R);
    qs_quaternion_from_rotation(R, &x[QS_RB_Q]);
    qs_body_rate_from_euler_rate(&s0[QS_THETA], &s0[QS_THETA_DOT], &x[QS_RB_W]);
    for (i = 0; i < sc->vehicle.rotors.n_rotors; ++i)
        x[QS_RB_ROTOR + i] = sc->sim.rotor_speed0[i];
}

/* After each RK4 step: the rigid body's quaternion renormalised (RotorPy renormalises after each
 * step too). A quaternion whose norm drifted by more than 1e-6 (squared norm; about 1e-4 in
 * float) means the step no longer integrates a rotation: QS_DOMAIN_ATTITUDE. The lane code of
 * lanes/rigid_body_lane.h at one lane. */
int qs_plant_after_step(const qs_scenario *sc, qs_real *x)
{
    if (!is_rigid(sc))
        return QS_OK;
    return qs_lane_rigid_body_renormalise(x) ? QS_OK : QS_DOMAIN_ATTITUDE;
}

/* The plant's domain at a state: QS_OK, or the code of the first limit it is outside. */
int qs_plant_status(const qs_scenario *sc, const qs_real *x)
{
    int status[1];
    if (is_rigid(sc))
        return qs_rigid_body_status(&sc->vehicle, x);
    qs_lane_paper_status(x, status);   /* lanes/paper_plant_lane.h at one lane */
    return status[0];
}

/* The paper's 12-state of a state: the paper's state itself, or the rigid body's position,
 * paper Euler angles, velocity and Euler-angle rates (written into buffer). */
const qs_real *qs_plant_paper_state(const qs_scenario *sc, const qs_real *x, qs_real buffer[12])
{
    qs_real R[9];
    int i;
    if (!is_rigid(sc))
        return x;
    qs_rotation_from_quaternion(&x[QS_RB_Q], R);
    qs_euler_from_rotation(R, &buffer[QS_THETA]);
    qs_euler_rate_from_body_rate(&buffer[QS_THETA], &x[QS_RB_W], &buffer[QS_THETA_DOT]);
    for (i = 0; i < 3; ++i) {
        buffer[QS_X + i] = x[QS_RB_X + i];
        buffer[QS_X_DOT + i] = x[QS_RB_V + i];
    }
    return buffer;
}

const qs_real *qs_plant_velocity(const qs_scenario *sc, const qs_real *x)
{
    return is_rigid(sc) ? &x[QS_RB_V] : &x[QS_X_DOT];
}

/* What an ideal sensor reads (the specific force is filled only on request, see below). */
void qs_plant_measure(const qs_scenario *sc, const qs_real *x, int with_rotation,
                      qs_measurement *out)
{
    if (is_rigid(sc))
        qs_rigid_body_measure(&sc->vehicle, x, out);
    else
        qs_measurement_from_paper_state(x, with_rotation, out);
}

/* The accelerometer's reading R^T (v_dot + g e_z) at a state under the held input. On the paper's
 * plant R is that of its Euler angles, whose thrust axis is the b3 of eq. (1). */
void qs_plant_specific_force(const qs_scenario *sc, const qs_real *x, const qs_real input[8],
                             const qs_real gamma[6], const qs_real wind[3], qs_real f[3])
{
    qs_real x_dot[QS_NSTATE], R[9], a[3];
    int i;
    if (is_rigid(sc)) {
        qs_rigid_body_specific_force(&sc->vehicle, x, wind, gamma, f);
        return;
    }
    qs_plant_derivative(&sc->plant, x, input, gamma, wind, x_dot);
    a[0] = x_dot[QS_X_DOT];
    a[1] = x_dot[QS_Y_DOT];
    a[2] = x_dot[QS_Z_DOT] + sc->plant.g;
    qs_rotation_from_euler(&x[QS_THETA], R);
    for (i = 0; i < 3; ++i)
        f[i] = R[i] * a[0] + R[3 + i] * a[1] + R[6 + i] * a[2];
}
