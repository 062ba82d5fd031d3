"""Helpers shared by the FMU examples: find and open the RigidRingTire FMU with fmpy's FMU2Slave."""
import os
import pathlib
import shutil
import tempfile

import fmpy
from fmpy.fmi2 import FMU2Slave

ROOT = pathlib.Path(__file__).resolve().parents[1]
G = 9.80665
INPUTS = ["wheel.pos.x", "wheel.pos.y", "wheel.pos.z", "wheel.rot.e0", "wheel.rot.e1", "wheel.rot.e2", "wheel.rot.e3",
          "wheel.lin_vel.x", "wheel.lin_vel.y", "wheel.lin_vel.z", "wheel.ang_vel.x", "wheel.ang_vel.y", "wheel.ang_vel.z",
          "terrain.height", "terrain.normal.x", "terrain.normal.y", "terrain.normal.z", "terrain.mu_scale"]
OUTPUTS = ["force.x", "force.y", "force.z", "moment.x", "moment.y", "moment.z", "contact.fz", "contact.fx",
           "contact.fy", "contact.mz", "slip.kappa", "slip.alpha", "contact.sinkage", "radius.loaded",
           "radius.rolling"]


def fmu_path():
    p = pathlib.Path(os.environ.get("RING_FMU", ROOT / "target/fmu/RigidRingTire.fmu"))
    if not p.exists():
        raise SystemExit(f"{p} not found: package it first (bash fmu/build_and_test.sh, or "
                         "cargo build --release -p ring_fmu && target/release/package), or set RING_FMU")
    return p


class Tire:
    """One RigidRingTire instance stepped by hand: inputs as a dict, outputs as a dict."""

    def __init__(self, unzipdir, md, name, parameters=None, inputs=None):
        self.md = md
        self.vr = {v.name: v.valueReference for v in md.modelVariables}
        self.s = FMU2Slave(guid=md.guid, unzipDirectory=unzipdir, modelIdentifier="RigidRingTire", instanceName=name)
        self.s.instantiate()
        self.s.setupExperiment(startTime=0.0)
        for k, v in (parameters or {}).items():
            if isinstance(v, str):
                self.s.setString([self.vr[k]], [v])
            else:
                self.s.setReal([self.vr[k]], [float(v)])
        self.s.enterInitializationMode()
        self.set(inputs or {})
        self.s.exitInitializationMode()
        self._out = [self.vr[n] for n in OUTPUTS]

    def set(self, inputs):
        reals = {k: v for k, v in inputs.items() if k != "terrain.surface"}
        if reals:
            self.s.setReal([self.vr[k] for k in reals], [float(v) for v in reals.values()])
        if "terrain.surface" in inputs:
            self.s.setInteger([self.vr["terrain.surface"]], [int(inputs["terrain.surface"])])

    def get(self):
        return dict(zip(OUTPUTS, self.s.getReal(self._out)))

    def real(self, name):
        return self.s.getReal([self.vr[name]])[0]

    def step(self, t, h, inputs):
        self.set(inputs)
        self.s.doStep(t, h)
        return self.get()

    def close(self):
        self.s.terminate()
        self.s.freeInstance()


def open_fmu():
    d = tempfile.mkdtemp(prefix="ring_fmu_example_")
    fmpy.extract(str(fmu_path()), d)
    return d, fmpy.read_model_description(d)


def cleanup(d):
    shutil.rmtree(d, ignore_errors=True)


def static_tire_height(load, r0=0.546, kbz=802.1806e3, kvr=16910e3, mb=72.0):
    """Wheel-centre height of the corrected set's tire at rest on rigid road under `load`."""
    return r0 - load / kbz - (load + mb * G) / kvr


def write_csv(path, rows):
    path.parent.mkdir(parents=True, exist_ok=True)
    names = list(rows[0].keys())
    with open(path, "w") as f:
        f.write(",".join(names) + "\n")
        for r in rows:
            f.write(",".join(f"{r[n]:.9g}" for n in names) + "\n")
