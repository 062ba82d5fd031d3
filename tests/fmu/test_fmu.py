"""The RigidRingTire FMU driven by fmpy: validation, static load, equality with ring_model run
directly, communication-step convergence, several instances, reset and FMU state, misuse.

Tolerances: the FMU is a shell over ring_model, so against the direct run only floating-point
noise is allowed (1e-9 of each channel's peak; the only source is time arithmetic in the step
size). The static load follows from the set's springs in series (0.5 %). 1 ms vs 0.1 ms
communication steps differ by the zero-order hold of the inputs (1 %).
"""
import pathlib
import subprocess
import tomllib

import numpy as np
import pytest
import fmpy
from fmpy.fmi2 import FMU2Slave, fmi2LastSuccessfulTime
from fmpy.fmi1 import FMICallException

INPUTS = ["wheel.pos.x", "wheel.pos.y", "wheel.pos.z", "wheel.rot.e0", "wheel.rot.e1", "wheel.rot.e2",
          "wheel.rot.e3", "wheel.lin_vel.x", "wheel.lin_vel.y", "wheel.lin_vel.z", "wheel.ang_vel.x",
          "wheel.ang_vel.y", "wheel.ang_vel.z", "terrain.height", "terrain.normal.x", "terrain.normal.y",
          "terrain.normal.z", "terrain.mu_scale"]
OUTPUTS = ["force.x", "force.y", "force.z", "moment.x", "moment.y", "moment.z", "contact.fz", "contact.fx",
           "contact.fy", "contact.mz", "slip.kappa", "slip.alpha", "contact.sinkage", "radius.loaded",
           "radius.rolling", "wheel.heading", "wheel.camber"]
FORCES = ["force.x", "force.y", "force.z"]
SET = "rhd_315_80r22_5_corrected"
G = 9.80665


def set_values(unzipdir, name=SET):
    """Static load and the springs of a set, SI, read from the FMU's resources."""
    d = tomllib.loads((pathlib.Path(unzipdir) / "resources" / "param_sets" / f"{name}.toml").read_text())
    f = {"kN/m": 1e3, "kN": 1e3, "m": 1.0, "kg": 1.0}
    q = lambda e: (e["value"][0] if isinstance(e["value"], list) else e["value"]) * f[e["unit"]]
    t = d["tire"]
    return dict(load=q(d["set"]["loads"]), r0=q(t["r0"]), kbz=q(t["kbz"]), kvr=q(t["kvr"]), mb=q(t["mb"]))


def static_height(s):
    # the sidewall kbz carries the wheel load W, the residual spring kvr carries W + m_b g
    return s["r0"] - s["load"] / s["kbz"] - (s["load"] + s["mb"] * G) / s["kvr"]


def rolling(t, z0, k=0):
    """Rolling at 10+2k m/s, braking slip building up over 0.1 s, heading swinging by ±0.02 rad
    (slip angle), bouncing 4 mm at 4+k Hz. Positions are integrals of the velocities."""
    t = np.asarray(t, float)
    v, w0, amp, rr = 10.0 + 2 * k, 2 * np.pi * (4 + k), 0.004, 0.502
    spin = v / rr * (1 - 0.05 * (1 - np.exp(-t / 0.1)))
    psi = 0.02 * np.sin(3 * t)
    cols = {
        "wheel.pos.x": v * t, "wheel.pos.z": z0 + amp * np.sin(w0 * t),
        "wheel.rot.e0": np.cos(psi / 2), "wheel.rot.e3": np.sin(psi / 2),
        "wheel.lin_vel.x": np.full_like(t, v), "wheel.lin_vel.z": amp * w0 * np.cos(w0 * t),
        "wheel.ang_vel.x": -spin * np.sin(psi), "wheel.ang_vel.y": spin * np.cos(psi),
        "wheel.ang_vel.z": 0.06 * np.cos(3 * t),
    }
    return cols


def table(t, cols):
    arr = np.zeros(len(t), dtype=[("time", float)] + [(n, float) for n in cols])
    arr["time"] = t
    for n, v in cols.items():
        arr[n] = v
    return arr


