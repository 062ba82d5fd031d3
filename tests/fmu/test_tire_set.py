"""The RigidRingTireSet FMU (wheels on one shared deformable terrain) and the single tire's own
deformable terrain, driven by fmpy: validation, two wheels in line against ring_model run
directly (bit for bit: the same inputs, the same step sizes, so the same floating-point
operations), rollback of the rut, out-of-range wheels and bad height maps.
"""
import pathlib
import subprocess

import numpy as np
import pytest
import fmpy
from fmpy.fmi2 import FMU2Slave
from fmpy.fmi1 import FMICallException

G, H = 9.80665, 1e-3
SET = "rhd_315_80r22_5_corrected"
W, V, C, I_W = 18911.0, 5.0, 40e3, 10.0  # load per wheel N, speed m/s, damper N s/m, spin inertia kg m^2
Z0 = 0.546 - W / 802.1806e3 - (W + 72.0 * G) / 16910e3  # static height on rigid road
DRIVEN = ["pos.x", "pos.z", "lin_vel.x", "lin_vel.z", "ang_vel.y"]
OUT = ["force.x", "force.y", "force.z", "moment.x", "moment.y", "moment.z", "contact.fz", "contact.fx",
       "contact.fy", "contact.mz", "slip.kappa", "slip.alpha", "contact.sinkage", "radius.loaded",
       "radius.rolling", "heading", "camber", "contact.rut_depth", "contact.length", "contact.max_pressure"]


def slave(unzipdir, md, name, log=None, wheels=2, strings=None):
    s = FMU2Slave(guid=md.guid, unzipDirectory=unzipdir, modelIdentifier="RigidRingTireSet", instanceName=name)
    s.instantiate(callbacks=log.callbacks if log else None)
    v = {x.name: x.valueReference for x in md.modelVariables}
    s.setupExperiment(startTime=0.0)
    s.setInteger([v["wheel_count"]], [wheels])
    for k, x in (strings or {}).items():
        s.setString([v[k]], [x])
    return s, v


class Towed:
    """Wheels towed at V along +x on one track, `gap` m apart, each carrying W through a vertical
    mass W/g with a damper to ground and spinning freely; height and spin are integrated from the
    FMU's force and moment (symplectic Euler at the communication step)."""

    def __init__(self, v, n, gap):
        self.x0 = [(n - 1 - i) * gap for i in range(n)]
        self.z, self.vz, self.spin = [Z0] * n, [0.0] * n, [V / 0.502] * n
        self.vin = [v[f"wheel[{i}].{c}"] for i in range(n) for c in DRIVEN]
        self.vout = [v[f"wheel[{i}].{c}"] for i in range(n) for c in OUT]
        self.fz_my = [(v[f"wheel[{i}].force.z"], v[f"wheel[{i}].moment.y"]) for i in range(n)]

    def inputs(self, t):
        return [x for i in range(len(self.z)) for x in
                (self.x0[i] + V * t, self.z[i], V, self.vz[i], self.spin[i])]

    def run(self, s, k0, n, rows=None):
        out = []
        for k in range(k0, k0 + n):
            t, t1 = k * H, (k + 1) * H
            x = self.inputs(t)
            if rows is not None:
                rows.append([t] + x)
            s.setReal(self.vin, x)
            s.doStep(t, t1 - t)  # the step size the direct run takes from its table
            out.append(s.getReal(self.vout))
            for i, (rz, rm) in enumerate(self.fz_my):
                fz, my = s.getReal([rz, rm])
                self.vz[i] += H * (fz - W - C * self.vz[i]) / (W / G)
                self.z[i] += H * self.vz[i]
                self.spin[i] += H * my / I_W
        return out


def test_fmpy_validate_reports_no_problems(set_fmu_path, set_md):
    from fmpy.validation import validate_fmu
    assert validate_fmu(str(set_fmu_path)) == []
    names = [x.name for x in set_md.modelVariables]
    assert set_md.coSimulation.modelIdentifier == "RigidRingTireSet"
    assert {"wheel[0].pos.x", "wheel[11].force.z", "wheel[3].contact.rut_depth", "terrain.tiles"} <= set(names)


