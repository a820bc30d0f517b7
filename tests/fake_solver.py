"""A stand-in solver that honours docs/solver-api.md with closed-form physics, so that the compare
plumbing (calibration cache, result.json, history.csv, interrupt, resume) is tested without a real solver."""
from dataclasses import dataclass, field

from pathlib import Path

import numpy as np

__version__ = "test"


@dataclass(frozen=True)
class Material:
    strength_scale: float = 1.0
    young: float = 1e9
    # femcut's strength spread, which the reference case sets and compare hands to a method "fem": taken, so the
    # stand-in can run as either method, and unread (its rock is uniform)
    strength_cov: float = 0.0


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
    drop_fraction: float = 0.3
    min_chip_volume: float = 10e-9


@dataclass(frozen=True)
class LinearCutSetup:
    block_size: tuple = (0.04, 0.04, 0.02)
    depth_of_cut: float = 2e-3
    velocity: float = 1.0
    travel: float = 20e-3
    resolution: float = 2e-3
    seed: int = 0
    min_chip_volume: float = 10e-9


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


# --- mechanisms (docs/mechanisms.md), with closed-form effects of the physical sign
@dataclass(frozen=True)
class Confinement:
    confining_stress: float


@dataclass(frozen=True)
class Moisture:
    softening_coefficient: float
    saturation: float
    exponent: float = 1.0


@dataclass(frozen=True)
class Joints:
    spacing: float
    dip_deg: float = 90.0
    strike_deg: float = 0.0
    friction_angle_deg: float = 30.0
    seed: int = 0


@dataclass(frozen=True)
class Wear:
    tip_radius: float
    flat_diameter: float = 0.0


@dataclass(frozen=True)
class Rate:
    loading_rate: float
    reference_rate: float
    sensitivity: float = 0.05


MECHANISMS = {"confinement": Confinement, "moisture": Moisture, "joints": Joints, "wear": Wear, "rate": Rate}


def strength_factor(mechanisms):
    f = 1.0
    for m in mechanisms:
        if isinstance(m, Moisture):
            f *= m.softening_coefficient ** (m.exponent * m.saturation)
        elif isinstance(m, Rate):
            f *= 1.0 + m.sensitivity * np.log10(m.loading_rate / m.reference_rate)
    return f


def force_factor(mechanisms):
    """Strength factor, +3 % per MPa of confinement, joints weaken by exp(-20 mm / spacing), a blunter tip
    needs more force (sqrt of the tip radius and flat over 0.5 mm)."""
    f = strength_factor(mechanisms)
    for m in mechanisms:
        if isinstance(m, Confinement):
            f *= 1.0 + 0.03 * m.confining_stress / 1e6
        elif isinstance(m, Joints):
            f *= joint_factor(m)
        elif isinstance(m, Wear):
            f *= np.sqrt((m.tip_radius + m.flat_diameter) / 0.5e-3)
    return f


# Added for the diagnosis tests (compare/diagnose*.py): the joints' theta, and an opt-in monotone form.
# JOINTS["form"] = "legacy" (the default) keeps 1 - w exp(-20 mm / spacing), which at the default friction angle
# of 30 deg is exactly the stand-in's original joint factor. Note that it is not monotone in the joint density:
# a sparse set (spacing -> infinity) gives 0.5, a dense one more, and intact rock 1. JOINTS["form"] = "decay"
# gives 1 - w exp(-spacing / 50 mm): denser joints lower the force, and a very sparse set tends to intact rock.
# In both forms the weakening w = 0.5 (1 + (30 deg - phi) / 60 deg) grows as the joint friction angle phi falls
# (0.75 at 0 deg, 0.5 at 30 deg, 0.25 at 60 deg). A test that sets "decay" must use its own run cache: the
# form is not in a run's input hash.
JOINTS = {"form": "legacy"}


