"""The RigidRingTire FMU as FMI 3.0 (RigidRingTire3.fmu, the same binary as the 2.0 FMU) driven
by fmpy: validation, simulation, bit-identical outputs to FMI 2.0, FMU state, a discarded step.

No tolerance anywhere: both standards run the same model on the same variable slots, so the
same inputs give the same outputs to the bit.
"""
import numpy as np
import pytest
import fmpy
from fmpy.fmi3 import FMU3Slave
from fmpy.fmi1 import FMICallException

from test_fmu import INPUTS, OUTPUTS, drive, rolling, set_values, slave, start, static_height

# the 3.0 variables over the 2.0 scalars, in the same slot order
INPUTS3 = ["wheel.pos", "wheel.rot", "wheel.lin_vel", "wheel.ang_vel", "terrain.height", "terrain.normal",
           "terrain.mu_scale"]
OUTPUTS3 = ["force", "moment"] + OUTPUTS[6:]


def test_fmpy_validate_reports_no_problems(fmu3_path):
    from fmpy.validation import validate_fmu
    assert validate_fmu(str(fmu3_path)) == []


def test_model_description_has_arrays_and_the_independent_time(md3):
    assert md3.fmiVersion == "3.0"
    v = {x.name: x for x in md3.modelVariables}
    assert v["time"].causality == "independent"
    assert [d.start for d in v["wheel.pos"].dimensions] == [3]
    assert [d.start for d in v["wheel.rot"].dimensions] == [4]
    assert v["force"].causality == "output" and v["force"].unit == "N"
    assert v["terrain.surface"].type == "Int32"
    assert md3.coSimulation.canGetAndSetFMUstate


def test_fmpy_simulates_the_fmu_as_it_simulates_the_2_0_fmu(fmu3_path, fmu_path, unzipdir):
    z0 = static_height(set_values(unzipdir))
    spin = 10.0 / 0.502
    opts = dict(stop_time=0.2, step_size=1e-3, output_interval=1e-3)
    r3 = fmpy.simulate_fmu(str(fmu3_path), **opts, output=["force", "contact.fz"],
                           start_values={"wheel.pos": [0.0, 0.0, z0], "wheel.lin_vel": [10.0, 0.0, 0.0],
                                         "wheel.ang_vel": [0.0, spin, 0.0]})
    r2 = fmpy.simulate_fmu(str(fmu_path), **opts, output=["force.x", "force.y", "force.z", "contact.fz"],
                           start_values={"wheel.pos.z": z0, "wheel.lin_vel.x": 10.0, "wheel.ang_vel.y": spin})
    f3 = np.array([list(x) for x in r3["force"]])
    f2 = np.column_stack([r2["force.x"], r2["force.y"], r2["force.z"]])
    assert len(r3) == 201 and np.all(np.isfinite(f3))
    assert np.array_equal(f3, f2) and np.array_equal(r3["contact.fz"], r2["contact.fz"])
    # the static load carried (0.5 %: the set's springs in series)
    load = set_values(unzipdir)["load"]
    assert abs(f3[-1, 2] - load) < 0.005 * load


def slave3(unzipdir3, md3, name):
    s = FMU3Slave(guid=md3.guid, unzipDirectory=unzipdir3, modelIdentifier="RigidRingTire", instanceName=name)
    s.instantiate()
    return s


def vrs3(md3, names):
    v = {x.name: x.valueReference for x in md3.modelVariables}
    return [v[n] for n in names]


def full_inputs(md, cols, t):
    """All 18 Real inputs in table order: the start values, overwritten by the columns at t."""
    v = {x.name: x for x in md.modelVariables}
    c = cols(t)
    return [float(c[n]) if n in c else float(v[n].start) for n in INPUTS]


def drive3(s, md, md3, cols, i0, n, h=1e-3):
    vin, vout = vrs3(md3, INPUTS3), vrs3(md3, OUTPUTS3)
    out = []
    for i in range(i0, i0 + n):
        t = i * h
        s.setFloat64(vin, full_inputs(md, cols, t))
        s.doStep(t, h)
        out.append(s.getFloat64(vout, nValues=len(OUTPUTS)))
    return np.array(out)


def start3(s, md, md3, cols):
    s.enterInitializationMode(startTime=0.0)
    s.setFloat64(vrs3(md3, INPUTS3), full_inputs(md, cols, 0.0))
    s.exitInitializationMode()


def test_fmi2_and_fmi3_outputs_are_bit_identical(unzipdir, md, unzipdir3, md3):
    z0 = static_height(set_values(unzipdir))
    cols = lambda t: rolling(t, z0, 2)
    a = slave(unzipdir, md, "v2")
    start(a, md, cols)
    two = drive(a, md, cols, 0, 300)
    b = slave3(unzipdir3, md3, "v3")
    start3(b, md, md3, cols)
    three = drive3(b, md, md3, cols, 0, 300)
    assert two.shape == three.shape == (300, len(OUTPUTS))
    assert np.array_equal(two.view(np.uint64), three.view(np.uint64))
    assert np.max(two[:, 2]) > 10e3
    for s in (a, b):
        s.terminate()
        s.freeInstance()


def test_fmu_state_and_a_discarded_step(unzipdir, md, unzipdir3, md3):
    z0 = static_height(set_values(unzipdir))
    cols = lambda t: rolling(t, z0, 1)
    s = slave3(unzipdir3, md3, "state")
    start3(s, md, md3, cols)
    drive3(s, md, md3, cols, 0, 100)
    state = s.getFMUState()
    blob = s.serializeFMUState(state)
    tail = drive3(s, md, md3, cols, 100, 100)
    s.setFMUState(state)
    assert np.array_equal(drive3(s, md, md3, cols, 100, 100), tail)
    other = slave3(unzipdir3, md3, "other")
    restored = other.deserializeFMUState(blob)
    other.setFMUState(restored)
    assert np.array_equal(drive3(other, md, md3, cols, 100, 100), tail)
    # a NaN wheel height is discarded: nothing changes, and the run goes on from there
    s.setFMUState(state)
    bad = full_inputs(md, cols, 0.1)
    bad[2] = float("nan")
    s.setFloat64(vrs3(md3, INPUTS3), bad)
    before = s.getFloat64(vrs3(md3, OUTPUTS3), nValues=len(OUTPUTS))
    with pytest.raises(FMICallException) as e:
        s.doStep(0.1, 1e-3)
    assert e.value.status == 2  # fmi3Discard
    assert s.getFloat64(vrs3(md3, OUTPUTS3), nValues=len(OUTPUTS)) == before
    assert np.array_equal(drive3(s, md, md3, cols, 100, 100), tail)
    s.freeFMUState(state)
    other.freeFMUState(restored)
    for x in (s, other):
        x.terminate()
        x.freeInstance()