def write_csv(path, arr):
    names = arr.dtype.names
    with open(path, "w") as f:
        f.write(",".join(names) + "\n")
        for row in arr:
            f.write(",".join(repr(float(x)) for x in row) + "\n")


def max_rel(a, b, names, floor=1e-9):
    """Largest |a-b| relative to the channel's peak |b| (floored), and the channel."""
    worst = (0.0, None)
    for n in names:
        scale = max(np.max(np.abs(b[n])), floor)
        e = float(np.max(np.abs(np.asarray(a[n]) - np.asarray(b[n]))) / scale)
        if e > worst[0]:
            worst = (e, n)
    return worst


def test_fmpy_validate_reports_no_problems(fmu_path):
    from fmpy.validation import validate_fmu
    assert validate_fmu(str(fmu_path)) == []
    import sys
    cli = pathlib.Path(sys.executable).parent / "fmpy"  # the console script next to this Python
    out = subprocess.run([str(cli), "validate", str(fmu_path)], capture_output=True, text=True)
    assert "No problems found" in out.stdout, out.stdout + out.stderr


def test_model_description_matches_the_interface(md):
    v = {x.name: x for x in md.modelVariables}
    assert md.guid.startswith("{") and len(md.guid) == 38
    assert md.coSimulation.modelIdentifier == "RigidRingTire"
    assert md.coSimulation.canHandleVariableCommunicationStepSize
    assert md.coSimulation.canGetAndSetFMUstate and md.coSimulation.canSerializeFMUstate
    assert not md.coSimulation.canBeInstantiatedOnlyOncePerProcess
    assert [x.name for x in md.modelVariables if x.causality == "input"] == INPUTS + ["terrain.surface"]
    assert [u.variable.name for u in md.outputs] == OUTPUTS + ["contact.in_contact", "surface.active",
                                                      "contact.rut_depth", "contact.length", "contact.max_pressure"]
    assert v["force.z"].unit == "N" and v["moment.y"].unit == "N.m" and v["wheel.lin_vel.x"].unit == "m/s"
    assert v["internal_step"].start == "0.0005" and v["parameter_set"].start == SET
    assert {u.name for u in md.unitDefinitions} >= {"m", "s", "N", "N.m", "rad", "rad/s", "m/s"}


def test_static_load_gives_the_sets_static_value(unzipdir):
    s = set_values(unzipdir)
    t = np.arange(201) * 1e-3
    inp = table(t, {"wheel.pos.z": np.full_like(t, static_height(s))})
    r = fmpy.simulate_fmu(unzipdir, stop_time=0.2, output_interval=1e-3, input=inp,
                          output=["force.z", "contact.fz", "tire.static_load"])
    fz = r["force.z"]
    assert np.all(np.abs(fz - s["load"]) / s["load"] < 0.005), (fz.min(), fz.max(), s["load"])
    assert abs(r["contact.fz"][-1] - (s["load"] + s["mb"] * G)) / s["load"] < 0.005
    print(f"static: force.z = {fz[-1]:.6f} N, set load {s['load']} N, rel. error {abs(fz[-1] - s['load']) / s['load']:.2e}")


def test_fmu_equals_ring_model_run_directly(unzipdir, direct_exe, tmp_path):
    s = set_values(unzipdir)
    h, stop = 1e-3, 0.5
    t = np.arange(round(stop / h) + 1) * h
    inp = table(t, rolling(t, static_height(s)))
    csv = tmp_path / "inputs.csv"
    write_csv(csv, inp)
    # fmpy simulate with the input CSV (read back through fmpy's own reader)
    r = fmpy.simulate_fmu(unzipdir, stop_time=stop, output_interval=h, input=fmpy.util.read_csv(str(csv)),
                          output=OUTPUTS, start_values={"internal_step": 5e-4})
    out = tmp_path / "direct.csv"
    subprocess.run([str(direct_exe), str(pathlib.Path(unzipdir) / "resources/param_sets" / f"{SET}.toml"),
                    str(csv), str(out), "--internal-step", "5e-4"], check=True)
    d = np.genfromtxt(out, delimiter=",", names=True, deletechars="")
    assert len(d) == len(r) and np.allclose(d["time"], r["time"], rtol=0, atol=1e-12)
    e, ch = max_rel(r, d, OUTPUTS)
    print(f"FMU (fmpy) vs ring_model direct: max relative difference {e:.3e} ({ch})")
    assert e <= 1e-9, (e, ch)
    assert r["force.x"].min() < -2000 and abs(r["force.y"]).max() > 1000  # braking and cornering


