import os
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
STUDY = ROOT / "cases" / "chuanyandong"


@pytest.fixture(scope="session")
def study():
    from compare.case import load_study
    return load_study(STUDY)


@pytest.fixture(autouse=True, scope="session")
def _private_cache(tmp_path_factory):
    # calibrations cached by one test run must not leak into another, nor into the user's cache
    os.environ.setdefault("ROCKCUT_CACHE", str(tmp_path_factory.mktemp("rockcut-cache")))


@pytest.fixture
def fake(monkeypatch, tmp_path):
    """The closed-form stand-in solver (tests/fake_solver.py) as method 'dem', with a private cache."""
    import sys

    import fake_solver
    from compare import runner
    monkeypatch.setitem(sys.modules, "fake_solver", fake_solver)
    monkeypatch.setitem(runner.METHODS, "dem", "fake_solver")
    monkeypatch.setenv("ROCKCUT_CACHE", str(tmp_path / "cache"))
    fake_solver.CALLS["calibrate"] = 0
    fake_solver.INTERRUPT_AT["step"] = None
    fake_solver.KILL_AT["step"] = None
    return fake_solver
