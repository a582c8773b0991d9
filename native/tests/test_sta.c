/* test_sta.c - unit tests of the super-twisting controller (sta.c) and the geometric attitude it
 * shares with SE(3) (geometric.c): the algorithm's arithmetic under each switching function, the
 * design identities of both loops (with the super-twisting terms off, the commanded acceleration
 * and moment are exactly the feed-forward and damping terms), hover as an exact equilibrium, the
 * direction of the correction, and the finite-time convergence of the scalar algorithm. Built
 * strict, sanitized and in single precision by the Makefile. The flights are tests/test_sta.py. */
#include <string.h>

#include "quadsmc.h"
#include "check.h"

#define EPS ((double)QS_EPSILON)

static qs_sta_loop loop(double k1, double k2, double lambda, int kind, double width)
{
    qs_sta_loop l;
    l.k1 = (qs_real)k1;
    l.k2 = (qs_real)k2;
    l.lambda = (qs_real)lambda;
    l.switching.kind = kind;
    l.switching.width = (qs_real)width;
    return l;
}

static qs_vehicle_model model(void)
{
    qs_vehicle_model v;
    memset(&v, 0, sizeof v);
    v.mass = QS_R(0.5);
    v.g = QS_R(9.81);
    v.inertia[0] = QS_R(3.65e-3);
    v.inertia[4] = QS_R(3.68e-3);
    v.inertia[8] = QS_R(7.03e-3);
    v.inertia[1] = v.inertia[3] = QS_R(1e-4);   /* a product of inertia, so J is not diagonal */
    return v;
}

static void hover_measurement(qs_measurement *m, qs_setpoint *sp)
{
    memset(m, 0, sizeof *m);
    memset(sp, 0, sizeof *sp);
    m->rotation[0] = m->rotation[4] = m->rotation[8] = 1;
    m->position[2] = sp->position[2] = 1;
}

static void test_algorithm(void)
{
    const qs_sta_loop sgn = loop(3, 2, 1, QS_SWITCH_SGN, 0.1);
    const qs_sta_loop sat = loop(3, 2, 1, QS_SWITCH_SAT, 0.5);
    const qs_sta_loop th = loop(3, 2, 1, QS_SWITCH_TANH, 0.5);
    qs_real v = QS_R(0.25), u;
    u = qs_super_twisting(&sgn, QS_R(0.25), QS_R(0.01), &v);
    CHECK_CLOSE(u, -3 * 0.5 + 0.25, 4 * EPS, "sgn: u = -k1 |s|^(1/2) + v (v before the tick)");
    CHECK_CLOSE(v, 0.25 - 2 * 0.01, 4 * EPS, "sgn: v advances by -k2 dt");
    v = 0;
    u = qs_super_twisting(&sgn, QS_R(-0.04), QS_R(0.01), &v);
    CHECK_CLOSE(u, 3 * 0.2, 4 * EPS, "sgn: s < 0 pushes up");
    CHECK_CLOSE(v, 2 * 0.01, 4 * EPS, "sgn: v rises for s < 0");
    v = 0;
    u = qs_super_twisting(&sgn, 0, QS_R(0.01), &v);
    CHECK(u == 0 && v == 0, "sgn(0) = 0: nothing moves at s = 0 (u %g, v %g)", (double)u,
          (double)v);
    v = 0;
    u = qs_super_twisting(&sat, QS_R(0.25), QS_R(0.01), &v);
    CHECK_CLOSE(u, -3 * 0.5 * 0.5, 4 * EPS, "sat inside the layer: |s|^(1/2) s / width");
    CHECK_CLOSE(v, -2 * 0.5 * 0.01, 4 * EPS, "sat inside the layer: v_dot = -k2 s / width");
    v = 0;
    u = qs_super_twisting(&sat, QS_R(4.0), QS_R(0.01), &v);
    CHECK_CLOSE(u, -3 * 2.0, 4 * EPS, "sat outside the layer is sgn");
    v = 0;
    u = qs_super_twisting(&th, QS_R(0.25), QS_R(0.01), &v);
    CHECK_CLOSE(u, -3 * 0.5 * tanh(0.5), 8 * EPS, "tanh(s / width)");
}

/* With k1 = k2 = 0 the super-twisting terms vanish: a_des = a_d - lambda_p e_v, and, with R_des =
 * R (e_R = 0, C = I), alpha = -lambda_R e_w, M = J alpha + w x J w. */
