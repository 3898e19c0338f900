"""FMU state serialization through fmpy's FMU2Slave.

Usage: python fmpy_state_roundtrip.py LambdaArm.fmu

Runs the FMU for 5 s in one go (reference), and again as: run 2 s,
get + serialize the FMU state, free the instance (and unload the library),
create a new instance, de-serialize + set the state right after
fmi2Instantiate, run the remaining 3 s. Every output after the resume must be
bit-identical to the reference, and the arm must actually move after 2 s (so a
state that is silently ignored cannot pass). Inputs: λ ramps of ±3 mm over
[0.5 s, 2.5 s], set before every step. Exits 1 on any mismatch.
"""

import json
import shutil
import sys
import tempfile

from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave

DT = 0.001
T_SPLIT_STEPS = 2000  # 2 s
T_END_STEPS = 5000  # 5 s
RAMP = (0.5, 2.5)
# Flexors shorten their λ, extensors lengthen it: the arm flexes.
SIGNS = {
    "pectoralis": -1,
    "deltoid": +1,
    "biceps_long": -1,
    "triceps_lateral": +1,
    "biceps_short": -1,
    "triceps_long": +1,
}
AMPLITUDE = 0.003


def lambdas(starts, t):
    s = min(max((t - RAMP[0]) / (RAMP[1] - RAMP[0]), 0.0), 1.0)
    return [starts[m] + SIGNS[m] * AMPLITUDE * s for m in SIGNS]


def new_instance(md, unzipdir, name):
    fmu = FMU2Slave(
        guid=md.guid,
        unzipDirectory=unzipdir,
        modelIdentifier=md.coSimulation.modelIdentifier,
        instanceName=name,
    )
    fmu.instantiate()
    return fmu


def step_range(fmu, vr_lambda, vr_out, starts, first, last, record):
    for n in range(first, last):
        t = n * DT
        fmu.setReal(vr_lambda, lambdas(starts, t))
        fmu.doStep(currentCommunicationPoint=t, communicationStepSize=DT)
        record.append(fmu.getReal(vr_out))


def main():
    fmu_path = sys.argv[1]
    md = read_model_description(fmu_path)
    by_name = {v.name: v for v in md.modelVariables}
    vr_lambda = [by_name[m + ".lambda"].valueReference for m in SIGNS]
    starts = {m: float(by_name[m + ".lambda"].start) for m in SIGNS}
    outputs = [v for v in md.modelVariables if v.causality == "output"]
    vr_out = [v.valueReference for v in outputs]
    unzipdir = extract(fmu_path, unzipdir=tempfile.mkdtemp(prefix="lambda-arm-"))
    try:
        # Reference: 5 s uninterrupted.
        ref = []
        fmu = new_instance(md, unzipdir, "reference")
        fmu.setupExperiment(startTime=0.0)
        fmu.enterInitializationMode()
        fmu.exitInitializationMode()
        step_range(fmu, vr_lambda, vr_out, starts, 0, T_END_STEPS, ref)
        fmu.terminate()
        fmu.freeInstance()

        # Interrupted: 2 s, serialize, free, new instance, restore, 3 s.
        first = []
        fmu = new_instance(md, unzipdir, "first")
        fmu.setupExperiment(startTime=0.0)
        fmu.enterInitializationMode()
        fmu.exitInitializationMode()
        step_range(fmu, vr_lambda, vr_out, starts, 0, T_SPLIT_STEPS, first)
        state = fmu.getFMUstate()
        blob = fmu.serializeFMUstate(state)
        fmu.freeFMUstate(state)
        fmu.terminate()
        fmu.freeInstance()

        second = []
        fmu = new_instance(md, unzipdir, "second")
        state = fmu.deSerializeFMUstate(blob)
        fmu.setFMUstate(state)
        fmu.freeFMUstate(state)
        step_range(fmu, vr_lambda, vr_out, starts, T_SPLIT_STEPS, T_END_STEPS, second)
        fmu.terminate()
        fmu.freeInstance()
    finally:
        shutil.rmtree(unzipdir, ignore_errors=True)

    resumed = first + second
    mismatches = []
    for n, (a, b) in enumerate(zip(ref, resumed)):
        for v, x, y in zip(outputs, a, b):
            if x != y and len(mismatches) < 10:
                mismatches.append(
                    {"step": n + 1, "name": v.name, "reference": x, "resumed": y}
                )
    i_x = [v.name for v in outputs].index("hand.x")
    i_y = [v.name for v in outputs].index("hand.y")
    at_split = ref[T_SPLIT_STEPS - 1]
    moved_after_split = max(
        ((r[i_x] - at_split[i_x]) ** 2 + (r[i_y] - at_split[i_y]) ** 2) ** 0.5
        for r in ref[T_SPLIT_STEPS:]
    )
    report = {
        "steps_compared": len(resumed),
        "reference_steps": len(ref),
        "outputs_per_step": len(vr_out),
        "serialized_bytes": len(blob),
        "hand_moved_after_split_m": moved_after_split,
        "mismatches": mismatches,
    }
    print(json.dumps(report))
    ok = (
        not mismatches
        and len(resumed) == len(ref) == T_END_STEPS
        and moved_after_split > 1e-3
        and len(blob) > 0
    )
    sys.exit(0 if ok else 1)


if __name__ == "__main__":
    main()
