"""demcut: a bonded-particle discrete element solver (numba) for conical-pick rock cutting.

Public API (docs/solver-api.md): Material, Pick, IndentationSetup, LinearCutSetup, calibrate,
run_indentation, run_linear_cut, RunResult, Calibration.
"""
from .params import Material, Pick, IndentationSetup, LinearCutSetup
from .result import RunResult
from .calibrate import calibrate, Calibration, table5_material
from .cutting import run_indentation, run_linear_cut

__all__ = ["Material", "Pick", "IndentationSetup", "LinearCutSetup", "RunResult", "Calibration",
           "calibrate", "table5_material", "run_indentation", "run_linear_cut"]
