/* sensor.c - what the controller sees: truth + bias + N(0, std^2) per component, one random
 * stream per component from the run's seed. The twelve components follow the paper's state order:
 * position, Euler angles, velocity and the rates (the Euler-angle rates on the paper's plant; the
 * body rates, a gyroscope, on the rigid body); then the accelerometer's three axes. */
#include "sim_internal.h"

void qs_sensor_init(qs_sensor_state *s, const qs_noise_params *p, uint64_t seed)
{
    int i;
    s->any = 0;
    for (i = 0; i < 12; ++i) {
        qs_rng_init(&s->rng[i], seed, (uint32_t)(QS_STREAM_NOISE + i));
        s->any |= p->std[i] != 0 || p->bias[i] != 0;
    }
    for (i = 0; i < 3; ++i) {
        qs_rng_init(&s->rng[12 + i], seed, (uint32_t)(QS_STREAM_ACCEL_NOISE + i));
        s->any |= p->accel_std[i] != 0 || p->accel_bias[i] != 0;
    }
}

static qs_real sensed(qs_rng *rng, qs_real truth, qs_real bias, qs_real std)
{
    qs_real v = truth + bias;
    if (std != 0)
        v += std * (qs_real)qs_rng_normal(rng);
    return v;
}

static int any_nonzero(const qs_real *std, const qs_real *bias)
{
    return std[0] != 0 || std[1] != 0 || std[2] != 0
           || bias[0] != 0 || bias[1] != 0 || bias[2] != 0;
}

/* The noisy measurement. The attitude noise acts on the Euler angles; the rotation is rebuilt from
 * them (when the controller reads it), and on the rigid body the Euler-angle rates follow from
 * the noisy attitude and gyroscope. */
void qs_sensor_measure(qs_sensor_state *s, const qs_noise_params *p, int plant_model,
                       int with_rotation, const qs_measurement *truth, qs_measurement *out)
{
    const int rigid = plant_model == QS_PLANT_RIGID_BODY;
    int i;
    *out = *truth;
    for (i = 0; i < 3; ++i) {
        out->position[i] = sensed(&s->rng[i], truth->position[i], p->bias[i], p->std[i]);
        out->euler[i] = sensed(&s->rng[3 + i], truth->euler[i], p->bias[3 + i], p->std[3 + i]);
        out->velocity[i] = sensed(&s->rng[6 + i], truth->velocity[i], p->bias[6 + i],
                                  p->std[6 + i]);
        if (rigid)
            out->body_rate[i] = sensed(&s->rng[9 + i], truth->body_rate[i], p->bias[9 + i],
                                       p->std[9 + i]);
        else
            out->euler_rate[i] = sensed(&s->rng[9 + i], truth->euler_rate[i], p->bias[9 + i],
                                        p->std[9 + i]);
        out->specific_force[i] = sensed(&s->rng[12 + i], truth->specific_force[i],
                                        p->accel_bias[i], p->accel_std[i]);
    }
    if ((rigid || with_rotation) && any_nonzero(&p->std[3], &p->bias[3]))
        qs_rotation_from_euler(out->euler, out->rotation);
    if (rigid)
        qs_euler_rate_from_body_rate(out->euler, out->body_rate, out->euler_rate);
    else if (with_rotation)
        qs_body_rate_from_euler_rate(out->euler, out->euler_rate, out->body_rate);
}
