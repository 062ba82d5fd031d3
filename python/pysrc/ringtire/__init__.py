"""The off-road rigid ring truck tire model (J. Slade, 2009) from Python.

``Tire`` steps one tire with the wheel centre's kinematics in the global frame (ISO 8855: x
forward, y left, z up), the same host interface the FMU runs; ``identify()`` and
``run_test()`` are ringsim's virtual tests, their values under ringsim's ``--json`` keys;
``parameters()`` is the parameter table; ``fmu_path()`` finds the FMUs shipped in the package.
Errors raise ``RingTireError`` (a ``ValueError``) with ring_model's message, which names the
file, section, key and value where there is one.
"""
import pathlib

import numpy as np

from ._ringtire import TESTS, RingTireError, Snapshot
from ._ringtire import Tire as _Tire
from ._ringtire import identify as _identify
from ._ringtire import parameters as _parameters
from ._ringtire import run_test as _run_test

__all__ = ["Tire", "Snapshot", "RingTireError", "TESTS", "identify", "run_test", "parameters", "fmu_path"]


def _arrays(d):
    return {k: np.asarray(v, dtype=float) if isinstance(v, list) else v for k, v in d.items()}


class Tire:
    """One tire on the surfaces of a parameter set.

    ``Tire(params="", surface="rigid_road", load=None, internal_step=5e-4, pressure=None)``:
    ``params`` is a built-in set's name or a ``.toml`` file ("" for the default set), ``load``
    the static load the set's tables are interpolated at, N (None: the nominal load),
    ``pressure`` the inflation pressure of a set tabulated over pressure, Pa (None: its nominal
    pressure; outside the table, or for a set at one pressure: RingTireError).

    ``initialize(...)`` puts the belt in its steady state; ``step(dt, ...)`` advances by dt s
    with the inputs held. Both take the wheel centre's ``position`` (m), ``velocity`` (m/s),
    orientation ``quaternion`` [w, x, y, z] (body y = spin axis), ``angular_velocity`` (rad/s),
    the terrain's ``terrain_height`` (m), ``terrain_normal`` and ``mu_scale`` and optionally a
    ``surface`` to switch to, and return the force and moment of the tire on the wheel at its
    centre (global, N and N m, NumPy arrays) and the diagnostics (contact forces in the wheel's
    C frame, slips, sinkage, radii, heading, camber).
    """

    def __init__(self, params="", surface="rigid_road", load=None, internal_step=5e-4, pressure=None):
        self._t = _Tire(str(params), surface, load, internal_step, pressure)

    def info(self):
        return self._t.info()

    def initialize(self, position, velocity, **kw):
        return _arrays(self._t.initialize(_list(position), _list(velocity), **_lists(kw)))

    def step(self, dt, position, velocity, **kw):
        return _arrays(self._t.step(float(dt), _list(position), _list(velocity), **_lists(kw)))

    def snapshot(self):
        return self._t.snapshot()

    def restore(self, snapshot):
        self._t.restore(snapshot)


def _list(v):
    return [float(x) for x in np.asarray(v, dtype=float).ravel()]


def _lists(kw):
    return {k: (_list(v) if k in ("quaternion", "angular_velocity", "terrain_normal") else v) for k, v in kw.items()}


def parameters():
    """The parameter table: a list of dictionaries (key, symbol, unit, role, scope, min, max,
    default, meaning)."""
    return _parameters()


def identify(params="", surface=None, load=None, dt=1e-3, pressure=None):
    """The thesis's identification on the rigid road and every soil of the set (or ``surface``),
    at ``pressure`` (Pa) for a set over pressure: a dictionary with ringsim's ``identify --json``
    keys (identified values, ``set_<key>`` the set's, lists as NumPy arrays)."""
    return _arrays(_identify(str(params), surface, load, dt, pressure))


def run_test(name, params="", surface=None, load=None, dt=1e-3, speed=None, pressure=None):
    """One virtual test by its ringsim name (``TESTS``): ``(values, history)``, the values under
    ringsim's ``--json`` keys, the history's columns (names with units) as NumPy arrays."""
    values, history = _run_test(name, str(params), surface, load, dt, speed, pressure)
    return _arrays(values), {k: np.asarray(v, dtype=float) for k, v in history.items()}


def fmu_path(version=2):
    """The path of the FMU shipped in this package: ``RigidRingTire.fmu`` (FMI 2.0) or
    ``RigidRingTire3.fmu`` (``version=3``)."""
    name = {2: "RigidRingTire.fmu", 3: "RigidRingTire3.fmu"}.get(version)
    if name is None:
        raise RingTireError(f"fmu_path: version = {version!r}: this package ships FMI 2 and 3")
    p = pathlib.Path(__file__).with_name("fmu") / name
    if not p.is_file():
        raise FileNotFoundError(f"{p}: not in this build of ringtire (the wheel is built after the FMUs are packaged)")
    return p
