"""Linear-tet meshes of the specimens: graded boxes (tensor grids) and extruded discs (cylinders).

A box may be refined further inside a smaller box (the zone under the pick's tip) by conforming bisection.

Built with numpy and handed to `skfem.MeshTet`; no mesher needed. A box is a tensor grid whose spacing
is uniform in a fine zone and grows geometrically outside it. A cylinder is a Delaunay triangulation of
concentric rings of points, extruded in layers, each prism split into three tets by the global vertex
order (which makes the split of every shared quad face agree between neighbours).
"""
from __future__ import annotations

import logging
import math

import numpy as np
from scipy.spatial import Delaunay
from skfem import MeshTet


def graded_axis(lo: float, hi: float, fine_lo: float, fine_hi: float, h: float,
                growth: float = 1.3, h_max: float | None = None, through: float | None = None) -> np.ndarray:
    """Node coordinates on [lo, hi]: spacing about h on [fine_lo, fine_hi], growing by `growth` outside.

    `through` (inside the fine zone) is made a node: the pick's axis must hit a node, or the first
    contact waits until the cone's flank reaches the neighbouring nodes.
    """
    fine_lo, fine_hi = max(lo, fine_lo), min(hi, fine_hi)
    h_max = h_max if h_max is not None else 8 * h

    def uniform(a, b):
        return np.linspace(a, b, max(1, round((b - a) / h)) + 1)

    if through is not None and fine_lo < through < fine_hi:
        core = np.concatenate([uniform(fine_lo, through)[:-1], uniform(through, fine_hi)])
    else:
        core = uniform(fine_lo, fine_hi)

    def side(length):
        if length <= 1e-12:
            return np.zeros(0)
        steps, s = [], h
        while sum(steps) < length - 1e-12:
            s = min(s * growth, h_max)
            steps.append(s)
        steps = np.array(steps)
        if len(steps) > 1 and steps.sum() - length > 0.5 * steps[-1]:
            steps = steps[:-1]
        steps *= length / steps.sum()
        return np.cumsum(steps)

    left = fine_lo - side(fine_lo - lo)[::-1]
    right = fine_hi + side(hi - fine_hi)
    return np.concatenate([left, core, right])


def box(x: np.ndarray, y: np.ndarray, z: np.ndarray) -> MeshTet:
    """Tensor-grid tet mesh through the given node coordinates."""
    return oriented(MeshTet.init_tensor(np.asarray(x), np.asarray(y), np.asarray(z)))


def min_altitude(mesh: MeshTet) -> float:
    """Smallest altitude (3 V / largest face area) over the mesh's tets: what sets the explicit time step."""
    p, t = mesh.p.T, mesh.t.T
    d = p[t[:, 1:]] - p[t[:, :1]]
    vol = np.abs(np.einsum("ij,ij->i", d[:, 0], np.cross(d[:, 1], d[:, 2]))) / 6.0
    faces = [(1, 2, 3), (0, 2, 3), (0, 1, 3), (0, 1, 2)]
    areas = np.stack([0.5 * np.linalg.norm(np.cross(p[t[:, j]] - p[t[:, i]], p[t[:, k]] - p[t[:, i]]), axis=1)
                      for i, j, k in faces], axis=1)
    return float((3.0 * vol / areas.max(axis=1)).min())


def refined_near(mesh: MeshTet, lo, hi, h: float, max_rounds: int = 12) -> MeshTet:
    """The mesh with its elements inside the box [lo, hi] (by centroid) bisected down to size h.

    scikit-fem's conforming longest-edge bisection: each round bisects the marked elements and, to keep the
    mesh conforming, those neighbours that need it, so the refinement grades out by itself. Size is the crack
    band's cbrt(6 V): a cube cell of side a in `box` gives a, and three bisections halve it. Bisection keeps
    the six tets of a cube cell in a few shapes (Kuhn's simplices): the smallest altitude of a zone refined
    to h is that of a cube cell of side h, and the quality does not decay with depth."""
    lo, hi = np.asarray(lo, float), np.asarray(hi, float)
    log = logging.getLogger("skfem")
    level = log.level
    log.setLevel(logging.ERROR)  # its bisection hands itself strided arrays and warns about copying them
    try:
        for _ in range(max_rounds):
            p, t = mesh.p, mesh.t
            centroid = p[:, t].mean(axis=1)
            d = p[:, t[1:]] - p[:, t[0]][:, None, :]
            vol = np.abs(np.einsum("ij,ij->j", d[:, 0], np.cross(d[:, 1], d[:, 2], axis=0))) / 6.0
            inside = np.all((centroid >= lo[:, None]) & (centroid <= hi[:, None]), axis=0)
            marked = np.nonzero(inside & (np.cbrt(6.0 * vol) > 1.01 * h))[0]
            if marked.size == 0:
                break
            mesh = mesh.refined(marked)
    finally:
        log.setLevel(level)
    return oriented(MeshTet(np.ascontiguousarray(mesh.p), np.ascontiguousarray(mesh.t)))


def disc_points(radius: float, h: float) -> np.ndarray:
    """Points on concentric rings (spacing about h), 2 x N."""
    pts = [np.zeros((2, 1))]
    n_rings = max(2, round(radius / h))
    for i in range(1, n_rings + 1):
        r = radius * i / n_rings
        m = max(6, round(2 * math.pi * r / h))
        th = 2 * math.pi * (np.arange(m) + 0.5 * (i % 2)) / m
        pts.append(np.vstack([r * np.cos(th), r * np.sin(th)]))
    return np.hstack(pts)


def extruded_disc(radius: float, height: float, h: float, n_layers: int | None = None) -> MeshTet:
    """Cylinder of axis z, base at z = 0: ring points triangulated, extruded, prisms split in three."""
    xy = disc_points(radius, h)
    tri = Delaunay(xy.T).simplices
    nl = n_layers or max(2, round(height / h))
    zs = np.linspace(0.0, height, nl + 1)
    n2 = xy.shape[1]
    p = np.vstack([np.tile(xy, (1, nl + 1)), np.repeat(zs, n2)[None, :]])
    tri = np.sort(tri, axis=1)  # split by global order: consistent diagonals on shared faces
    tets = []
    for k in range(nl):
        a, b, c = (tri[:, j] + k * n2 for j in range(3))
        a2, b2, c2 = a + n2, b + n2, c + n2
        tets += [np.stack([a, b, c, a2]), np.stack([b, c, a2, b2]), np.stack([c, a2, b2, c2])]
    t = np.hstack(tets)
    return oriented(MeshTet(p, t))


def oriented(mesh: MeshTet) -> MeshTet:
    """Same mesh with every tet positively oriented (the kernels rely on V > 0 at the start)."""
    p, t = mesh.p, mesh.t.copy()
    d = p[:, t[1:]] - p[:, t[0]][:, None, :]
    det = np.einsum("ij,ij->j", d[:, 0], np.cross(d[:, 1], d[:, 2], axis=0))
    flip = det < 0
    t[[1, 2]] = np.where(flip, t[[2, 1]], t[[1, 2]])
    return MeshTet(p, t)
