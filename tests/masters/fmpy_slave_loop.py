"""LambdaArm.fmu in a hand-written fmpy.fmi2.FMU2Slave loop, with input
derivatives.

Usage: python fmpy_slave_loop.py FMU LAMBDA_CSV OUT_CSV
           [--start NAME=VALUE ...] [--stop 10] [--dt 0.001]

The loop every FMI 2.0 CS master writes, by hand, with fmpy's ctypes wrapper:
instantiate, setupExperiment(0, stop), set the start values (the initial
posture) and λ(0), enter/exit initialization mode, then for each step n
(t_n = n * dt, h = dt):
  setReal(λ(t_n)), setRealInputDerivatives(order 1, dλ/dt on [t_n, t_n+1)),
  doStep(t_n, h), getReal(hand.x, hand.y);
terminate, freeInstance. λ(t_n) is the table interpolated like fmpy does
(lambda_table.value_at), dλ/dt the slope of the table segment holding t_n
(lambda_table.rate_at): the FMU then follows the planner's piecewise-linear λ
exactly within a segment. Every call's status is checked by fmpy (it raises
on anything but OK).

Writes OUT_CSV: time, hand.x, hand.y (t = 0 included), repr floats.
"""

import argparse
import json
import os
import shutil
import sys
import tempfile

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import lambda_table  # noqa: E402

from fmpy import extract, read_model_description  # noqa: E402
from fmpy.fmi2 import FMU2Slave  # noqa: E402


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("fmu")
    ap.add_argument("table")
    ap.add_argument("out")
    ap.add_argument("--start", action="append", default=[])
    ap.add_argument("--stop", type=float, default=10.0)
    ap.add_argument("--dt", type=float, default=0.001)
    a = ap.parse_args()

    names, times, rows = lambda_table.read(a.table)
    starts = lambda_table.parse_start_values(a.start)
    md = read_model_description(a.fmu)
    vr = {v.name: v.valueReference for v in md.modelVariables}
    in_vrs = [vr[n] for n in names]
    out_vrs = [vr["hand.x"], vr["hand.y"]]

    unzipdir = extract(a.fmu, unzipdir=tempfile.mkdtemp(prefix="lambda-arm-loop-"))
    try:
        fmu = FMU2Slave(guid=md.guid, unzipDirectory=unzipdir,
                        modelIdentifier=md.coSimulation.modelIdentifier,
                        instanceName="loop")
        fmu.instantiate()
        fmu.setupExperiment(startTime=0.0, stopTime=a.stop)
        fmu.setReal([vr[k] for k in starts], list(starts.values()))
        fmu.enterInitializationMode()
        fmu.setReal(in_vrs, lambda_table.value_at(times, rows, 0.0))
        fmu.exitInitializationMode()

        n_steps = int(round(a.stop / a.dt))
        out = [[0.0] + fmu.getReal(out_vrs)]
        for n in range(n_steps):
            t = n * a.dt
            fmu.setReal(in_vrs, lambda_table.value_at(times, rows, t))
            fmu.setRealInputDerivatives(in_vrs, [1] * len(in_vrs),
                                        lambda_table.rate_at(times, rows, t))
            fmu.doStep(currentCommunicationPoint=t, communicationStepSize=a.dt)
            out.append([(n + 1) * a.dt] + fmu.getReal(out_vrs))
        fmu.terminate()
        fmu.freeInstance()
    finally:
        shutil.rmtree(unzipdir, ignore_errors=True)
    lambda_table.write_rows(a.out, ["time", "hand.x", "hand.y"], out)
    print(json.dumps({"steps": n_steps}))


if __name__ == "__main__":
    main()
