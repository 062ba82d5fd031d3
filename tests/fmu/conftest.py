"""Shared fixtures of the FMU tests (run after packaging: see fmu/build_and_test.sh).

Paths (environment variables override the defaults, relative to the repository root):
  RING_FMU         target/fmu/RigidRingTire.fmu   the packaged tire FMU
  RING_FMU3        target/fmu/RigidRingTire3.fmu  the same tire as an FMI 3.0 FMU
  PASSTHROUGH_FMU  target/fmu/PassThrough.fmu     the pass-through FMU (benchmark floor)
  RING_DIRECT      target/release/ring_direct     ring_model run directly (no FMI)
  TIRE_SET_FMU     target/fmu/RigidRingTireSet.fmu  the packaged tire-set FMU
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


@pytest.fixture(scope="session")
def fmu_path():
    return _path("RING_FMU", "target/fmu/RigidRingTire.fmu")


@pytest.fixture(scope="session")
def fmu3_path():
    return _path("RING_FMU3", "target/fmu/RigidRingTire3.fmu")


@pytest.fixture(scope="session")
def unzipdir3(fmu3_path):
    yield from _extracted(fmu3_path, "ring_fmu3_pytest_")


@pytest.fixture(scope="session")
def md3(unzipdir3):
    import fmpy
    return fmpy.read_model_description(unzipdir3)


@pytest.fixture(scope="session")
def direct_exe():
    return _path("RING_DIRECT", "target/release/ring_direct")


def _extracted(path, prefix):
    """Unpack an FMU into a fresh folder, yield it, remove it."""
    import fmpy
    d = tempfile.mkdtemp(prefix=prefix)
    fmpy.extract(str(path), d)
    yield d
    shutil.rmtree(d, ignore_errors=True)


@pytest.fixture(scope="session")
def unzipdir(fmu_path):
    yield from _extracted(fmu_path, "ring_fmu_pytest_")


@pytest.fixture(scope="session")
def md(unzipdir):
    import fmpy
    return fmpy.read_model_description(unzipdir)


@pytest.fixture(scope="session")
def set_fmu_path():
    return _path("TIRE_SET_FMU", "target/fmu/RigidRingTireSet.fmu")


@pytest.fixture(scope="session")
def set3_fmu_path():
    return _path("TIRE_SET_FMU3", "target/fmu/RigidRingTireSet3.fmu")


@pytest.fixture(scope="session")
def set3_unzipdir(set3_fmu_path):
    yield from _extracted(set3_fmu_path, "tire_set3_pytest_")


@pytest.fixture(scope="session")
def set3_md(set3_unzipdir):
    import fmpy
    return fmpy.read_model_description(set3_unzipdir)


@pytest.fixture(scope="session")
def set_direct_exe():
    return _path("TIRE_SET_DIRECT", "target/release/tire_set_direct")


@pytest.fixture(scope="session")
def set_unzipdir(set_fmu_path):
    yield from _extracted(set_fmu_path, "tire_set_pytest_")


@pytest.fixture(scope="session")
def set_md(set_unzipdir):
    import fmpy
    return fmpy.read_model_description(set_unzipdir)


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
