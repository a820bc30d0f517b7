"""Inputs of the two cutting tests (frozen dataclasses, SI, field names fixed by docs/solver-api.md)."""
from __future__ import annotations

import dataclasses

from .debris import check_friction

FRAGMENTS_THROUGH = ("nodes", "faces")  # femcut.fragments.THROUGH


def _check_fragments_through(setup):
    if setup.fragments_through not in FRAGMENTS_THROUGH:
        raise ValueError(f"{type(setup).__name__}.fragments_through = {setup.fragments_through!r} must be one of "
                         f"{', '.join(FRAGMENTS_THROUGH)}")
    check_friction(type(setup).__name__, setup.debris_friction)


@dataclasses.dataclass(frozen=True)
class Pick:
    tip_angle_deg: float = 80.0
    tip_radius: float = 0.5e-3       # not in the paper; about its 0.5 mm block size
    friction: float = 0.2            # Coulomb, pick on rock


@dataclasses.dataclass(frozen=True)
class IndentationSetup:
    specimen_size: tuple = (0.06, 0.06, 0.06)
    edge_distance: float = 9e-3      # indentation point to the near vertical free face (x = 0)
    max_depth: float = 4e-3
    velocity: float = 0.5
    resolution: float = 1e-3         # element size in the fine zone
    model_region: tuple | None = None  # (x, y, z) extent of the modelled region; None = the whole cube
    seed: int = 0
    # femcut extras
    fine_half_width: float = 8e-3    # fine mesh within this of the indentation point in x and y
    fine_depth: float = 9e-3         # and this deep below the top face
    growth: float = 1.3              # element-size ratio between neighbours outside the fine zone
    # A finer zone under the tip (None: off): elements bisected to this size within tip_half_width of the
    # pick's axis in x and y and as deep below the top face (mesh.refined_near). Its small elements get the
    # mass that keeps the time step of `resolution` (selective mass scaling, Simulation).
    tip_resolution: float | None = None
    tip_half_width: float = 3e-3
    damping: float = 0.05            # Cundall local damping (quasi-static-ish single cycle)
    mass_scaling: float = 1.0        # density factor s (dt grows by sqrt(s)); KE fraction is reported
    drop_fraction: float = 0.3       # after the first chip the run stops once the force falls below (1 - this) x peak
    min_chip_volume: float = 10e-9   # a detached piece of at least this (10 mm3, about a 2.2 mm cube) is a chip; smaller ones are debris
    stop_after_drop: bool = True
    penalty_scale: float = 0.8       # contact stiffness per node = scale * m_node / dt^2
    snapshots: int = 4
    fragments_through: str = "nodes"  # what joins two elements of one piece: a shared node or a shared face (fragments.py)
    # Eroded rock: None deletes it (the default); a friction coefficient keeps it as free masses in contact
    # with the pick, the rock and each other, with that grain friction (debris.py)
    debris_friction: float | None = None

    def __post_init__(self):
        _check_fragments_through(self)


@dataclasses.dataclass(frozen=True)
class LinearCutSetup:
    block_size: tuple = (0.04, 0.04, 0.02)
    depth_of_cut: float = 2e-3
    velocity: float = 1.0
    travel: float = 20e-3
    resolution: float = 1e-3
    seed: int = 0
    # femcut extras
    fine_half_width: float = 4.5e-3  # fine mesh |y - centre| below this (chips reach about 2 x the cut depth)
    fine_depth: float = 4e-3         # fine mesh this deep below the top face (2 x the cut depth)
    start_clearance: float = 0.5e-3  # pick surface starts this far in front of the front face
    growth: float = 1.5              # fast coarsening: a tensor grid carries fine lines through the block
    damping: float = 0.02            # Cundall local damping; dynamic test, kept small
    mass_scaling: float = 1.0
    penalty_scale: float = 0.8
    snapshots: int = 4
    min_chip_volume: float = 10e-9   # as for the indentation: pieces below this are debris, not chips
    fragments_through: str = "nodes"  # as for the indentation
    debris_friction: float | None = None  # as for the indentation

    def __post_init__(self):
        _check_fragments_through(self)
