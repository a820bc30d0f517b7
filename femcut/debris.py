"""Eroded rock kept as debris: free masses in contact with the pick, the rock and each other.

By default an element that erodes is gone, and a node left with no live element is frozen out of the
model: the rock crushed under a pick leaves a hole, and a blunt tip presses on nothing there. With debris
on (a set-up's `debris_friction`), such a node stays as a free sphere of its own lumped mass:
- the explicit kernel marks it with node_live = DEBRIS when its last element erodes, so the pick contact and
  the integration treat it as a live node (it moves and is pushed);
- between compiled chunks `pairs` lists the debris spheres and the nodes (live or debris) within reach
  of each, from a k-d tree over the current positions, with the rest overlap each pair is born with;
- every step `debris_contact` gives each overlapping pair a normal spring and a tangential spring capped at
  Coulomb friction (Cundall and Strack's contact, the tangential displacement carried per pair), both
  added into the contact force array that the integration reads.

Each node's sphere has half the shortest mesh edge at it as its radius, so that neighbours along that edge
just touch: a debris sphere cannot slip between the nodes of the rock surface it is pushed against.
The spheres do not rotate (no rolling), which stands for the interlocking of angular crushed grains.

Stability: a pair's spring is DEBRIS_STIFFNESS x the smaller mass / dt^2, so that on any node k / m stays
at most that factor per contact. A debris sphere among 12 neighbours then has (omega dt)^2 <= 1.2, and a
surface node (element stiffness, (omega dt)^2 = 1.96 at dt_safety 0.7) with the pick's penalty (0.8) and
four debris contacts reaches 3.16 < 4. On the tensor grid (node spacing h, smallest altitude h / sqrt 2) the
stiffness is 0.41 M h (M the P-wave modulus): a pressure p compresses a layer of debris by p / (0.41 M) of its
thickness, 7 % at 100 MPa in layer b. Crushed rock is far more compliant than intact rock, so this errs on
the stiff side.
"""
from __future__ import annotations

import math

import numpy as np
from numba import njit
from scipy.spatial import cKDTree

DEBRIS = 1 << 24              # node_live of a debris node: no element counts so high
DEBRIS_STIFFNESS = 0.1        # pair stiffness / (smaller mass / dt^2)
MAX_FRICTION = 2.0            # the largest grain friction coefficient a set-up may ask for


def check_friction(owner: str, value):
    """None (eroded rock is deleted) or a friction coefficient in [0, MAX_FRICTION]."""
    if value is None:
        return
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not 0.0 <= value <= MAX_FRICTION \
            or math.isnan(value):
        raise ValueError(f"{owner}.debris_friction = {value!r} must be None (eroded rock is deleted) or a "
                         f"friction coefficient in [0, {MAX_FRICTION}]")


def node_radius(points: np.ndarray, conn: np.ndarray) -> np.ndarray:
    """Half the shortest edge of the mesh at each node."""
    edges = conn[:, [[0, 1], [0, 2], [0, 3], [1, 2], [1, 3], [2, 3]]].reshape(-1, 2)
    length = np.linalg.norm(points[edges[:, 0]] - points[edges[:, 1]], axis=1)
    out = np.full(points.shape[0], np.inf)
    np.minimum.at(out, edges[:, 0], length)
    np.minimum.at(out, edges[:, 1], length)
    return 0.5 * out


def no_pairs():
    return np.zeros((0, 2), np.int64), np.zeros(0), np.zeros((0, 3))


def pairs(position: np.ndarray, node_live: np.ndarray, radius: np.ndarray, margin: float, old=None):
    """(P, 2) node pairs (i < j), at least one of each a debris node, whose spheres are within `margin` of
    touching, searched within twice the largest debris radius: a live node with a larger sphere (outside the
    fine zone, where no rock erodes) is found only once the centres are that close. Searching out to the
    largest live sphere near the debris was tried and undone: on a graded mesh that reaches the coarse
    elements' few mm. Each pair's rest overlap and tangential spring displacement (P, 3) are carried over
    from `old` = (pairs, rest, shear) for a pair listed before; a new pair's rest overlap is the overlap it
    is first listed with (zero for a pair that closes in from a gap), its tangential displacement zero."""
    debris = np.nonzero(node_live >= DEBRIS)[0]
    if debris.size == 0:
        return no_pairs()
    reach = 2.0 * radius[debris].max() + margin
    lo = position[debris].min(axis=0) - reach
    hi = position[debris].max(axis=0) + reach
    near = np.nonzero((node_live > 0) & np.all((position >= lo) & (position <= hi), axis=1))[0]
    # searched from the debris only: all pairs among the nodes in the debris' box would be mostly live-live
    # pairs of the fine tip zone, found and then thrown away
    found = cKDTree(position[debris]).sparse_distance_matrix(cKDTree(position[near]), reach, output_type="ndarray")
    if found.size == 0:
        return no_pairs()
    p = np.sort(np.stack([debris[found["i"]], near[found["j"]]], axis=1), axis=1)
    p = np.unique(p[p[:, 0] != p[:, 1]], axis=0)      # a debris-debris pair is found from both ends
    gap = np.linalg.norm(position[p[:, 0]] - position[p[:, 1]], axis=1) - radius[p[:, 0]] - radius[p[:, 1]]
    inside = gap < margin
    p, rest = np.ascontiguousarray(p[inside]).astype(np.int64), np.maximum(-gap[inside], 0.0)
    shear = np.zeros((p.shape[0], 3))
    if old is not None and old[0].shape[0]:
        n = np.int64(node_live.shape[0])
        key_old = old[0][:, 0] * n + old[0][:, 1]
        order = np.argsort(key_old)
        key = p[:, 0] * n + p[:, 1]
        at = np.clip(np.searchsorted(key_old[order], key), 0, key_old.size - 1)
        seen = key_old[order][at] == key
        rest[seen] = old[1][order][at[seen]]
        shear[seen] = old[2][order][at[seen]]
    return p, rest, shear