def joint_factor(m):
    w = 0.5 * (1.0 + (30.0 - m.friction_angle_deg) / 60.0)
    if JOINTS["form"] == "decay":
        return 1.0 - w * np.exp(-m.spacing / 50e-3)
    return 1.0 - w * np.exp(-20e-3 / m.spacing)


@dataclass
class LabResult:
    peak: float
    young: float
    confining_stress: float
    strain: np.ndarray
    stress: np.ndarray
    info: dict = field(default_factory=dict)


def virtual_test(material, kind, *, confining_stress=0.0, mechanisms=(), resolution, fidelity, seed=0,
                 progress=None):
    ucs = 21e6 * material.strength_scale * strength_factor(mechanisms)
    if kind == "bts":
        peak = ucs / 5.0
    elif kind == "ucs":
        peak = ucs
    else:
        peak = ucs + 5.0 * confining_stress          # k = 5: phi = 41.8 deg
    strain = np.linspace(0.0, peak / material.young, 11)
    return LabResult(peak, material.young if kind != "bts" else float("nan"), confining_stress, strain,
                     strain * material.young)


CALLS = {"calibrate": 0}
INTERRUPT_AT = {"step": None}


def calibrate(*, density, young, poisson, ucs, bts, cohesion, friction_angle_deg, resolution, fidelity, seed=0,
              progress=None, start=None, journal=None, fracture_energy=None):
    CALLS["calibrate"] += 1
    # a model whose UCS comes out 3 % high: the report must show the miss
    return Calibration(Material(1.0, young), {"ucs": 1.03 * ucs, "bts": bts, "young": young},
                       [{"trial": 1}], "fake")


def _history(n, travel, scale):
    d = np.linspace(0.0, travel, n)
    phase = (d / 2e-3) % 1.0
    fc = scale * (400.0 + 1200.0 * phase)
    return d, fc


# a "killed" linear cut: at this step it writes its checkpoint (as the solvers do every few minutes) and raises
# Killed, which is not a KeyboardInterrupt, so nothing else is written (as when a worker process dies)
KILL_AT = {"step": None}
RESUMED_FROM = {"step": None}


class Killed(Exception):
    pass


def run_linear_cut(material, pick, setup, *, mechanisms=(), out_dir=None, progress=None, resume=False, elastic=False):
    n = 1001
    d, fc = _history(n, setup.travel, material.strength_scale * force_factor(mechanisms))
    stop = n
    interrupted = False
    ckpt = Path(out_dir) / "checkpoint.npz" if out_dir else None
    held = np.load(ckpt) if resume and ckpt and ckpt.is_file() else None
    RESUMED_FROM["step"] = int(held["step"]) if held is not None and "step" in held.files else None
    if KILL_AT["step"] is not None and ckpt is not None:
        np.savez(ckpt, key=np.array("fake"), step=KILL_AT["step"])
        raise Killed
    if INTERRUPT_AT["step"] is not None and not resume:
        stop, interrupted = INTERRUPT_AT["step"], True
    if progress:
        progress(stop, n, d[stop - 1], fc[stop - 1], 0.1)
    s = slice(0, stop)
    return RunResult(d[s], fc[s], 0.9 * fc[s], np.zeros(stop), 21e-9 * d[s] / 1e-3, np.arange(stop),
                     np.zeros(stop, int), 1234, 10 * stop, 0.5, interrupted, {"dt": 1e-8})


def run_indentation(material, pick, setup, *, mechanisms=(), out_dir=None, progress=None, resume=False, elastic=False):
    d = np.arange(0.0, setup.max_depth + 1e-12, 0.01e-3)  # 0.01 mm samples, like the solvers
    f = np.where(d < 2e-3, 1e6 * d, 100.0) * force_factor(mechanisms)
    z = np.zeros_like(d)
    return RunResult(d, f, z, z, np.where(d < 2e-3, 0.0, 1e-7), z.astype(int), z.astype(int), 99, 2000, 0.2)