def test_communication_step_1ms_vs_01ms_within_1_percent(unzipdir, tmp_path):
    s = set_values(unzipdir)
    stop = 0.5
    t = np.arange(round(stop / 1e-4) + 1) * 1e-4
    inp = table(t, rolling(t, static_height(s), k=2))
    res = {h: fmpy.simulate_fmu(unzipdir, stop_time=stop, output_interval=h, input=inp, output=FORCES) for h in (1e-3, 1e-4)}
    fine = res[1e-4][::10]
    assert np.allclose(fine["time"], res[1e-3]["time"], atol=1e-9)
    e, ch = max_rel(res[1e-3], fine, FORCES, floor=1.0)
    print(f"1 ms vs 0.1 ms: max force difference {100 * e:.3f} % of the channel's peak ({ch})")
    assert e < 0.01


def slave(unzipdir, md, name, log=None):
    s = FMU2Slave(guid=md.guid, unzipDirectory=unzipdir, modelIdentifier="RigidRingTire", instanceName=name)
    s.instantiate(callbacks=log.callbacks if log else None)
    return s


def vrs(md, names):
    v = {x.name: x.valueReference for x in md.modelVariables}
    return [v[n] for n in names]


def drive(s, md, cols, i0, n, h=1e-3):
    """Step n times from step i0, inputs from the column functions; forces after every step."""
    vin, vout = vrs(md, list(cols(0.0).keys())), vrs(md, OUTPUTS)
    out = []
    for i in range(i0, i0 + n):
        t = i * h
        s.setReal(vin, [float(x) for x in cols(t).values()])
        s.doStep(t, h)
        out.append(s.getReal(vout))
    return np.array(out)


def start(s, md, cols):
    s.setupExperiment(startTime=0.0)
    s.enterInitializationMode()
    s.setReal(vrs(md, list(cols(0.0).keys())), [float(x) for x in cols(0.0).values()])
    s.exitInitializationMode()


def test_four_instances_match_one_instance_each(unzipdir, md):
    z0 = static_height(set_values(unzipdir))
    cols = [lambda t, k=k: rolling(t, z0, k) for k in range(4)]
    single = []
    for k in range(4):
        s = slave(unzipdir, md, f"single{k}")
        start(s, md, cols[k])
        single.append(drive(s, md, cols[k], 0, 200))
        s.terminate()
        s.freeInstance()
    slaves = [slave(unzipdir, md, f"wheel{k}") for k in range(4)]
    for k, s in enumerate(slaves):
        start(s, md, cols[k])
    together = [[] for _ in range(4)]
    for i in range(200):
        for k, s in enumerate(slaves):
            together[k].append(drive(s, md, cols[k], i, 1)[0])
    for k in range(4):
        assert np.array_equal(np.array(together[k]), single[k]), k
    assert not np.array_equal(single[0], single[3])
    for s in slaves:
        s.terminate()
        s.freeInstance()


