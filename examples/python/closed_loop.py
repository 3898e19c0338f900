#!/usr/bin/env python3
"""Closed-loop control of LambdaArm.fmu from Python, in an fmpy FMU2Slave loop.

    .venv/bin/python examples/python/closed_loop.py target/fmu/LambdaArm.fmu

The same integral equilibrium-shift controller as examples/cpp/controller.cpp
(see docs/examples.md): every control period T_C, with the hand error
e = target - hand and the arm Jacobian J(q) (segment lengths read from the
FMU's parameters),

    dq       = J(q)^-1 e
    lambda_i += K * T_C * (G dq)_i      for the six muscles,

G being a fixed, rough, sign-correct moment-arm matrix dl/dq. The hand is
brought to four targets in turn; then, with lambda held, a force pulse through
hand.external_force.x/y pushes the hand away and the arm returns to its
equilibrium.

The communication step equals the control period (10 ms; the FMU sub-steps
internally at its 1 ms integration step). Prints one line per target and a
summary; exit code 0 when every target is reached within REACH_TOLERANCE and
the perturbed hand comes back within RETURN_TOLERANCE, 1 otherwise, 2 on an
FMI error.
"""

import math
import shutil
import sys

from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave

T_C = 0.01  # control period = communication step (s)
K = 2.0  # integral gain (1/s)
HOLD = 3.0  # time given to each target (s)
REACH_TOLERANCE = 0.02  # m
RETURN_TOLERANCE = 0.001  # m

MUSCLES = ["pectoralis", "deltoid", "biceps_long", "triceps_lateral", "biceps_short", "triceps_long"]
# dl/dq (m/rad), columns shoulder, elbow.
G = [(-0.03, 0.0), (0.02, 0.0), (0.0, -0.03), (0.0, 0.025), (-0.03, -0.03), (0.02, 0.025)]


class Arm:
    """One FMU2Slave instance with the value references the controller uses."""

    def __init__(self, fmu_path, unzipdir, md, name):
        self.vr = {v.name: v.valueReference for v in md.modelVariables}
        self.fmu = FMU2Slave(
            guid=md.guid,
            unzipDirectory=unzipdir,
            modelIdentifier=md.coSimulation.modelIdentifier,
            instanceName=name,
        )
        self.fmu.instantiate()
        self.fmu.setupExperiment(startTime=0.0)
        self.fmu.enterInitializationMode()
        self.fmu.exitInitializationMode()
        self.t = 0.0
        self.steps = 0

    def get(self, names):
        return self.fmu.getReal([self.vr[n] for n in names])

    def set(self, names, values):
        self.fmu.setReal([self.vr[n] for n in names], list(values))

    def step(self, h):
        # fmpy raises FMICallException on fmi2Discard, fmi2Error and fmi2Fatal.
        self.fmu.doStep(currentCommunicationPoint=self.t, communicationStepSize=h)
        self.steps += 1
        self.t = self.steps * h

    def close(self):
        self.fmu.terminate()
        self.fmu.freeInstance()


STATE = ["hand.x", "hand.y", "shoulder.angle", "elbow.angle", "hand.velocity.x", "hand.velocity.y"]
LAMBDAS = [m + ".lambda" for m in MUSCLES]


def reach(arm):
    l1, l2 = arm.get(["upper_arm.length", "forearm.length"])
    lam = list(arm.get(LAMBDAS))
    x0, y0 = arm.get(["hand.x", "hand.y"])
    print(f"start hand ({x0:.4f}, {y0:.4f}) m")
    targets = [(x0 + 0.08, y0), (x0 + 0.08, y0 - 0.08), (x0, y0 - 0.08), (x0, y0)]
    worst = 0.0
    for n, (tx, ty) in enumerate(targets, 1):
        for _ in range(round(HOLD / T_C)):
            x, y, q1, q2, _, _ = arm.get(STATE)
            ex, ey = tx - x, ty - y
            q12 = q1 + q2
            j11 = -l1 * math.sin(q1) - l2 * math.sin(q12)
            j12 = -l2 * math.sin(q12)
            j21 = l1 * math.cos(q1) + l2 * math.cos(q12)
            j22 = l2 * math.cos(q12)
            det = j11 * j22 - j12 * j21
            dq1 = (j22 * ex - j12 * ey) / det
            dq2 = (-j21 * ex + j11 * ey) / det
            for m in range(6):
                lam[m] += K * T_C * (G[m][0] * dq1 + G[m][1] * dq2)
            arm.set(LAMBDAS, lam)
            arm.step(T_C)
        x, y, _, _, vx, vy = arm.get(STATE)
        err = math.hypot(tx - x, ty - y)
        worst = max(worst, err)
        print(
            f"target {n} ({tx:.4f}, {ty:.4f}) m: hand ({x:.4f}, {y:.4f}) m at t = {arm.t:.2f} s, "
            f"error {err * 1e3:.2f} mm, speed {math.hypot(vx, vy) * 1e3:.2f} mm/s"
        )
    print(f"reach: worst final error {worst * 1e3:.3f} mm (tolerance {REACH_TOLERANCE * 1e3:.0f} mm)")
    return worst <= REACH_TOLERANCE


def perturb(arm):
    force, pulse, recover = 4.0, 0.1, 5.0
    for _ in range(round(0.5 / T_C)):
        arm.step(T_C)
    x0, y0 = arm.get(["hand.x", "hand.y"])
    arm.set(["hand.external_force.x", "hand.external_force.y"], [force, -force])
    for _ in range(round(pulse / T_C)):
        arm.step(T_C)
    arm.set(["hand.external_force.x", "hand.external_force.y"], [0.0, 0.0])
    peak = 0.0
    for _ in range(round(recover / T_C)):
        arm.step(T_C)
        x, y = arm.get(["hand.x", "hand.y"])
        peak = max(peak, math.hypot(x - x0, y - y0))
    back = math.hypot(x - x0, y - y0)
    print(
        f"perturb: force ({force:.1f}, {-force:.1f}) N for {pulse * 1e3:.0f} ms: peak displacement "
        f"{peak * 1e3:.2f} mm, after {recover:.1f} s {back * 1e3:.4f} mm from equilibrium "
        f"(tolerance {RETURN_TOLERANCE * 1e3:.0f} mm)"
    )
    return back <= RETURN_TOLERANCE and peak > 0.005


def main(argv):
    if len(argv) != 2:
        print(f"usage: {argv[0]} LambdaArm.fmu", file=sys.stderr)
        return 2
    fmu_path = argv[1]
    md = read_model_description(fmu_path)
    unzipdir = extract(fmu_path)
    try:
        ok = True
        arm = Arm(fmu_path, unzipdir, md, "reach")
        ok &= reach(arm)
        arm.close()
        arm = Arm(fmu_path, unzipdir, md, "perturb")
        ok &= perturb(arm)
        arm.close()
    except Exception as e:  # fmpy's FMICallException and ours
        print(f"FMI error: {e}", file=sys.stderr)
        return 2
    finally:
        shutil.rmtree(unzipdir, ignore_errors=True)
    print("closed_loop: OK" if ok else "closed_loop: FAILED")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main(sys.argv))
