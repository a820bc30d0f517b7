"""demcut: a bonded-particle discrete element solver (numba) for conical-pick rock cutting.

Public API (docs/solver-api.md): Material, Pick, IndentationSetup, LinearCutSetup, calibrate,
run_indentation, run_linear_cut, RunResult, Calibration.
"""
from .params import Material, Pick, IndentationSetup, LinearCutSetup
from .result import RunResult
from .calibrate import calibrate, Calibration, table5_material, material_from_micro_properties
from .cutting import run_indentation, run_linear_cut

__version__ = "0.2.0"

__all__ = ["material_from_micro_properties", "Material", "Pick", "IndentationSetup", "LinearCutSetup", "RunResult", "Calibration",
           "calibrate", "table5_material", "run_indentation", "run_linear_cut"]