def test_two_wheels_in_line_equal_ring_model_bit_for_bit(set_unzipdir, set_md, set_direct_exe, tmp_path):
    s, v = slave(set_unzipdir, set_md, "inline")
    towed = Towed(v, 2, 3.5)
    s.enterInitializationMode()
    s.setReal(towed.vin, towed.inputs(0.0))
    s.exitInitializationMode()
    rows = []
    fmu = [s.getReal(towed.vout)] + towed.run(s, 0, 2000, rows)
    rows.append([2000 * H] + towed.inputs(2000 * H))
    s.terminate()
    s.freeInstance()
    csv = tmp_path / "inputs.csv"
    header = ["time"] + [f"wheel[{i}].{c}" for i in range(2) for c in DRIVEN]
    csv.write_text(",".join(header) + "\n" + "".join(",".join(repr(float(x)) for x in r) + "\n" for r in rows))
    out = tmp_path / "direct.csv"
    subprocess.run([str(set_direct_exe), str(pathlib.Path(set_unzipdir) / "resources/param_sets" / f"{SET}.toml"),
                    str(csv), str(out), "--wheels", "2", "--soil", "dense_sand"], check=True)
    lines = out.read_text().splitlines()
    assert lines[0].split(",")[1:] == [f"wheel[{i}].{c}" for i in range(2) for c in OUT]
    direct = np.array([[float(x) for x in l.split(",")[1:]] for l in lines[1:]])
    fmu = np.array(fmu)
    assert fmu.shape == direct.shape
    diff = np.flatnonzero(fmu.view(np.uint64) != direct.view(np.uint64))
    assert diff.size == 0, f"first difference at row {diff[0] // fmu.shape[1]}, column {diff[0] % fmu.shape[1]}"
    col = {f"wheel[{i}].{c}": k for k, (i, c) in enumerate((i, c) for i in range(2) for c in OUT)}
    late = fmu[1400:]  # the rear wheel has run 0.7 s in the front wheel's rut
    m = lambda name: late[:, col[name]].mean()
    front, rear = m("wheel[0].contact.sinkage"), m("wheel[1].contact.sinkage")
    rut0, rut1 = m("wheel[0].contact.rut_depth"), m("wheel[1].contact.rut_depth")
    r0, r1 = -m("wheel[0].force.x"), -m("wheel[1].force.x")
    print(f"two wheels in line through fmpy = ring_model direct bit for bit ({len(fmu) - 1} steps); "
          f"front: sinkage {front * 1e3:.1f} mm, rut {rut0 * 1e3:.1f} mm, resistance {r0:.0f} N; "
          f"rear: {rear * 1e3:.1f} mm below the undisturbed surface, {(rear - rut0) * 1e3:.1f} mm into the front's rut, "
          f"rut {rut1 * 1e3:.1f} mm, resistance {r1:.0f} N")
    assert rear - rut0 < 0.7 * front and rut1 > rut0 and r1 < 0.9 * r0


def test_fmi3_set_validates_and_equals_the_fmi2_set_bit_for_bit(set_unzipdir, set_md, set3_fmu_path, set3_unzipdir, set3_md):
    """RigidRingTireSet3.fmu (the same binary through FMI 3.0, the x/y/z runs as Float64 arrays):
    fmpy validation clean, and the two wheels in line give the 2.0 FMU's outputs to the bit."""
    from fmpy.validation import validate_fmu
    from fmpy.fmi3 import FMU3Slave
    assert validate_fmu(str(set3_fmu_path)) == []
    assert set3_md.fmiVersion == "3.0"
    s, v = slave(set_unzipdir, set_md, "set2")
    towed = Towed(v, 2, 3.5)
    s.enterInitializationMode()
    s.setReal(towed.vin, towed.inputs(0.0))
    s.exitInitializationMode()
    two = [s.getReal(towed.vout)] + towed.run(s, 0, 600)
    s.terminate()
    s.freeInstance()

    v3 = {x.name: x for x in set3_md.modelVariables}
    size = lambda name: int(np.prod(v3[name].shape)) if v3[name].shape else 1
    s3 = FMU3Slave(guid=set3_md.guid, unzipDirectory=set3_unzipdir, modelIdentifier="RigidRingTireSet", instanceName="set3")
    s3.instantiate()
    s3.setInt32([v3["wheel_count"].valueReference], [2])
    ins = [f"wheel[{i}].{a}" for i in range(2) for a in ("pos", "lin_vel", "ang_vel")]
    outs = [f"wheel[{i}].{a}" for i in range(2) for a in ["force", "moment"] + OUT[6:]]
    vin, vout = [v3[n].valueReference for n in ins], [v3[n].valueReference for n in outs]
    n_out = sum(size(n) for n in outs)
    z, vz, spin = [Z0] * 2, [0.0] * 2, [V / 0.502] * 2
    x0 = [3.5, 0.0]

    def arrays(t):
        return [x for i in range(2) for x in (x0[i] + V * t, 0.0, z[i], V, 0.0, vz[i], 0.0, spin[i], 0.0)]

    s3.enterInitializationMode(startTime=0.0)
    s3.setFloat64(vin, arrays(0.0))
    s3.exitInitializationMode()
    three = [s3.getFloat64(vout, nValues=n_out)]
    for k in range(600):
        t, t1 = k * H, (k + 1) * H
        s3.setFloat64(vin, arrays(t))
        s3.doStep(t, t1 - t)
        o = s3.getFloat64(vout, nValues=n_out)
        three.append(o)
        per = n_out // 2
        for i in range(2):
            fz, my = o[i * per + 2], o[i * per + 4]
            vz[i] += H * (fz - W - C * vz[i]) / (W / G)
            z[i] += H * vz[i]
            spin[i] += H * my / I_W
    s3.terminate()
    s3.freeInstance()
    two, three = np.array(two), np.array(three)
    assert two.shape == three.shape == (601, 2 * len(OUT))
    assert np.array_equal(two.view(np.uint64), three.view(np.uint64))


