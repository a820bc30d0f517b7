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


def split_disc_ratios(strip_half_angle_deg, poisson, near, rings=30):
    """The Eq. 2 strength of a Brazilian disc split along its loaded diameter by a joint without tension, as a
    fraction of the intact disc's, by the elastic first-crack rule: the load at which the largest principal
    tension reaches the tensile strength, over the same load for the intact disc (2D plane stress, linear
    elastic, quadratic triangles by scikit-fem).

    The load is a uniform vertical traction on arcs of `strip_half_angle_deg` at the top and bottom, as a flat
    frictionless platen gives. A no-tension joint opens at once: the intact disc has a tension of 2P/(pi D t)
    across the whole loaded diameter. Each half-disc is then a deep curved column loaded along its flat side and
    bent by it. The tension along its outer arc is least at the arc's midpoint and grows towards the loaded
    corners. The halves touch only at their loaded ends and with no force between them (a half has no net
    sideways load), so the joint's friction plays no part.

    Returns {"arc_midpoint", "near_load", "intact_over_eq2"}: the ratio when the tension first reaches the strength at the arc's
    midpoint (the whole outer arc is then past it: 0.55 at 6 deg, nu 0.25; 0.51 at 3 deg, 0.61 at 10 deg), and
    when it does so anywhere more than `near` (a fraction of the radius, along the load axis) from the loaded
    ends (0.27 at 0.1). A model cannot see a stress closer to the load than its own element or grain, so the
    first is the upper end of the brittle expectation and the second, at the model's resolution, its lower end.
    "intact_over_eq2" is the intact disc's largest tension over Eq. 2's 2P/(pi D t), a check on the solution
    (0.98 at 6 deg: a strip load lowers the centre's tension slightly). Straight-beam theory would give 1/pi = 0.32 at the midpoint: it misses the depth of the section. The mesh
    of `rings` rings is converged to 0.5 % at 30 (0.547 against 0.545 at 60)."""
    from scipy.spatial import Delaunay
    from skfem import (Basis, BilinearForm, ElementTriP1, ElementTriP2, ElementVector, FacetBasis, Functional,
                       LinearForm, MeshTri, asm, solve)
    from skfem.helpers import dot, eye, sym_grad, trace
    from skfem.models.elasticity import lame_parameters, linear_elasticity

    beta = math.radians(strip_half_angle_deg)
    lam, mu = lame_parameters(1.0, poisson)
    lam = 2 * lam * mu / (lam + 2 * mu)          # plane stress

    def tension_per_load(half):
        """(largest tension more than `near` from the load, tension at the arc's midpoint) per unit load"""
        # a convex point set (disc or half-disc) meshes by Delaunay without a mesher
        th0, th1 = (-math.pi / 2, math.pi / 2) if half else (-math.pi, math.pi)
        pts = [] if half else [[0.0, 0.0]]
        for r in np.linspace(1.0 / rings, 1.0, rings):
            th = np.linspace(th0, th1, max(4, int(round((th1 - th0) * r * rings * 1.5))) + 1)
            pts += np.c_[r * np.cos(th), r * np.sin(th)].tolist()
        if half:
            pts += np.c_[np.zeros(2 * rings + 1), np.linspace(-1, 1, 2 * rings + 1)].tolist()
        th = np.linspace(th0, th1, 4000)
        pts += np.c_[np.cos(th), np.sin(th)].tolist()
        p = np.unique(np.round(np.array(pts), 12), axis=0)
        mesh = MeshTri(p.T, Delaunay(p).simplices.T)
        e = ElementVector(ElementTriP2())
        basis = Basis(mesh, e, intorder=4)

        def loaded(x):
            up = np.abs(np.arctan2(x[0], np.abs(x[1]))) <= beta + 1e-9
            return up & (np.hypot(x[0], x[1]) > 1 - 1e-3)

        facets = mesh.facets_satisfying(loaded, boundaries_only=True)
        f = asm(LinearForm(lambda v, w: -np.sign(w.x[1]) * v[1]), FacetBasis(mesh, e, facets=facets, intorder=4))
        top = mesh.facets_satisfying(lambda x: loaded(x) & (x[1] > 0), boundaries_only=True)
        load = asm(Functional(lambda w: 1.0 + 0.0 * w.x[0]), FacetBasis(mesh, ElementTriP1(), facets=top))
        # the load is self-equilibrated; a vanishing mass term fixes the rigid motions without stressing
        K = asm(linear_elasticity(lam, mu), basis) + 1e-8 * asm(BilinearForm(lambda u, v, w: dot(u, v)), basis)
        eps = sym_grad(basis.interpolate(solve(K, f)))
        s = 2 * mu * eps + lam * eye(trace(eps), 2)
        s1 = 0.5 * (s[0, 0] + s[1, 1]) + np.sqrt(0.25 * (s[0, 0] - s[1, 1]) ** 2 + s[0, 1] ** 2)
        y = np.abs(np.asarray(basis.global_coordinates())[1])
        return float(s1[y < 1 - near].max()) / load, float(s1[y < 1.0 / rings].max()) / load

    intact = tension_per_load(False)[0]                  # the centre: 2P/(pi D t) to 2 % at 6 deg
    near_load, midpoint = tension_per_load(True)
    # the pair carries twice one half's load
    return {"arc_midpoint": float(2.0 * intact / midpoint), "near_load": float(2.0 * intact / near_load),
            "intact_over_eq2": float(intact * math.pi)}           # Eq. 2 per unit load on a unit radius: 1/pi
