"""femcut: continuum-damage finite elements with element erosion for conical-pick rock cutting.

Linear tets (scikit-fem mesh, basis, lumped mass), a two-variable damage law (Rankine tension,
Drucker-Prager shear, crack-band exponential softening), explicit central differences in numba kernels,
penalty contact with a rigid conical pick. The public names follow docs/solver-api.md.
"""
from .calibrate import Calibration, calibrate
from .cutting import RunResult, run_indentation, run_linear_cut
from .material import Material, fracture_energy_estimate
from .setups import IndentationSetup, LinearCutSetup, Pick

__all__ = ["Calibration", "IndentationSetup", "LinearCutSetup", "Material", "Pick", "RunResult", "calibrate",
           "fracture_energy_estimate", "run_indentation", "run_linear_cut"]
