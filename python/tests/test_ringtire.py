"""The ringtire package: the Python Tire is ring_model's host Tire to the bit, the virtual tests
and the identification give ringsim's JSON values under ringsim's keys, errors name the key.

No tolerances: the package calls the same Rust code as ringsim and ring_direct (ring_model's
host Tire run directly on an input CSV), and every number crosses as an f64.
"""
import json
import os
import pathlib
import subprocess

import numpy as np
import pytest
import ringtire

ROOT = pathlib.Path(__file__).resolve().parents[2]
OUTPUTS = ["force.x", "force.y", "force.z", "moment.x", "moment.y", "moment.z", "contact.fz", "contact.fx",
           "contact.fy", "contact.mz", "slip.kappa", "slip.alpha", "contact.sinkage", "radius.loaded",
           "radius.rolling", "wheel.heading", "wheel.camber"]
KEYS = ["fz_contact", "fx_contact", "fy_contact", "mz_contact", "kappa", "alpha", "sinkage", "loaded_radius",
        "rolling_radius", "heading", "camber"]


def _exe(var, default):
    p = pathlib.Path(os.environ.get(var, ROOT / default))
    if not p.exists():
        pytest.fail(f"{p} not found: build first (cargo build --release) or set {var}")
    return p


def cleat_run(n=600, h=1e-3):
    """A wheel at 10 m/s, 2 % braking slip, over a 20 mm cleat 0.1 m long at x = 2 m (the
    terrain height under the wheel centre), 0.5 m above the road."""
    t = np.arange(n) * h
    x = 10.0 * t
    bump = np.where((x > 2.0) & (x < 2.1), 0.02 * np.sin(np.pi * (x - 2.0) / 0.1) ** 2, 0.0)
    return t, x, bump


def flat(out):
    return [*out["force"], *out["moment"], *[out[k] for k in KEYS]]


def test_the_python_tire_is_ring_model_bit_for_bit_on_a_cleat(tmp_path):
    t, x, bump = cleat_run()
    spin = 10.0 / 0.502 * 0.98
    csv = tmp_path / "in.csv"
    with open(csv, "w") as f:
        f.write("time,wheel.pos.x,wheel.pos.z,wheel.lin_vel.x,wheel.ang_vel.y,terrain.height\n")
        for ti, xi, bi in zip(t, x, bump):
            f.write(f"{float(ti)!r},{float(xi)!r},0.5,10.0,{spin!r},{float(bi)!r}\n")
    out = tmp_path / "out.csv"
    set_file = ROOT / "param_sets" / "rhd_315_80r22_5_corrected.toml"
    subprocess.run([str(_exe("RING_DIRECT", "target/release/ring_direct")), str(set_file), str(csv), str(out)],
                   check=True)
    direct = np.genfromtxt(out, delimiter=",", names=True)
    # the times as ring_direct reads them, the step from row k to k+1 holding row k's inputs
    times = [float(s.split(",")[0]) for s in csv.read_text().splitlines()[1:]]
    tire = ringtire.Tire(str(set_file), surface="rigid_road")
    wheel = lambda k: dict(position=[x[k], 0.0, 0.5], velocity=[10.0, 0.0, 0.0], angular_velocity=[0.0, spin, 0.0],
                           terrain_height=bump[k])
    rows = [flat(tire.initialize(**wheel(0)))]
    for k in range(len(t) - 1):
        rows.append(flat(tire.step(times[k + 1] - times[k], **wheel(k))))
    mine = np.array(rows)
    theirs = np.column_stack([direct[n.replace(".", "")] for n in OUTPUTS])
    assert mine.shape == theirs.shape
    assert np.array_equal(mine.view(np.uint64), theirs.view(np.uint64))
    # the cleat was felt
    assert np.ptp(mine[:, 2]) > 5e3


def test_snapshot_and_restore_reproduce_the_run():
    t, x, bump = cleat_run(300)
    tire = ringtire.Tire(surface="dense_sand")
    w = lambda k: dict(position=[x[k], 0.0, 0.46], velocity=[10.0, 0.0, 0.0], angular_velocity=[0.0, 19.5, 0.0])
    tire.initialize(**w(0))
    for k in range(100):
        tire.step(1e-3, **w(k))
    s = tire.snapshot()
    first = [flat(tire.step(1e-3, **w(k))) for k in range(100, 300)]
    tire.restore(s)
    again = [flat(tire.step(1e-3, **w(k))) for k in range(100, 300)]
    assert np.array_equal(np.array(first), np.array(again))
    # switching surface on the way, then back through the snapshot
    tire.restore(s)
    out = tire.step(1e-3, surface="rigid_road", **w(100))
    assert out["surface"] == "rigid_road"
    tire.restore(s)
    assert tire.info()["surface"] == "dense_sand"


