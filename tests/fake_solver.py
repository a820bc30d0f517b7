"""A stand-in solver that honours docs/solver-api.md with closed-form physics, so that the compare
plumbing (calibration cache, result.json, history.csv, interrupt, resume) is tested without a real solver."""
from dataclasses import dataclass, field

import numpy as np

__version__ = "test"


@dataclass(frozen=True)
class Material:
    strength_scale: float = 1.0
    young: float = 1e9


@dataclass(frozen=True)
class Pick:
    tip_angle_deg: float = 80.0
    tip_radius: float = 0.5e-3
    friction: float = 0.2


@dataclass(frozen=True)
class IndentationSetup:
    specimen_size: tuple = (0.06, 0.06, 0.06)
    edge_distance: float = 9e-3
    max_depth: float = 4e-3
    velocity: float = 0.5
    resolution: float = 2e-3
    model_region: tuple = None
    seed: int = 0


@dataclass(frozen=True)
class LinearCutSetup:
    block_size: tuple = (0.04, 0.04, 0.02)
    depth_of_cut: float = 2e-3
    velocity: float = 1.0
    travel: float = 20e-3
    resolution: float = 2e-3
    seed: int = 0


@dataclass
class Calibration:
    material: Material
    achieved: dict
    iterations: list = field(default_factory=list)
    notes: str = ""
    wall_s: float = 0.0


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


CALLS = {"calibrate": 0}
INTERRUPT_AT = {"step": None}


def calibrate(*, density, young, poisson, ucs, bts, cohesion, friction_angle_deg, resolution, fidelity, seed=0,
              progress=None, start=None):
    CALLS["calibrate"] += 1
    # a model whose UCS comes out 3 % high: the report must show the miss
    return Calibration(Material(1.0, young), {"ucs": 1.03 * ucs, "bts": bts, "young": young},
                       [{"trial": 1}], "fake")


def _history(n, travel, scale):
    d = np.linspace(0.0, travel, n)
    phase = (d / 2e-3) % 1.0
    fc = scale * (400.0 + 1200.0 * phase)
    return d, fc


def run_linear_cut(material, pick, setup, *, out_dir=None, progress=None, resume=False, elastic=False):
    n = 1001
    d, fc = _history(n, setup.travel, material.strength_scale)
    stop = n
    interrupted = False
    if INTERRUPT_AT["step"] is not None and not resume:
        stop, interrupted = INTERRUPT_AT["step"], True
    if progress:
        progress(stop, n, d[stop - 1], fc[stop - 1], 0.1)
    s = slice(0, stop)
    return RunResult(d[s], fc[s], 0.9 * fc[s], np.zeros(stop), 21e-9 * d[s] / 1e-3, np.arange(stop),
                     np.zeros(stop, int), 1234, 10 * stop, 0.5, interrupted, {"dt": 1e-8})


def run_indentation(material, pick, setup, *, out_dir=None, progress=None, resume=False, elastic=False):
    d = np.arange(0.0, setup.max_depth + 1e-12, 0.01e-3)  # 0.01 mm samples, like the solvers
    f = np.where(d < 2e-3, 1e6 * d, 100.0)
    z = np.zeros_like(d)
    return RunResult(d, f, z, z, np.where(d < 2e-3, 0.0, 1e-7), z.astype(int), z.astype(int), 99, 2000, 0.2)
