"""Contact damping (IndentationSetup / LinearCutSetup.contact_damping = zeta > 0): a viscous dashpot along the
normal of every intact bond and every touching grain contact, so that a cut can run with little local damping.

Why: Cundall's local damping (integrate.py) takes alpha |F| from every particle's motion, whatever that motion
is. At the reference study's 0.7 it takes a large share of the pick's work, also from grains that flow steadily
under the tip, which a quasi-static test would not lose; it damps the body's rigid motion as much as its
vibration. A dashpot between two grains damps only their relative motion along the pair's normal: the waves and
rattling between grains, not a chip's flight or a steady flow. With local damping 0.1 or less and this, a cut
is quasi-static if it runs in the force plateau of the velocity study (demcut/README.md).

Law: on grain i, F_d = c v_n n, with n the unit vector from i to j, v_n the rate at which the pair separates
along n, and c = 2 zeta sqrt(k_n m_i m_j / (m_i + m_j)) (k_n the pair's normal stiffness: the bond's k_n A for
an intact parallel bond, the contact's otherwise), the dashpot of a two-mass oscillator damped to zeta of
critical. A touching contact's total normal force stays compressive: its dashpot pulls at most its spring's
force back (no glue while the pair separates). The power c v_n^2 (or, capped, F_n v_n) is dissipated and
counted with the local damping's work (`damping` in the energy accounts).

zeta is the ratio of critical damping (dimensionless). A pair colliding on its own then rebounds with the
coefficient of restitution e = exp(-pi zeta / sqrt(1 - zeta^2)): 0.73 at 0.1, 0.53 at 0.2, the range
measured for rock grains. The range stops at 0.2 so that the explicit step stays stable without a new
bound: a dashpot of ratio zeta shrinks an oscillator's stable step by sqrt(1 + zeta^2) - zeta (0.82 at 0.2),
and the step is at most 0.7 of the undamped bound (timestep.py). Smooth joints (mechanisms/joints.py), the
walls and the pick have none: local damping still acts on every particle.
"""
from __future__ import annotations

import math

from numba import njit

from ._check import in_range

RANGE = (0.0, 0.2)


def check(where, contact_damping):
    """ValueError naming the field, the value and the range unless 0 <= zeta <= 0.2."""
    in_range(where, "contact_damping", contact_damping, *RANGE)


def restitution(zeta):
    """The coefficient of restitution of a lone pair colliding with its dashpot at ratio zeta."""
    return math.exp(-math.pi * zeta / math.sqrt(1.0 - zeta * zeta))


@njit(cache=True, inline="always", error_model="numpy")
def dashpot(zeta, kn, mi, mj, vn, cap):
    """(normal force on grain i along +n, power dissipated) of the dashpot at separation rate vn; with cap >= 0
    the force is at most cap when the pair separates (a contact's spring force: the total stays compressive);
    cap < 0 leaves it uncapped (a bond, which carries tension)."""
    f = 2.0 * zeta * math.sqrt(kn * mi * mj / (mi + mj)) * vn
    if cap >= 0.0 and f > cap:
        f = cap
    return f, f * vn
