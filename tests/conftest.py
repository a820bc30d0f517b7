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
