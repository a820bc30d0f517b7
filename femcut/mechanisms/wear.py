"""Wear: the pick's tip as a sphere of radius `tip_radius` tangent to the cone, cut by a flat of diameter
`flat_diameter` normal to the axis (0: no flat).

The pick in femcut is a cone of half-angle alpha with a tip sphere of radius r_t, centre c, axis a
(tip to shank). Along the axis, s is measured from c. The sphere meets the cone on the circle of radius
r_t cos(alpha) at s = -r_t sin(alpha). A flat of diameter D sits where the pick's section is D wide:
  - on the sphere, s_f = -sqrt(r_t^2 - D^2 / 4), if D / 2 <= r_t cos(alpha);
  - on the cone, s_f = (D / 2 cos(alpha) - r_t) / sin(alpha), otherwise.
The worn pick is the spherocone cut by the half-space s >= s_f. Both are convex, so inside the pick the
signed distance to the intersection is the larger of the two signed distances (femcut/contact.py), with
the normal of the one that is larger (-a on the flat). Its lowest point is the flat, -s_f below c.
With D = 0, s_f = -inf and the contact is the sharp-tipped model's to the bit.
"""
from __future__ import annotations

import dataclasses
import math

from ._validate import check_range


@dataclasses.dataclass(frozen=True)
class Wear:
    tip_radius: float                   # m, > 0
    flat_diameter: float = 0.0          # theta, m, in [0, 0.01]

    def __post_init__(self):
        check_range("Wear", "tip_radius", self.tip_radius, 0.0, 0.05, lo_open=True)
        check_range("Wear", "flat_diameter", self.flat_diameter, 0.0, 0.01)

    def apply_pick(self, pick):
        """The pick with this tip radius (wear replaces the Pick's tip_radius)."""
        return dataclasses.replace(pick, tip_radius=float(self.tip_radius))

    def flat_position(self, tip_angle_deg: float) -> float:
        return flat_position(tip_angle_deg, self.tip_radius, self.flat_diameter)


def flat_position(tip_angle_deg: float, tip_radius: float, flat_diameter: float) -> float:
    """s_f: axial position of the flat from the tip-sphere centre (negative: below it); -inf without one."""
    if flat_diameter <= 0.0:
        return -math.inf
    a, rt, half = math.radians(tip_angle_deg) / 2, tip_radius, flat_diameter / 2
    if half <= rt * math.cos(a):
        return -math.sqrt(rt * rt - half * half)
    return (half * math.cos(a) - rt) / math.sin(a)


def lowest_depth(tip_angle_deg: float, tip_radius: float, s_flat: float) -> float:
    """Axial distance from the tip-sphere centre down to the pick's lowest point."""
    return tip_radius if s_flat == -math.inf else -s_flat


def section_radius(tip_angle_deg: float, tip_radius: float, s_flat: float, height: float) -> float:
    """Radius of the pick's section `height` above its lowest point (flat, sphere, then cone)."""
    a, rt = math.radians(tip_angle_deg) / 2, tip_radius
    s = height - lowest_depth(tip_angle_deg, tip_radius, s_flat)
    if s <= -rt * math.sin(a):
        return math.sqrt(max(rt * rt - s * s, 0.0))
    return (rt + s * math.sin(a)) / math.cos(a)
