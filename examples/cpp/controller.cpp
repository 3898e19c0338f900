// controller.cpp: an external controller in the loop of LambdaArm.fmu.
//
//   c++ -std=c++17 -Wall -Wextra -Werror controller.cpp -o controller -ldl
//   ./controller FMU_DIR
//
// Part 1, reaching: an integral equilibrium-shift controller brings the hand
// to four targets in turn (see docs/examples.md for the scheme):
//   every T_C = 10 ms, with the hand error e = target − hand (outputs hand.x,
//   hand.y) and the joint angles q (outputs shoulder.angle, elbow.angle),
//     δq = J(q)⁻¹ e              (J: the arm Jacobian, from the parameters
//                                 upper_arm.length and forearm.length)
//     λ_i ← λ_i + K·T_C·(G δq)_i  for each of the six muscles,
//   G being a fixed, rough moment-arm matrix ∂l/∂q (signs from anatomy:
//   flexors shorten with flexion; magnitudes 2–3 cm, the model's documented
//   range). Shifting every threshold λ by the length change the muscle would
//   see for the posture change δq moves the equilibrium posture by about δq
//   and keeps the co-contraction level; the integral action removes whatever
//   G gets wrong, so the hand error decays to zero (time constant ~ 1/K).
// Part 2, perturbation: λ held at its start values, a force pulse through
//   hand.external_force.x/y pushes the hand away; with the force gone the arm
//   returns to its equilibrium.
// Prints one line per target and a summary; exits 1 if a target is missed by
// more than REACH_TOLERANCE or the perturbed hand does not come back within
// RETURN_TOLERANCE, 2 on an FMI error (with the FMU's last message).
#include "lambda_arm.hpp"

#include <array>
#include <cmath>
#include <cstdio>

using lambda_arm::fmi_error;
using lambda_arm::Fmu;
using lambda_arm::Instance;