@njit(cache=True)
def debris_contact(pairs, rest, shear, radius, mu, x_ref, u, v, mass, node_live, dt, cslot, cforce):
    """Adds each touching pair's normal and tangential force into cforce (rows by cslot); returns the
    friction dissipation of the step. A pair whose node has since left the rock (a fragment cut off,
    node_live 0) is skipped.

    Tangential: a spring of the normal stiffness on the pair's tangential displacement `shear` (relative
    slip of j on i since they touched, kept in the contact plane), capped at mu x the normal force; what
    slides beyond the cap dissipates mu Fn x the slip. Without a spring (a force that stops the slip in one
    step, as the pick's contact has) friction acts on every vibration as a dashpot: a first version lost
    half the pick's work to it.

    The spring acts on the overlap beyond the pair's rest overlap `rest`, which only ever shrinks (to the
    overlap as the two move apart): a node becomes debris when its last element erodes, often inverted or
    crushed, so closer to its neighbours than their radii add up to. A spring loaded with that overlap
    fires it off at tens of m/s (an early version blew up so); with the rest overlap it starts unloaded,
    and pushes only once the pair is pressed closer than it was born."""
    dissipated = 0.0
    for p in range(pairs.shape[0]):
        i, j = pairs[p, 0], pairs[p, 1]
        if node_live[i] == 0 or node_live[j] == 0:
            continue
        d0 = x_ref[j, 0] + u[j, 0] - x_ref[i, 0] - u[i, 0]
        d1 = x_ref[j, 1] + u[j, 1] - x_ref[i, 1] - u[i, 1]
        d2 = x_ref[j, 2] + u[j, 2] - x_ref[i, 2] - u[i, 2]
        dist = math.sqrt(d0 * d0 + d1 * d1 + d2 * d2)
        overlap = radius[i] + radius[j] - dist
        if overlap < rest[p]:
            rest[p] = max(overlap, 0.0)
        overlap -= rest[p]
        if overlap <= 0.0 or dist < 1e-300:
            shear[p, 0] = 0.0
            shear[p, 1] = 0.0
            shear[p, 2] = 0.0
            continue
        n0, n1, n2 = d0 / dist, d1 / dist, d2 / dist
        k = DEBRIS_STIFFNESS * min(mass[i], mass[j]) / (dt * dt)
        fn = k * overlap
        f0, f1, f2 = fn * n0, fn * n1, fn * n2          # on j, away from i
        r0, r1, r2 = v[j, 0] - v[i, 0], v[j, 1] - v[i, 1], v[j, 2] - v[i, 2]
        rn = r0 * n0 + r1 * n1 + r2 * n2
        s0, s1, s2 = shear[p, 0], shear[p, 1], shear[p, 2]
        sn = s0 * n0 + s1 * n1 + s2 * n2                 # the contact plane turns: keep s in it
        s0 += (r0 - rn * n0) * dt - sn * n0
        s1 += (r1 - rn * n1) * dt - sn * n1
        s2 += (r2 - rn * n2) * dt - sn * n2
        fs = k * math.sqrt(s0 * s0 + s1 * s1 + s2 * s2)
        cap = mu * fn
        if fs > cap:
            dissipated += cap * (fs - cap) / k
            scale = cap / fs
            s0 *= scale
            s1 *= scale
            s2 *= scale
        shear[p, 0] = s0
        shear[p, 1] = s1
        shear[p, 2] = s2
        f0 -= k * s0
        f1 -= k * s1
        f2 -= k * s2
        si, sj = cslot[i], cslot[j]
        cforce[sj, 0] += f0
        cforce[sj, 1] += f1
        cforce[sj, 2] += f2
        cforce[si, 0] -= f0
        cforce[si, 1] -= f1
        cforce[si, 2] -= f2
    return dissipated


def spring_energy(pairs, rest, shear, radius, position, mass, dt) -> float:
    """Energy stored in the debris pairs' normal and tangential springs (J), for the energy balance."""
    if pairs.shape[0] == 0:
        return 0.0
    i, j = pairs[:, 0], pairs[:, 1]
    overlap = np.maximum(radius[i] + radius[j] - np.linalg.norm(position[j] - position[i], axis=1) - rest, 0.0)
    k = DEBRIS_STIFFNESS * np.minimum(mass[i], mass[j]) / dt ** 2
    return float(np.sum(0.5 * k * (overlap ** 2 + np.sum(shear ** 2, axis=1))))
