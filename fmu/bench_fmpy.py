"""Per-step cost of driving an FMU through fmpy's FMU2Slave: setReal(18 inputs) + doStep(1 ms)
+ getReal(17 outputs), for the tire FMU and the pass-through FMU (same shell, no model), whose
cost is the host floor.

    .venv/bin/python fmu/bench_fmpy.py [RigidRingTire.fmu] [PassThrough.fmu]

Defaults: $RING_FMU / $PASSTHROUGH_FMU, else target/fmu/*.fmu. Best of 5 runs of 20000 steps.
"""
import os
import pathlib
import shutil
import sys
import tempfile
import time

import fmpy
from fmpy.fmi2 import FMU2Slave

ROOT = pathlib.Path(__file__).resolve().parents[1]


def per_step(path, inputs, outputs, values, n=20000, runs=5):
    d = tempfile.mkdtemp(prefix="fmu_bench_")
    try:
        fmpy.extract(str(path), d)
        md = fmpy.read_model_description(d)
        vr = {v.name: v.valueReference for v in md.modelVariables}
        s = FMU2Slave(guid=md.guid, unzipDirectory=d, modelIdentifier=md.coSimulation.modelIdentifier, instanceName="bench")
        s.instantiate()
        s.setupExperiment(startTime=0.0)
        s.enterInitializationMode()
        vin, vout = [vr[n] for n in inputs], [vr[n] for n in outputs]
        s.setReal(vin, values)
        s.exitInitializationMode()
        h, t, best = 1e-3, 0.0, float("inf")
        for _ in range(runs):
            t0 = time.perf_counter()
            for _ in range(n):
                s.setReal(vin, values)
                s.doStep(t, h)
                s.getReal(vout)
                t += h
            best = min(best, (time.perf_counter() - t0) / n)
        s.terminate()
        s.freeInstance()
        return best
    finally:
        shutil.rmtree(d, ignore_errors=True)


def main():
    tire = pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else os.environ.get("RING_FMU", ROOT / "target/fmu/RigidRingTire.fmu"))
    pt = pathlib.Path(sys.argv[2] if len(sys.argv) > 2 else os.environ.get("PASSTHROUGH_FMU", ROOT / "target/fmu/PassThrough.fmu"))
    tin = ["wheel.pos.x", "wheel.pos.y", "wheel.pos.z", "wheel.rot.e0", "wheel.rot.e1", "wheel.rot.e2", "wheel.rot.e3",
           "wheel.lin_vel.x", "wheel.lin_vel.y", "wheel.lin_vel.z", "wheel.ang_vel.x", "wheel.ang_vel.y", "wheel.ang_vel.z",
           "terrain.height", "terrain.normal.x", "terrain.normal.y", "terrain.normal.z", "terrain.mu_scale"]
    tout = ["force.x", "force.y", "force.z", "moment.x", "moment.y", "moment.z", "contact.fz", "contact.fx", "contact.fy",
            "contact.mz", "slip.kappa", "slip.alpha", "contact.sinkage", "radius.loaded", "radius.rolling",
            "wheel.heading", "wheel.camber"]
    # a wheel rolling at 10 m/s with 5 % brake slip at its static height (the position is held:
    # the cost of a step does not depend on it)
    z = 0.546 - 18911 / 802180.6 - (18911 + 72 * 9.80665) / 16910000
    values = [0, 0, z, 1, 0, 0, 0, 10, 0, 0, 0, 10 / 0.502 * 0.95, 0, 0, 0, 0, 1, 1]
    a = per_step(tire, tin, tout, values)
    b = per_step(pt, [f"u[{i}]" for i in range(1, 19)], [f"y[{i}]" for i in range(1, 18)], values)
    print(f"fmpy FMU2Slave, setReal(18) + doStep(1 ms) + getReal(17), best of 5 x 20000 steps:")
    print(f"  RigidRingTire: {a * 1e6:7.2f} us/step")
    print(f"  PassThrough:   {b * 1e6:7.2f} us/step (host floor)")
    print(f"  ratio:         {a / b:7.3f}")


if __name__ == "__main__":
    main()
