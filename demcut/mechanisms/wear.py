"""Wear: the pick's tip as its geometry. The tip is a sphere of radius `tip_radius` tangent to the
cone (half-angle alpha); a worn flat of diameter `flat_diameter` > 0 truncates the pick with a plane
normal to its axis where the pick's section is that wide (on the sphere if D/2 < r_t cos(alpha), else
on the cone). The tip radius replaces the Pick's.

The contact geometry (walls.pick_distance) reads the flat from the packed pick geometry vector:
[sin alpha, cos alpha, r_t, friction, s_f, rho_f], s_f the flat's axial position relative to the tip
sphere's centre (negative: towards the tip) and rho_f = D/2 its radius (0: no flat, the plain
sphere-capped cone, bit for bit).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, replace

from ._check import in_range


@dataclass(frozen=True)
class Wear:
    tip_radius: float              # m, (0, 20 mm]
    flat_diameter: float = 0.0     # theta, m, [0, 10 mm]

    def __post_init__(self):
        in_range("Wear", "tip_radius", self.tip_radius, 0.0, 20e-3, low_open=True, unit="m")
        in_range("Wear", "flat_diameter", self.flat_diameter, 0.0, 10e-3, unit="m")

    def apply_pick(self, pick):
        return replace(pick, tip_radius=self.tip_radius)


def flat_geometry(half_angle_deg, tip_radius, flat_diameter):
    """(s_f, rho_f): axial position of the flat relative to the tip sphere's centre, and its radius.
    (0, 0) without a flat."""
    if flat_diameter <= 0.0:
        return 0.0, 0.0
    al = math.radians(half_angle_deg)
    rho_f = 0.5 * flat_diameter
    if rho_f < tip_radius * math.cos(al):
        s_f = -math.sqrt(tip_radius ** 2 - rho_f ** 2)
    else:
        s_f = (rho_f * math.cos(al) - tip_radius) / math.sin(al)
    return s_f, rho_f


def lowest_point(tip_radius, s_f, rho_f):
    """Axial position (relative to the sphere centre) of the pick's lowest point."""
    return s_f if rho_f > 0.0 else -tip_radius
