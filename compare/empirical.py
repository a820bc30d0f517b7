"""Empirical and theoretical peak cutting forces of a conical pick, for orientation only.

The literature reports factor-of-two errors for all of these; they are printed beside measured and
simulated values as a sanity check, never used to tune a model. SI in, N out.
theta = tip angle (full), d = depth of cut, psi = pick-rock friction angle.
"""
from __future__ import annotations

import math


def evans_1984(bts, ucs, depth, tip_angle_deg):
    """Evans (1984), point-attack pick: F = 16 pi sigma_t^2 d^2 / (cos^2(theta/2) sigma_c)."""
    half = math.radians(tip_angle_deg) / 2.0
    return 16.0 * math.pi * bts ** 2 * depth ** 2 / (math.cos(half) ** 2 * ucs)


def goktan_1997(bts, depth, tip_angle_deg, friction_angle_deg):
    """Goktan (1997), Evans modified for friction: F = 4 pi sigma_t d^2 sin^2(theta/2 + psi) / cos(theta/2 + psi)."""
    a = math.radians(tip_angle_deg) / 2.0 + math.radians(friction_angle_deg)
    return 4.0 * math.pi * bts * depth ** 2 * math.sin(a) ** 2 / math.cos(a)


def roxborough_liu_1995(bts, ucs, depth, tip_angle_deg, friction_angle_deg):
    """Roxborough and Liu (1995), Evans with friction:
    F = 16 pi sigma_t^2 sigma_c d^2 / [2 sigma_t + sigma_c cos(theta/2) / (1 + tan psi / tan(theta/2))]^2."""
    half = math.radians(tip_angle_deg) / 2.0
    psi = math.radians(friction_angle_deg)
    denom = 2.0 * bts + ucs * math.cos(half) / (1.0 + math.tan(psi) / math.tan(half))
    return 16.0 * math.pi * bts ** 2 * ucs * depth ** 2 / denom ** 2


def all_estimates(bts, ucs, depth, tip_angle_deg, pick_friction):
    """The three estimates at one depth, in N, keyed by a label that names the source."""
    psi = math.degrees(math.atan(pick_friction))
    return {
        "evans_1984": evans_1984(bts, ucs, depth, tip_angle_deg),
        "goktan_1997": goktan_1997(bts, depth, tip_angle_deg, psi),
        "roxborough_liu_1995": roxborough_liu_1995(bts, ucs, depth, tip_angle_deg, psi),
    }
