"""Verification at the working resolution: an elastic (`--elastic`) indentation against Sneddon's rigid cone.

F = (2/pi) E/(1 - nu^2) tan(alpha) h^2 for a sharp cone of half-angle alpha on an elastic half-space. The
pick has a spherical tip of radius r_t tangent to the cone: past the tangency depth r_t (1 - sin alpha) it
acts as a sharp cone whose apex lies r_t (1/sin(alpha) - 1) below the sphere's lowest point, and that
virtual apex depth is Sneddon's h. The check fits the exponent of F(h) over the depths from a quarter of
`up_to` (and past tangency) to `up_to`, and compares the force there with Sneddon's.
"""
from __future__ import annotations

import math

import numpy as np


def sneddon_force(young, poisson, half_angle_deg, depth):
    return 2.0 / math.pi * young / (1.0 - poisson ** 2) * math.tan(math.radians(half_angle_deg)) * depth ** 2


def elastic_cone_check(depth, force, *, young, poisson, tip_angle_deg, tip_radius, up_to=3e-3):
    """{exponent, ratio (F / Sneddon at up_to), range_mm, n}; None where the run did not reach `up_to`."""
    d = np.asarray(depth, dtype=float)
    f = np.asarray(force, dtype=float)
    alpha = math.radians(tip_angle_deg / 2.0)
    tangency = tip_radius * (1.0 - math.sin(alpha))
    apex = tip_radius * (1.0 / math.sin(alpha) - 1.0)
    lo = max(0.25 * up_to, 2.0 * tangency)
    sel = (d >= lo) & (d <= up_to) & (f > 0)
    if not len(d) or d.max() < 0.95 * up_to or sel.sum() < 5:
        return None
    h = d[sel] + apex
    exponent = float(np.polyfit(np.log(h), np.log(f[sel]), 1)[0])
    end = sel & (d >= 0.9 * up_to)
    ratio = float(np.mean(f[end] / sneddon_force(young, poisson, tip_angle_deg / 2.0, d[end] + apex)))
    return {"exponent": exponent, "ratio": ratio, "range_mm": [lo * 1e3, up_to * 1e3], "n": int(sel.sum()),
            "young_gpa": young / 1e9, "poisson": poisson,
            "within": bool(abs(exponent - 2.0) <= 0.3 and abs(ratio - 1.0) <= 0.25)}
