"""demcut: a bonded-particle discrete element solver (numba) for conical-pick rock cutting.

Public API (docs/solver-api.md): Material, Pick, IndentationSetup, LinearCutSetup, calibrate,
run_indentation, run_linear_cut, RunResult, Calibration; MECHANISMS and virtual_test
(docs/mechanisms.md).
"""
import os as _os

import numba as _numba

# Threading layer: OpenMP first. The kernels launch two or three short parallel loops per time step, and
# TBB's launch cost was measured to eat most of the second thread (YADE workload, 2 threads: 8.8e6
# particle-steps/s with TBB, 10.2e6 with OpenMP; 1 thread 5.5e6 either way). TBB or the workqueue are
# used where OpenMP is missing. The environment (NUMBA_THREADING_LAYER[_PRIORITY]) still decides if set.
if not any(k in _os.environ for k in ("NUMBA_THREADING_LAYER", "NUMBA_THREADING_LAYER_PRIORITY")):
    _numba.config.THREADING_LAYER_PRIORITY = ["omp", "tbb", "workqueue"]

from pathlib import Path as _Path

from ._kernel_cache import purge_stale as _purge_stale

# before any kernel is loaded: numba's cache does not see changes in the files a kernel inlines
_purge_stale(_Path(__file__).parent)

from .params import Material, Pick, IndentationSetup, LinearCutSetup
from .result import RunResult
from .calibrate import calibrate, Calibration, table5_material, material_from_micro_properties, start_material
from .cutting import run_indentation, run_linear_cut
from .mechanisms import MECHANISMS, Confinement, Moisture, Joints, Wear, Rate
from .virtual_tests import virtual_test, LabResult

__version__ = "0.2.0"

__all__ = ["material_from_micro_properties", "start_material", "Material", "Pick", "IndentationSetup", "LinearCutSetup", "RunResult", "Calibration",
           "calibrate", "table5_material", "run_indentation", "run_linear_cut", "MECHANISMS", "Confinement",
           "Moisture", "Joints", "Wear", "Rate", "virtual_test", "LabResult"]