static void test_design_identities(void)
{
    qs_sta_params p;
    qs_vehicle_model v = model();
    qs_measurement m;
    qs_setpoint sp;
    qs_command c;
    qs_real vp[3] = {0, 0, 0}, va[3] = {0, 0, 0}, alpha[3], Jw[3], expect[3];
    const double lp = 2, la = 10;
    int i;
    p.position = loop(0, 0, lp, QS_SWITCH_SGN, 0.1);
    p.attitude = loop(0, 0, la, QS_SWITCH_SGN, 0.1);
    hover_measurement(&m, &sp);
    m.velocity[2] = QS_R(0.3);
    sp.acceleration[2] = QS_R(0.7);
    m.body_rate[0] = QS_R(0.2);
    m.body_rate[1] = QS_R(-0.1);
    m.body_rate[2] = QS_R(0.4);
    sp.yaw_rate = QS_R(0.15);
    qs_sta_update(&p, &v, QS_R(0.001), &m, &sp, vp, va, &c, NULL);
    CHECK(c.kind == QS_COMMAND_MOMENT, "a moment command");
    CHECK_CLOSE(c.thrust, 0.5 * (0.7 - lp * 0.3 + 9.81), 64 * EPS,
                "thrust = m (a_d - lambda e_v + g)");
    for (i = 0; i < 3; ++i)
        alpha[i] = (qs_real)(-la * ((double)m.body_rate[i] - (i == 2 ? 0.15 : 0)));
    Jw[0] = v.inertia[0] * m.body_rate[0] + v.inertia[1] * m.body_rate[1];
    Jw[1] = v.inertia[3] * m.body_rate[0] + v.inertia[4] * m.body_rate[1];
    Jw[2] = v.inertia[8] * m.body_rate[2];
    expect[0] = v.inertia[0] * alpha[0] + v.inertia[1] * alpha[1]
                + m.body_rate[1] * Jw[2] - m.body_rate[2] * Jw[1];
    expect[1] = v.inertia[3] * alpha[0] + v.inertia[4] * alpha[1]
                + m.body_rate[2] * Jw[0] - m.body_rate[0] * Jw[2];
    expect[2] = v.inertia[8] * alpha[2] + m.body_rate[0] * Jw[1] - m.body_rate[1] * Jw[0];
    for (i = 0; i < 3; ++i)
        CHECK_CLOSE(c.torque[i], expect[i], 64 * EPS * 1e-2, "M = J (-lambda_R e_w) + w x J w");
}

static void test_hover_and_direction(void)
{
    qs_sta_params p;
    qs_vehicle_model v = model();
    qs_measurement m;
    qs_setpoint sp;
    qs_command c;
    qs_real vp[3] = {0, 0, 0}, va[3] = {0, 0, 0};
    int i;
    p.position = loop(3.5, 2, 2, QS_SWITCH_SGN, 0.1);
    p.attitude = loop(35, 200, 10, QS_SWITCH_SGN, 0.1);
    hover_measurement(&m, &sp);
    for (i = 0; i < 100; ++i)
        qs_sta_update(&p, &v, QS_R(0.001), &m, &sp, vp, va, &c, NULL);
    CHECK(c.thrust == v.mass * v.g, "hover: thrust m g exactly (%.17g)", (double)c.thrust);
    CHECK(c.torque[0] == 0 && c.torque[1] == 0 && c.torque[2] == 0, "hover: no moment");
    CHECK(vp[0] == 0 && vp[1] == 0 && vp[2] == 0 && va[0] == 0 && va[1] == 0 && va[2] == 0,
          "hover: the integrators stay at 0");
    /* the vehicle 0.1 m beyond x_d: thrust tilts toward -x, a negative moment about body y */
    m.position[0] = QS_R(0.1);
    qs_sta_update(&p, &v, QS_R(0.001), &m, &sp, vp, va, &c, NULL);
    CHECK(c.torque[1] < 0, "x > x_d: M_y < 0 tips b3 toward -x (%g)", (double)c.torque[1]);
    m.position[0] = 0;
    vp[0] = 0;
    va[0] = va[1] = va[2] = 0;
    m.position[1] = QS_R(0.1);
    qs_sta_update(&p, &v, QS_R(0.001), &m, &sp, vp, va, &c, NULL);
    CHECK(c.torque[0] > 0, "y > y_d: M_x > 0 tips b3 toward -y (%g)", (double)c.torque[0]);
    m.position[1] = 0;
    vp[1] = 0;
    va[0] = va[1] = va[2] = 0;
    m.position[2] = QS_R(1.1);
    qs_sta_update(&p, &v, QS_R(0.001), &m, &sp, vp, va, &c, NULL);
    CHECK(c.thrust < v.mass * v.g, "z > z_d: less thrust than m g (%g)", (double)c.thrust);
}

/* s_dot = u + d(t), d = 0.5 sin(t) + 0.3 (|d_dot| <= L = 0.5), gains k1 = 3.5 sqrt(L), k2 = 2 L,
 * u held over each tick, d integrated exactly: s reaches and holds |s| = O(h^2), v -> -d. */
static void test_scalar_convergence(void)
{
    const double L = 0.5, h = 1e-3;
    const qs_sta_loop l = loop(3.5 * sqrt(L), 2 * L, 1, QS_SWITCH_SGN, 0.1);
    double s = 1, t = 0, worst = 0, worst_v = 0;
    qs_real v = 0;
    int k;
    for (k = 0; k < 20000; ++k) {
        const qs_real u = qs_super_twisting(&l, (qs_real)s, (qs_real)h, &v);
        s += (double)u * h + (-0.5 * cos(t + h) + 0.3 * (t + h)) - (-0.5 * cos(t) + 0.3 * t);
        t += h;
        if (t > 10) {
            worst = fabs(s) > worst ? fabs(s) : worst;
            worst_v = fabs((double)v + 0.5 * sin(t) + 0.3) > worst_v
                      ? fabs((double)v + 0.5 * sin(t) + 0.3) : worst_v;
        }
    }
    CHECK(worst < 20 * h * h, "after 10 s |s| <= 20 h^2 (%.3g)", worst);
    CHECK(worst_v < 20 * h, "the integrator holds -d to O(h) (%.3g)", worst_v);
}

int main(void)
{
    test_algorithm();
    test_design_identities();
    test_hover_and_direction();
    test_scalar_convergence();
    return check_summary();
}
