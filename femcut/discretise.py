"""Flat arrays the kernels work from, taken from scikit-fem's P1 basis on a MeshTet.

grad N (constant per element), element volumes (sum of quadrature weights), the row-sum lumped mass,
the crack-band length per element, and a node -> element map so that nodal forces can be gathered in
parallel without write conflicts.
"""
from __future__ import annotations

import dataclasses

import numpy as np
from skfem import Basis, BilinearForm, ElementTetP1, MeshTet, asm


@BilinearForm
def _unit_mass(u, v, w):
    return u * v


@dataclasses.dataclass
class Discretisation:
    mesh: MeshTet
    conn: np.ndarray        # (Ne, 4) int64 vertex indices
    grad: np.ndarray        # (Ne, 4, 3) grad N_a
    vol: np.ndarray         # (Ne,)
    band: np.ndarray        # (Ne,) crack band length
    altitude: np.ndarray    # (Ne,) smallest altitude, 3 V / largest face area (time step)
    volume_mass: np.ndarray  # (Nn,) lumped mass per unit density (row sum of the unit mass matrix)
    node_ptr: np.ndarray    # CSR node -> (element, local vertex)
    node_elem: np.ndarray
    node_local: np.ndarray

    @property
    def points(self) -> np.ndarray:
        return np.ascontiguousarray(self.mesh.p.T)

    @property
    def n_nodes(self) -> int:
        return self.mesh.p.shape[1]

    @property
    def n_elements(self) -> int:
        return self.conn.shape[0]


def discretise(mesh: MeshTet) -> Discretisation:
    basis = Basis(mesh, ElementTetP1(), intorder=1)
    # grad N_a is constant on a P1 tet: take it at the single quadrature point.
    grad = np.stack([basis.basis[a][0].grad[:, :, 0].T for a in range(4)], axis=1)
    vol = basis.dx.sum(axis=1)
    volume_mass = np.asarray(asm(_unit_mass, Basis(mesh, ElementTetP1(), intorder=2)).sum(axis=1)).ravel()
    conn = np.ascontiguousarray(mesh.t.T.astype(np.int64))
    # Crack band: the edge of the cube of the same volume per 6 tets (a tensor cell of side a gives a).
    band = np.cbrt(6.0 * vol)
    p = mesh.p.T
    faces = [(1, 2, 3), (0, 2, 3), (0, 1, 3), (0, 1, 2)]
    areas = np.stack([0.5 * np.linalg.norm(np.cross(p[conn[:, j]] - p[conn[:, i]], p[conn[:, k]] - p[conn[:, i]]),
                                           axis=1) for i, j, k in faces], axis=1)
    altitude = 3.0 * vol / areas.max(axis=1)
    order = np.argsort(conn.ravel(), kind="stable")
    counts = np.bincount(conn.ravel(), minlength=mesh.p.shape[1])
    node_ptr = np.concatenate([[0], np.cumsum(counts)]).astype(np.int64)
    return Discretisation(mesh=mesh, conn=conn, grad=np.ascontiguousarray(grad), vol=vol, band=band,
                          altitude=altitude, volume_mass=volume_mass, node_ptr=node_ptr,
                          node_elem=(order // 4).astype(np.int64), node_local=(order % 4).astype(np.int64))
