"""RunResult: what run_indentation / run_linear_cut return (docs/solver-api.md)."""
from dataclasses import dataclass, field

import numpy as np


@dataclass
class RunResult:
    displacement: np.ndarray
    force_cutting: np.ndarray
    force_normal: np.ndarray
    force_side: np.ndarray
    cut_volume: np.ndarray
    cracks_tensile: np.ndarray
    cracks_shear: np.ndarray
    n_bodies: int
    steps: int
    wall_s: float
    interrupted: bool = False
    info: dict = field(default_factory=dict)