namespace {

constexpr double H = 0.001;               // communication step (s)
constexpr int STEPS_PER_CONTROL = 10;     // T_C = 10 ms
constexpr double K = 2.0;                 // integral gain (1/s)
constexpr double HOLD = 3.0;              // time given to each target (s)
constexpr double REACH_TOLERANCE = 0.02;  // m
constexpr double RETURN_TOLERANCE = 0.001; // m

const char *MUSCLES[6] = {"pectoralis",   "deltoid",     "biceps_long",
                          "triceps_lateral", "biceps_short", "triceps_long"};
// G = ∂l/∂q (m/rad), columns shoulder, elbow: rough, sign-correct.
const double G[6][2] = {{-0.03, 0.0}, {0.02, 0.0},   {0.0, -0.03},
                        {0.0, 0.025}, {-0.03, -0.03}, {0.02, 0.025}};

struct Vrs {
    std::vector<lambda_arm::fmi2ValueReference> lambda, state;
    lambda_arm::fmi2ValueReference fx, fy;
    explicit Vrs(const Fmu &fmu) {
        for (const char *m : MUSCLES) lambda.push_back(fmu.vr(std::string(m) + ".lambda"));
        for (const char *n : {"hand.x", "hand.y", "shoulder.angle", "elbow.angle",
                              "hand.velocity.x", "hand.velocity.y"})
            state.push_back(fmu.vr(n));
        fx = fmu.vr("hand.external_force.x");
        fy = fmu.vr("hand.external_force.y");
    }
};

void start(Instance &arm) {
    arm.setup_experiment(0.0);
    arm.enter_initialization_mode();
    arm.exit_initialization_mode();
}

int reach(const Fmu &fmu, const Vrs &vr) {
    Instance arm(fmu, "reach");
    start(arm);
    const double l1 = arm.get(fmu.vr("upper_arm.length"));
    const double l2 = arm.get(fmu.vr("forearm.length"));
    std::vector<double> lambda = arm.get(vr.lambda);
    std::vector<double> s = arm.get(vr.state);
    const double x0 = s[0], y0 = s[1];
    std::printf("start hand (%.4f, %.4f) m\n", x0, y0);
    const std::array<std::array<double, 2>, 4> targets = {
        {{x0 + 0.08, y0}, {x0 + 0.08, y0 - 0.08}, {x0, y0 - 0.08}, {x0, y0}}};
    double t = 0.0;
    double worst = 0.0;
    int k = 0;
    for (size_t n = 0; n < targets.size(); n++) {
        const double tx = targets[n][0], ty = targets[n][1];
        const int steps = static_cast<int>(std::lround(HOLD / H));
        for (int i = 0; i < steps; i++, k++) {
            if (k % STEPS_PER_CONTROL == 0) {
                s = arm.get(vr.state);
                const double ex = tx - s[0], ey = ty - s[1];
                const double q1 = s[2], q12 = s[2] + s[3];
                const double j11 = -l1 * std::sin(q1) - l2 * std::sin(q12);
                const double j12 = -l2 * std::sin(q12);
                const double j21 = l1 * std::cos(q1) + l2 * std::cos(q12);
                const double j22 = l2 * std::cos(q12);
                const double det = j11 * j22 - j12 * j21;
                const double dq1 = (j22 * ex - j12 * ey) / det;
                const double dq2 = (-j21 * ex + j11 * ey) / det;
                for (int m = 0; m < 6; m++)
                    lambda[m] += K * H * STEPS_PER_CONTROL * (G[m][0] * dq1 + G[m][1] * dq2);
                arm.set(vr.lambda, lambda);
            }
            arm.do_step(t, H);
            t = (k + 1) * H;
        }
        s = arm.get(vr.state);
        const double err = std::hypot(tx - s[0], ty - s[1]);
        const double speed = std::hypot(s[4], s[5]);
        worst = std::fmax(worst, err);
        std::printf("target %zu (%.4f, %.4f) m: hand (%.4f, %.4f) m at t = %.2f s, "
                    "error %.2f mm, speed %.2f mm/s\n",
                    n + 1, tx, ty, s[0], s[1], t, err * 1e3, speed * 1e3);
    }
    arm.terminate();
    std::printf("reach: worst final error %.3f mm (tolerance %.0f mm)\n", worst * 1e3,
                REACH_TOLERANCE * 1e3);
    return worst <= REACH_TOLERANCE ? 0 : 1;
}

int perturb(const Fmu &fmu, const Vrs &vr) {
    Instance arm(fmu, "perturb");
    start(arm);
    const double settle = 0.5, pulse = 0.1, recover = 5.0, force = 4.0;
    double t = 0.0;
    int k = 0;
    auto run = [&](double duration) {
        const int steps = static_cast<int>(std::lround(duration / H));
        for (int i = 0; i < steps; i++, k++) {
            arm.do_step(t, H);
            t = (k + 1) * H;
        }
    };
    run(settle);
    std::vector<double> s = arm.get(vr.state);
    const double x0 = s[0], y0 = s[1];
    arm.set(vr.fx, force);
    arm.set(vr.fy, -force);
    double peak = 0.0;
    const int pulse_steps = static_cast<int>(std::lround(pulse / H));
    for (int i = 0; i < pulse_steps; i++, k++) {
        arm.do_step(t, H);
        t = (k + 1) * H;
    }
    arm.set(vr.fx, 0.0);
    arm.set(vr.fy, 0.0);
    const int steps = static_cast<int>(std::lround(recover / H));
    for (int i = 0; i < steps; i++, k++) {
        arm.do_step(t, H);
        t = (k + 1) * H;
        s = arm.get(vr.state);
        peak = std::fmax(peak, std::hypot(s[0] - x0, s[1] - y0));
    }
    const double back = std::hypot(s[0] - x0, s[1] - y0);
    arm.terminate();
    std::printf("perturb: force (%.1f, %.1f) N for %.0f ms: peak displacement %.2f mm, "
                "after %.1f s %.4f mm from equilibrium (tolerance %.0f mm)\n",
                force, -force, pulse * 1e3, peak * 1e3, recover, back * 1e3,
                RETURN_TOLERANCE * 1e3);
    return back <= RETURN_TOLERANCE && peak > 0.005 ? 0 : 1;
}

// An illegal call is reported as an fmi_error with the FMU's message.
int illegal_call(const Fmu &fmu) {
    Instance arm(fmu, "illegal");
    try {
        arm.do_step(0.0, H);  // before initialization
    } catch (const fmi_error &e) {
        std::printf("illegal call: caught fmi_error: %s\n", e.what());
        return e.log().empty() ? 1 : 0;
    }
    std::printf("illegal call: fmi2DoStep before initialization was accepted\n");
    return 1;
}

}  // namespace

int main(int argc, char **argv) {
    if (argc != 2) {
        std::fprintf(stderr, "usage: %s FMU_DIR\n", argv[0]);
        return 2;
    }
    try {
        Fmu fmu(argv[1]);
        Vrs vr(fmu);
        int failed = reach(fmu, vr);
        failed |= perturb(fmu, vr);
        failed |= illegal_call(fmu);
        std::printf(failed ? "controller: FAILED\n" : "controller: OK\n");
        return failed ? 1 : 0;
    } catch (const fmi_error &e) {
        std::fprintf(stderr, "fmi_error: %s\n", e.what());
        return 2;
    } catch (const std::exception &e) {
        std::fprintf(stderr, "error: %s\n", e.what());
        return 2;
    }
}
