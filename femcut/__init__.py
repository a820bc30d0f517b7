"""femcut: continuum-damage finite elements with element erosion for conical-pick rock cutting.

Linear tets (scikit-fem mesh, basis, lumped mass), a two-variable damage law (Rankine tension,
Drucker-Prager shear, crack-band exponential softening), explicit central differences in numba kernels,
penalty contact with a rigid conical pick. The public names follow docs/solver-api.md.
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

from .calibrate import Calibration, calibrate
from .cutting import RunResult, run_indentation, run_linear_cut
from .virtual_tests import LabResult, virtual_test
from .mechanisms import MECHANISMS, Confinement, Joints, Moisture, Rate, Wear
from .material import Material, fracture_energy_estimate
from .setups import IndentationSetup, LinearCutSetup, Pick

__version__ = "0.2.0"

__all__ = ["MECHANISMS", "Calibration", "Confinement", "IndentationSetup", "Joints", "LabResult", "LinearCutSetup",
           "Material", "Moisture", "Pick", "Rate", "RunResult", "Wear", "calibrate", "fracture_energy_estimate",
           "run_indentation", "run_linear_cut", "virtual_test"]