def test_virtual_tests_and_identify_give_ringsims_json():
    ringsim = str(_exe("RINGSIM", "target/release/ringsim"))
    values, history = ringtire.run_test("drop")
    theirs = json.loads(subprocess.run([ringsim, "drop", "--json"], check=True, capture_output=True).stdout)
    for k, v in values.items():
        assert theirs[k] == v, k
    assert "ktot_N_per_m" in values and isinstance(history["time_s"], np.ndarray)
    ident = ringtire.identify()
    theirs = json.loads(subprocess.run([ringsim, "identify", "--json"], check=True, capture_output=True).stdout)
    run = {"scenario", "parameter_set", "surface", "load_N", "dt_s"}
    assert set(ident) == set(theirs) - run
    for k, v in ident.items():
        if isinstance(v, np.ndarray):
            assert np.array_equal(v, np.array(theirs[k], dtype=float)), k
        else:
            assert v == theirs[k] or (theirs[k] is None and not np.isfinite(v)), k
    assert set(ringtire.TESTS) >= {"drop", "cleat", "steering", "traction"}


def test_the_parameter_table():
    table = {p["key"]: p for p in ringtire.parameters()}
    assert table["kvr"]["unit"] == "N/m" and table["kvr"]["min"] == 0.0
    assert all(p["meaning"] for p in table.values())


def test_errors_raise_and_name_the_key(tmp_path):
    text = (ROOT / "param_sets" / "rhd_315_80r22_5_corrected.toml").read_text()
    bad = tmp_path / "bad.toml"
    bad.write_text(text.replace("kvr = { value = 16910.0", "kvr = { value = nan"))
    with pytest.raises(ringtire.RingTireError, match=r"bad\.toml.*kvr"):
        ringtire.Tire(str(bad))
    with pytest.raises(ringtire.RingTireError, match="surface \"mud\" is not in parameter set"):
        ringtire.Tire(surface="mud")
    with pytest.raises(ringtire.RingTireError, match="unknown virtual test `spin`"):
        ringtire.run_test("spin")
    t = ringtire.Tire()
    with pytest.raises(ringtire.RingTireError, match="position must have 3 elements"):
        t.initialize(position=[0, 0], velocity=[0, 0, 0])
    t.initialize(position=[0, 0, 0.5], velocity=[0, 0, 0])
    with pytest.raises(ringtire.RingTireError, match="non-finite input"):
        t.step(1e-3, position=[0, 0, float("nan")], velocity=[0, 0, 0])
    with pytest.raises(ringtire.RingTireError, match="step size"):
        t.step(-1.0, position=[0, 0, 0.5], velocity=[0, 0, 0])


def test_a_set_over_pressure_is_ringsims_at_a_pressure_and_refuses_outside_it():
    ringsim = str(_exe("RINGSIM", "target/release/ringsim"))
    table = str(ROOT / "param_sets" / "rhd_315_80r22_5_fe_pressures.toml")
    ident = ringtire.identify(params=table, surface="rigid_road", pressure=650e3)
    theirs = json.loads(subprocess.run([ringsim, "identify", "--params", table, "--surface", "rigid_road",
                                        "--pressure", "650kPa", "--json"], check=True, capture_output=True).stdout)
    for k, v in ident.items():
        if not isinstance(v, np.ndarray):
            assert v == theirs[k] or (theirs[k] is None and not np.isfinite(v)), k
    # the pressure matters: the carcass is stiffer at 650 kPa than at the nominal 85 psi
    assert ident["ktot_N_per_m"] > ringtire.identify(params=table, surface="rigid_road")["ktot_N_per_m"]
    with pytest.raises(ringtire.RingTireError, match="outside the set's table"):
        ringtire.Tire(table, pressure=1.5e6)
    with pytest.raises(ringtire.RingTireError, match="tabulated at one pressure"):
        ringtire.Tire(pressure=600e3)


def test_the_fmu_path_helper():
    for v in (2, 3):
        p = ringtire.fmu_path(v)
        assert p.is_file() and p.suffix == ".fmu"
    with pytest.raises(ringtire.RingTireError, match="version"):
        ringtire.fmu_path(1)
