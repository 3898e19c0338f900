"""LambdaArm.fmu in DNV's libcosim (through libcosimpy), driven by a λ table.

Usage: python libcosim_ellipse.py FMU LAMBDA_CSV OUT_CSV
           [--start NAME=VALUE ...] [--stop 10] [--step-ns 1000000]
           [--instances 2]

What libcosim does, and so what this script does:
- `CosimExecution.from_step_size(step_ns)`: a fixed-step algorithm; time is
  integer nanoseconds, each fmi2DoStep gets currentCommunicationPoint = t_ns
  converted to seconds and communicationStepSize = step_ns / 1e9 (0.001 s).
- libcosim never calls fmi2SetRealInputDerivatives: inputs are held over a
  step (zero-order hold). Before step n the override manipulator is given
  λ(t_n), t_n = n * dt, interpolated in the table like fmpy does
  (lambda_table.value_at); libcosim applies it before that step's doStep.
- Start values (`real_initial_value`: the initial posture, and λ(0) so the
  force filters settle on the first λ set) are set in initialization mode.
- The FMU is instantiated when the slave is added (this thread) and stepped by
  libcosim's worker threads; with --instances 2 two instances of the same FMU
  step in parallel and must give identical outputs (no shared state).

Writes OUT_CSV: time, then hand.x/hand.y of each instance, one row per
communication point (t = 0 included), floats in repr (round-trip exact), and
prints a JSON summary. Exits 1 if libcosim reports a failure.
"""

import argparse
import json
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import lambda_table  # noqa: E402

try:
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimSlave import CosimLocalSlave
    from libcosimpy.CosimManipulator import CosimManipulator
    from libcosimpy.CosimObserver import CosimObserver
    from libcosimpy.CosimLogging import log_output_level, CosimLogLevel
    from libcosimpy._internal import get_last_error_message
except ImportError as e:
    sys.exit(f"libcosimpy is not installed in this Python ({sys.executable}): {e}; run ./test.sh")


def fail(msg):
    print(f"libcosim_ellipse.py: {msg}: {get_last_error_message()}", file=sys.stderr)
    sys.exit(1)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("fmu")
    ap.add_argument("table")
    ap.add_argument("out")
    ap.add_argument("--start", action="append", default=[])
    ap.add_argument("--stop", type=float, default=10.0)
    ap.add_argument("--step-ns", type=int, default=1_000_000)
    ap.add_argument("--instances", type=int, default=2)
    ap.add_argument("--log-level", default="WARNING",
                    help="libcosim's log level; at TRACE the FMU's own log "
                         "messages (logEvents) show up too, with the id of the "
                         "thread that made the call")
    a = ap.parse_args()

    log_output_level(CosimLogLevel[a.log_level])
    names, times, rows = lambda_table.read(a.table)
    starts = lambda_table.parse_start_values(a.start)

    execution = CosimExecution.from_step_size(step_size=a.step_ns)
    if not execution:
        fail("cannot create the execution")
    slaves = []
    for k in range(a.instances):
        # Keep the Python objects alive as long as the execution.
        slave = CosimLocalSlave(fmu_path=os.path.abspath(a.fmu), instance_name=f"arm{k}")
        index = execution.add_local_slave(local_slave=slave)
        if index < 0:
            fail(f"cannot add instance arm{k}")
        slaves.append((slave, index))

    variables = {v.name.decode(): v.reference for v in execution.slave_variables(slaves[0][1])}
    missing = [n for n in list(names) + list(starts) + ["hand.x", "hand.y"] if n not in variables]
    if missing:
        sys.exit(f"libcosim_ellipse.py: the FMU has no variables {missing}")
    input_vrs = [variables[n] for n in names]
    out_vrs = [variables["hand.x"], variables["hand.y"]]

    manipulator = CosimManipulator.create_override()
    observer = CosimObserver.create_last_value()
    execution.add_manipulator(manipulator=manipulator)
    execution.add_observer(observer=observer)

    lam0 = lambda_table.value_at(times, rows, 0.0)
    for _, index in slaves:
        for name, value in starts.items():
            if not execution.real_initial_value(index, variables[name], value):
                fail(f"real_initial_value {name}")
        for vr, value in zip(input_vrs, lam0):
            if not execution.real_initial_value(index, vr, value):
                fail("real_initial_value λ(0)")

    dt = a.step_ns / 1e9  # correctly rounded: 0.001 for 1 ms, as libcosim converts
    n_steps = int(round(a.stop / dt))
    out = []
    for n in range(n_steps + 1):
        t = n * dt
        if n > 0:
            row = [t]
            for _, index in slaves:
                row += observer.last_real_values(index, out_vrs)
            out.append(row)
        if n == n_steps:
            break
        lam = lambda_table.value_at(times, rows, t)
        for _, index in slaves:
            if not manipulator.slave_real_values(index, input_vrs, lam):
                fail(f"setting λ at t = {t}")
        if not execution.step():
            fail(f"step {n} (t = {t})")
    status = execution.status()
    header = ["time"] + [f"arm{k}.{v}" for k in range(a.instances) for v in ("hand.x", "hand.y")]
    lambda_table.write_rows(a.out, header, out)
    print(json.dumps({
        "steps": n_steps,
        "instances": a.instances,
        "end_time_ns": status.current_time,
        "error_code": status.error_code,
    }))


if __name__ == "__main__":
    main()
