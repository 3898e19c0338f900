"""fmpy.simulate_fmu through the FMU's state serialization.

Usage: python fmpy_simulate_resume.py FMU LAMBDA_CSV [--start NAME=VALUE ...]
           [--stop 10] [--split 5] [--dt 0.0009765625]

Reference: one simulate_fmu call from 0 to STOP with the λ table as input.
Resumed: simulate_fmu from 0 to SPLIT on an instance we own
(fmu_instance=..., terminate=False, set_stop_time=False so the saved state
does not carry SPLIT as its stop time), then fmi2GetFMUstate +
fmi2SerializeFMUstate, and the instance is freed and its library unloaded.
A fresh instance of a freshly extracted copy gets the bytes through
simulate_fmu(fmu_state=bytes, start_time=SPLIT) (fmpy de-serializes and sets
the state right after fmi2Instantiate, then steps without initializing) up to
STOP. Every output after SPLIT must equal the reference bit for bit.

The output interval is 2^-10 s so that start + n * interval is exact in both
runs (with 0.001 the resumed run's communication points 5 + n * 0.001 and the
reference's n * 0.001 differ in the last bit, and so would the results).

Prints a JSON report; exits 1 on any mismatch.
"""

import argparse
import json
import os
import shutil
import sys
import tempfile

import numpy as np
from fmpy import extract, read_model_description, simulate_fmu
from fmpy.simulation import instantiate_fmu
from fmpy.util import read_csv

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import lambda_table  # noqa: E402


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("fmu")
    ap.add_argument("table")
    ap.add_argument("--start", action="append", default=[])
    ap.add_argument("--stop", type=float, default=10.0)
    ap.add_argument("--split", type=float, default=5.0)
    ap.add_argument("--dt", type=float, default=2.0 ** -10)
    a = ap.parse_args()

    starts = lambda_table.parse_start_values(a.start)
    signals = read_csv(a.table)
    md = read_model_description(a.fmu)
    outputs = ["hand.x", "hand.y", "shoulder.angle", "elbow.angle",
               "shoulder.velocity", "elbow.velocity"]
    common = dict(input=signals, output=outputs, output_interval=a.dt,
                  fmi_type="CoSimulation", model_description=md)

    ref = simulate_fmu(a.fmu, start_values=starts, stop_time=a.stop, **common)

    d1 = extract(a.fmu, unzipdir=tempfile.mkdtemp(prefix="lambda-arm-resume1-"))
    d2 = extract(a.fmu, unzipdir=tempfile.mkdtemp(prefix="lambda-arm-resume2-"))
    try:
        first = instantiate_fmu(d1, md, "CoSimulation")
        part1 = simulate_fmu(d1, start_values=starts, stop_time=a.split,
                             fmu_instance=first, terminate=False,
                             set_stop_time=False, **common)
        state = first.getFMUstate()
        blob = first.serializeFMUstate(state)
        first.freeFMUstate(state)
        first.terminate()
        first.freeInstance()
        del first

        second = instantiate_fmu(d2, md, "CoSimulation")
        part2 = simulate_fmu(d2, start_time=a.split, stop_time=a.stop,
                             fmu_instance=second, fmu_state=bytes(blob), **common)
        # simulate_fmu terminated it (terminate=True); we own the instance.
        second.freeInstance()
    finally:
        shutil.rmtree(d1, ignore_errors=True)
        shutil.rmtree(d2, ignore_errors=True)

    mismatches = []
    # The reference row at each resumed row's time (times are exact dyadics).
    index = {float(t): i for i, t in enumerate(ref["time"])}
    for j, t in enumerate(part2["time"]):
        i = index.get(float(t))
        if i is None:
            mismatches.append({"time": float(t), "why": "no reference row"})
            continue
        for name in outputs:
            if ref[name][i] != part2[name][j]:
                mismatches.append({"time": float(t), "variable": name,
                                   "reference": float(ref[name][i]),
                                   "resumed": float(part2[name][j])})
    for j, t in enumerate(part1["time"]):
        i = index[float(t)]
        for name in outputs:
            if ref[name][i] != part1[name][j]:
                mismatches.append({"time": float(t), "variable": name, "part": 1,
                                   "reference": float(ref[name][i]),
                                   "first_half": float(part1[name][j])})
    i_split = index[float(a.split)]
    moved = float(np.hypot(ref["hand.x"][-1] - ref["hand.x"][i_split],
                           ref["hand.y"][-1] - ref["hand.y"][i_split]))
    path_after = float(np.sum(np.hypot(np.diff(ref["hand.x"][i_split:]),
                                       np.diff(ref["hand.y"][i_split:]))))
    report = {
        "serialized_bytes": len(blob),
        "reference_rows": len(ref),
        "first_half_rows": len(part1),
        "resumed_rows": len(part2),
        "resumed_from": float(part2["time"][0]),
        "resumed_to": float(part2["time"][-1]),
        "hand_path_after_split_m": path_after,
        "hand_displacement_after_split_m": moved,
        "mismatches": mismatches[:10],
        "mismatch_count": len(mismatches),
    }
    print(json.dumps(report, indent=1))
    ok = (not mismatches and len(part2) == len(ref) - i_split
          and float(part2["time"][-1]) == a.stop and path_after > 0.05)
    sys.exit(0 if ok else 1)


if __name__ == "__main__":
    main()