def test_rollback_reproduces_the_rut_bit_for_bit(set_unzipdir, set_md):
    s, v = slave(set_unzipdir, set_md, "rollback")
    towed = Towed(v, 2, 3.0)
    s.enterInitializationMode()
    s.setReal(towed.vin, towed.inputs(0.0))
    s.exitInitializationMode()
    towed.run(s, 0, 300)
    state = s.getFMUstate()
    keep = (list(towed.z), list(towed.vz), list(towed.spin))
    first = towed.run(s, 300, 200)
    blob = s.serializeFMUstate(s.getFMUstate())
    s.setFMUstate(state)
    towed.z, towed.vz, towed.spin = (list(x) for x in keep)
    assert np.array_equal(np.array(towed.run(s, 300, 200)), np.array(first))
    assert s.serializeFMUstate(s.getFMUstate()) == blob  # the terrain's cells too
    s.freeFMUstate(state)
    s.freeInstance()


def test_bad_wheel_count_and_height_map_are_errors_with_a_reason(set_unzipdir, set_md, log, tmp_path):
    s, v = slave(set_unzipdir, set_md, "bad", log)
    with pytest.raises(FMICallException) as e:
        s.setInteger([v["wheel_count"]], [13])
    assert e.value.status == 3
    assert any("wheel_count = 13 is above its maximum 12" in m[3] for m in log.take())
    bad = tmp_path / "map.csv"
    bad.write_text("x0_m,y0_m,spacing_m,nx,ny\n0,0,1,3,2\n0,0.1,0.2\n0,0.1\n")
    s.reset()
    s.setString([v["terrain_height_map"]], [str(bad)])
    s.setupExperiment(startTime=0.0)
    s.enterInitializationMode()
    with pytest.raises(FMICallException):
        s.exitInitializationMode()
    assert any(str(bad) in m[3] and "nx = 3" in m[3] and m[1] == 3 for m in log.take())
    s.freeInstance()


def test_single_tire_on_its_own_deformable_terrain(unzipdir, md):
    v = {x.name: x.valueReference for x in md.modelVariables}
    s = FMU2Slave(guid=md.guid, unzipDirectory=unzipdir, modelIdentifier="RigidRingTire", instanceName="soil")
    s.instantiate()
    s.setupExperiment(startTime=0.0)
    s.setString([v["terrain_soil"], v["surface"]], ["dense_sand", "deformable"])
    s.enterInitializationMode()
    ins = [v[n] for n in ("wheel.pos.z", "wheel.lin_vel.x", "wheel.ang_vel.y", "wheel.pos.x")]
    s.setReal(ins, [Z0 - 0.03, V, V / 0.502, 0.0])
    s.exitInitializationMode()
    for k in range(300):
        s.setReal(ins, [Z0 - 0.03, V, V / 0.502, V * k * H])
        s.doStep(k * H, H)
    sink, rut = s.getReal([v["contact.sinkage"], v["contact.rut_depth"]])
    print(f"single tire on its own dense sand: sinkage {sink * 1e3:.1f} mm, rut {rut * 1e3:.1f} mm")
    assert sink > 0.01 and rut > 0.005
    s.freeInstance()
