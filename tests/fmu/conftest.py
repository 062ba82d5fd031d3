"""Shared fixtures of the FMU tests (run after packaging: see fmu/build_and_test.sh).

Paths (environment variables override the defaults, relative to the repository root):
  RING_FMU         target/fmu/RigidRingTire.fmu   the packaged tire FMU
  RING_FMU3        target/fmu/RigidRingTire3.fmu  the same tire as an FMI 3.0 FMU
  PASSTHROUGH_FMU  target/fmu/PassThrough.fmu     the pass-through FMU (benchmark floor)
  RING_DIRECT      target/release/ring_direct     ring_model run directly (no FMI)
  TIRE_SET_FMU     target/fmu/RigidRingTireSet.fmu  the packaged tire-set FMU
  TIRE_SET_FMU3    target/fmu/RigidRingTireSet3.fmu the same tire set as an FMI 3.0 FMU
  TIRE_SET_DIRECT  target/release/tire_set_direct   its wheels run directly on one terrain
"""
import ctypes
import os
import pathlib
import shutil
import tempfile

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]


def _path(var, default):
    p = pathlib.Path(os.environ.get(var, ROOT / default))
    if not p.exists():
        pytest.fail(f"{p} not found: build and package first (bash fmu/build_and_test.sh) or set {var}")
    return p


def _extracted(path, prefix):
    """Unpack an FMU into a fresh folder, yield it, remove it."""
    import fmpy
    d = tempfile.mkdtemp(prefix=prefix)
    fmpy.extract(str(path), d)
    yield d
    shutil.rmtree(d, ignore_errors=True)


def _fmu_fixtures(path_name, unzip_name, md_name, var, default):
    """The session fixtures of one packaged FMU: its path, the folder it is unpacked into and
    its model description, under the names the tests use."""

    @pytest.fixture(scope="session", name=path_name)
    def path():
        return _path(var, default)

    @pytest.fixture(scope="session", name=unzip_name)
    def unzipdir(request):
        yield from _extracted(request.getfixturevalue(path_name), f"{unzip_name}_pytest_")

    @pytest.fixture(scope="session", name=md_name)
    def md(request):
        import fmpy
        return fmpy.read_model_description(request.getfixturevalue(unzip_name))

    return path, unzipdir, md


fmu_fixtures = _fmu_fixtures("fmu_path", "unzipdir", "md", "RING_FMU", "target/fmu/RigidRingTire.fmu")
fmu3_fixtures = _fmu_fixtures("fmu3_path", "unzipdir3", "md3", "RING_FMU3", "target/fmu/RigidRingTire3.fmu")
set_fixtures = _fmu_fixtures("set_fmu_path", "set_unzipdir", "set_md", "TIRE_SET_FMU", "target/fmu/RigidRingTireSet.fmu")
set3_fixtures = _fmu_fixtures("set3_fmu_path", "set3_unzipdir", "set3_md", "TIRE_SET_FMU3",
                              "target/fmu/RigidRingTireSet3.fmu")
# pytest finds fixtures among the module's names
(fmu_path, unzipdir, md), (fmu3_path, unzipdir3, md3) = fmu_fixtures, fmu3_fixtures
(set_fmu_path, set_unzipdir, set_md), (set3_fmu_path, set3_unzipdir, set3_md) = set_fixtures, set3_fixtures


@pytest.fixture(scope="session")
def direct_exe():
    return _path("RING_DIRECT", "target/release/ring_direct")


@pytest.fixture(scope="session")
def set_direct_exe():
    return _path("TIRE_SET_DIRECT", "target/release/tire_set_direct")


class Log:
    """fmi2CallbackFunctions whose logger records (instance, status, category, message)."""

    def __init__(self):
        from fmpy import calloc, free
        from fmpy.fmi2 import (fmi2CallbackFunctions, fmi2CallbackLoggerTYPE,
                               fmi2CallbackAllocateMemoryTYPE, fmi2CallbackFreeMemoryTYPE)
        self.messages = []

        def logger(env, name, status, category, message):
            text = message.decode("utf-8", "replace").replace("%%", "%")
            self.messages.append((name.decode(), status, category.decode(), text))

        self._logger = fmi2CallbackLoggerTYPE(logger)  # keep the ctypes callback alive
        self.callbacks = fmi2CallbackFunctions()
        self.callbacks.logger = self._logger
        self.callbacks.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
        self.callbacks.freeMemory = fmi2CallbackFreeMemoryTYPE(free)

    def take(self):
        m, self.messages = self.messages, []
        return m


@pytest.fixture
def log():
    return Log()
