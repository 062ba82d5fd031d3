"""Helpers shared by the FMU examples: find and open the RigidRingTire and RigidRingTireSet FMUs
with fmpy's FMU2Slave."""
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


def instantiate(unzipdir, md, model, name, parameters):
    """An instance of `model` with its parameters set (each by its declared type), in
    initialization mode; the slave and the value references by name."""
    vr = {v.name: v.valueReference for v in md.modelVariables}
    kind = {v.name: v.type for v in md.modelVariables}
    s = FMU2Slave(guid=md.guid, unzipDirectory=unzipdir, modelIdentifier=model, instanceName=name)
    s.instantiate()
    s.setupExperiment(startTime=0.0)
    for k, v in (parameters or {}).items():
        if kind[k] == "String":
            s.setString([vr[k]], [v])
        elif kind[k] == "Integer":
            s.setInteger([vr[k]], [int(v)])
        else:
            s.setReal([vr[k]], [float(v)])
    s.enterInitializationMode()
    return s, vr


class Stepped:
    """An instance stepped by hand: `set` the inputs, step, `get` the outputs."""

    def step(self, t, h, inputs):
        self.set(inputs)
        self.s.doStep(t, h)
        return self.get()

    def close(self):
        self.s.terminate()
        self.s.freeInstance()


class Tire(Stepped):
    """One RigidRingTire instance stepped by hand: inputs as a dict, outputs as a dict."""

    def __init__(self, unzipdir, md, name, parameters=None, inputs=None):
        self.md = md
        self.s, self.vr = instantiate(unzipdir, md, "RigidRingTire", name, parameters)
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


def _open(path, prefix):
    d = tempfile.mkdtemp(prefix=prefix)
    fmpy.extract(str(path), d)
    return d, fmpy.read_model_description(d)


def open_fmu():
    return _open(fmu_path(), "ring_fmu_example_")


def cleanup(d):
    shutil.rmtree(d, ignore_errors=True)


def _shipped_set(unzipdir, name):
    import tomllib
    path = pathlib.Path(unzipdir) / "resources" / "param_sets" / f"{name}.toml"
    if not path.is_file():
        shipped = sorted(p.stem for p in path.parent.glob("*.toml"))
        raise SystemExit(f"the FMU ships no set {name} (it has {', '.join(shipped)})")
    with open(path, "rb") as f:
        return tomllib.load(f)


def set_surfaces(unzipdir, name):
    """The surfaces of the shipped set `name`, in file order (the `terrain.surface` indices)."""
    return list(_shipped_set(unzipdir, name)["surface"])


def check_pressure(unzipdir, name, pressure):
    """Refuses, as the FMU would at initialization, an inflation pressure (Pa; 0: the nominal)
    outside the shipped set's table or for a set tabulated at one pressure."""
    if not pressure:
        return
    table = _shipped_set(unzipdir, name)["set"].get("pressures")
    if table is None:
        raise SystemExit(f"set {name} is tabulated at one pressure: give no --pressure")
    unit = {"Pa": 1.0, "kPa": 1e3, "MPa": 1e6, "bar": 1e5, "psi": 6894.757293168}[table["unit"]]
    lo, hi = min(table["value"]) * unit, max(table["value"]) * unit
    if not lo <= pressure <= hi:
        raise SystemExit(f"--pressure {pressure:g} Pa is outside set {name}'s table, {lo / 1e3:.1f}-{hi / 1e3:.1f} kPa")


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


def set_fmu_path():
    p = pathlib.Path(os.environ.get("TIRE_SET_FMU", ROOT / "target/fmu/RigidRingTireSet.fmu"))
    if not p.exists():
        raise SystemExit(f"{p} not found: package it first (bash fmu/build_and_test.sh, or "
                         "cargo build --release -p tire_set_fmu && target/release/package_tire_set), or set TIRE_SET_FMU")
    return p


class TireSet(Stepped):
    """One RigidRingTireSet instance (wheels on one deformable terrain) stepped by hand: inputs
    and outputs per wheel as dicts of the single tire's names (`pos.x`, `force.z`,
    `contact.sinkage`, `contact.rut_depth`, `terrain.surface`, ...)."""

    OUTPUTS = ["force.x", "force.z", "moment.y", "contact.sinkage", "contact.rut_depth", "contact.length",
               "contact.max_pressure", "slip.kappa"]

    def __init__(self, unzipdir, md, name, wheels, parameters=None, inputs=None):
        self.s, self.vr = instantiate(unzipdir, md, "RigidRingTireSet", name, dict(parameters or {}, wheel_count=wheels))
        self.set(inputs or [{}] * wheels)
        self.s.exitInitializationMode()
        self._out = [self.vr[f"wheel[{i}].{n}"] for i in range(wheels) for n in self.OUTPUTS]
        self.wheels = wheels

    def set(self, inputs):
        reals, ints = {}, {}
        for i, w in enumerate(inputs):
            for k, v in w.items():
                (ints if k == "terrain.surface" else reals)[self.vr[f"wheel[{i}].{k}"]] = v
        if reals:
            self.s.setReal(list(reals), [float(v) for v in reals.values()])
        if ints:
            self.s.setInteger(list(ints), [int(v) for v in ints.values()])

    def get(self):
        o = self.s.getReal(self._out)
        k = len(self.OUTPUTS)
        return [dict(zip(self.OUTPUTS, o[i * k:(i + 1) * k])) for i in range(self.wheels)]


def open_set_fmu():
    return _open(set_fmu_path(), "tire_set_example_")
