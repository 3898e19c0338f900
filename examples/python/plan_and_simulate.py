#!/usr/bin/env python3
"""Plan an equilibrium ellipse, simulate LambdaArm.fmu with fmpy, fit the power law.

The three command-line tools of the project, chained:

1. ``plan``      writes λ(t) for a constant-speed equilibrium ellipse as a CSV
                 (``time,<muscle>.lambda,...``, one row per via point);
2. ``fmpy simulate --input-file`` drives the FMU with it (fmpy interpolates
                 the rows linearly and holds each value over a communication
                 step) from rest at the first via point's posture;
3. ``powerlaw``  fits ln V = ln K + β ln R* to fmpy's output.

Usage (from the repository root, with the venv that ./test.sh creates):

    .venv/bin/python examples/python/plan_and_simulate.py \\
        --fmu target/fmu/LambdaArm.fmu --out out/python \\
        --centre -0.2,0.35 --axes 0.2,0.1 --orientation-deg 45 --rate-hz 0.8

Without --plan-bin / --powerlaw-bin the binaries are run through
``cargo run --release``. The last line of stdout is a JSON summary.
"""

import argparse
import json
import os
import subprocess
import sys

OUTPUTS = [
    "hand.x",
    "hand.y",
    "hand.velocity.x",
    "hand.velocity.y",
    "hand.acceleration.x",
    "hand.acceleration.y",
]


def tool(binary, cargo_bin):
    """The command that runs one of the project's binaries."""
    if binary:
        return [binary]
    return ["cargo", "run", "--quiet", "--release", "--bin", cargo_bin, "--"]


def run(cmd):
    """Runs cmd, exits with its output if it fails, returns its stdout."""
    print("+ " + " ".join(cmd), file=sys.stderr)
    p = subprocess.run(cmd, capture_output=True, text=True)
    if p.returncode != 0:
        sys.exit(
            f"{cmd[0]} failed ({p.returncode}):\n{p.stdout}\n{p.stderr}"
        )
    return p.stdout


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--fmu", required=True, help="LambdaArm.fmu")
    ap.add_argument("--out", required=True, help="output directory")
    ap.add_argument("--plan-bin", help="path of the plan binary")
    ap.add_argument("--powerlaw-bin", help="path of the powerlaw binary")
    ap.add_argument("--centre", default="-0.2,0.35", help="x,y (m)")
    ap.add_argument("--axes", default="0.2,0.1", help="major,minor (m)")
    ap.add_argument("--orientation-deg", type=float, default=45.0)
    ap.add_argument("--rate-hz", type=float, default=0.8)
    ap.add_argument("--duration", type=float, default=10.0)
    ap.add_argument("--via-points", type=int, default=36)
    ap.add_argument("--step", type=float, default=0.001,
                    help="communication step = output interval (s)")
    ap.add_argument("--alpha", type=float,
                    help="α (1/cm) [default: 0.05 at 0.6 Hz, 0.01 at 0.8 Hz, else 0]")
    args = ap.parse_args()

    os.makedirs(args.out, exist_ok=True)
    lam = os.path.join(args.out, "lambda.csv")
    result = os.path.join(args.out, "fmpy.csv")

    # 1. The λ command.
    summary = json.loads(run(tool(args.plan_bin, "plan") + [
        "ellipse",
        f"--centre={args.centre}",
        f"--axes={args.axes}",
        f"--orientation-deg={args.orientation_deg}",
        f"--rate-hz={args.rate_hz}",
        f"--via-points={args.via_points}",
        f"--duration={args.duration}",
        "--json",
        f"--out={lam}",
    ]).strip().splitlines()[-1])

    # 2. fmpy, from rest at the first via point: the initial posture is a
    # parameter; the first λ row is applied before initialization.
    fmpy = os.path.join(os.path.dirname(sys.executable), "fmpy")
    run([
        fmpy, "simulate", args.fmu,
        "--input-file", lam,
        "--stop-time", str(args.duration),
        "--output-interval", str(args.step),
        "--start-values",
        "initial.shoulder.angle", repr(summary["initial.shoulder.angle"]),
        "initial.elbow.angle", repr(summary["initial.elbow.angle"]),
        "--output-variables", *OUTPUTS,
        "--output-file", result,
    ])

    # 3. The power law, first cycle skipped.
    alpha = args.alpha
    if alpha is None:
        alpha = {0.6: 0.05, 0.8: 0.01}.get(round(args.rate_hz, 6), 0.0)
    fit = json.loads(run(tool(args.powerlaw_bin, "powerlaw") + [
        result, f"--alpha={alpha}", f"--rate-hz={args.rate_hz}", "--json",
    ]))
    f = fit.get("fit", fit)
    out = {
        "lambda_csv": lam,
        "fmpy_csv": result,
        "alpha": alpha,
        "beta": f["beta"],
        "log_k": f["log_k"],
        "rho": f["rho"],
        "n": f["n"],
    }
    print(f"beta = {f['beta']:.4f}, log K = {f['log_k']:.4f}, rho = {f['rho']:.4f}, "
          f"n = {f['n']}", file=sys.stderr)
    print(json.dumps(out))


if __name__ == "__main__":
    main()