def test_reset_and_fmu_state_reproduce_outputs_bit_for_bit(unzipdir, md):
    z0 = static_height(set_values(unzipdir))
    cols = lambda t: rolling(t, z0, 1)
    s = slave(unzipdir, md, "state")
    start(s, md, cols)
    first = drive(s, md, cols, 0, 200)
    s.reset()
    start(s, md, cols)
    assert np.array_equal(drive(s, md, cols, 0, 200), first)
    s.reset()
    start(s, md, cols)
    head = drive(s, md, cols, 0, 100)
    state = s.getFMUstate()
    tail = drive(s, md, cols, 100, 100)
    assert np.array_equal(np.vstack([head, tail]), first)
    s.setFMUstate(state)
    assert np.array_equal(drive(s, md, cols, 100, 100), tail)
    blob = s.serializeFMUstate(state)
    other = slave(unzipdir, md, "other")
    restored = other.deSerializeFMUstate(blob)
    other.setFMUstate(restored)
    assert np.array_equal(drive(other, md, cols, 100, 100), tail)
    assert other.serializeFMUstate(restored) == blob
    s.freeFMUstate(state)
    other.freeFMUstate(restored)
    other.freeInstance()
    s.freeInstance()


def test_misuse_returns_errors_with_messages_and_the_process_goes_on(unzipdir, md, log, tmp_path):
    z0 = static_height(set_values(unzipdir))
    cols = lambda t: rolling(t, z0, 0)

    def good():
        s = slave(unzipdir, md, "good")
        start(s, md, cols)
        r = drive(s, md, cols, 0, 50)
        s.freeInstance()
        return r

    reference = good()

    def expect(status, f, *args):
        with pytest.raises(FMICallException) as e:
            f(*args)
        assert e.value.status == status
        return log.take()

    def said(msgs, text, status=None):
        return any(text in m[3] and (status is None or m[1] == status) for m in msgs)

    # wrong GUID → NULL, logged
    bad = FMU2Slave(guid="{00000000-0000-0000-0000-000000000000}", unzipDirectory=unzipdir,
                    modelIdentifier="RigidRingTire", instanceName="bad")
    with pytest.raises(Exception, match="Failed to instantiate"):
        bad.instantiate(callbacks=log.callbacks)
    assert said(log.take(), "wrong GUID", 3)
    bad.freeLibrary()

    s = slave(unzipdir, md, "misuse", log)
    # doStep before initialization
    m = expect(3, s.doStep, 0.0, 1e-3)
    assert said(m, "illegal call sequence", 3) and m[0][0] == "misuse" and m[0][2] == "logStatusError"
    s.reset()
    start(s, md, cols)
    assert np.array_equal(drive(s, md, cols, 0, 50), reference)
    # zero and negative steps
    for h in (0.0, -1e-3):
        assert said(expect(3, s.doStep, 0.05, h), "must be a positive finite number", 3)
        s.reset()
        start(s, md, cols)
        drive(s, md, cols, 0, 50)
    # NaN input: discard, last successful time, roll back
    state = s.getFMUstate()
    s.setReal(vrs(md, ["wheel.pos.z"]), [float("nan")])
    m = expect(2, s.doStep, 0.05, 1e-3)
    assert said(m, "wheel.pos.z", 2)
    assert s.getRealStatus(fmi2LastSuccessfulTime) == pytest.approx(0.05, abs=1e-12)
    s.setFMUstate(state)
    s.freeFMUstate(state)
    drive(s, md, cols, 50, 10)
    # missing and malformed parameter files
    broken = tmp_path / "broken.toml"
    broken.write_text("[set]\nname = 'x'\nloads = { value = [18.9], unit = 'kN' }\n[tire]\nr0 = { value = 0.5, unit = 'furlong' }\n")
    for path, text in [("/no/such/file.toml", "cannot read"), (str(broken), "furlong")]:
        s.reset()
        s.setString(vrs(md, ["parameter_file"]), [path])
        s.setupExperiment(startTime=0.0)
        s.enterInitializationMode()
        m = expect(3, s.exitInitializationMode)
        assert said(m, text, 3) and said(m, path), m
    s.reset()
    start(s, md, cols)
    assert np.array_equal(drive(s, md, cols, 0, 50), reference)
    # unsupported functions fail with a reason
    assert said(expect(3, s.getRealOutputDerivatives, vrs(md, ["force.x"]), [1]), "maxOutputDerivativeOrder")
    s.freeInstance()
    assert np.array_equal(good(), reference)
