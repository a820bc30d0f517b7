"""Flat arrays the kernels work from, taken from scikit-fem's P1 basis on a MeshTet.

grad N (constant per element), element volumes (sum of quadrature weights), the row-sum lumped mass,
the crack-band length per element, and a node -> element map.

`discretise` first renumbers the mesh for memory locality (once; the physics does not see it): nodes by
reverse Cuthill-McKee, elements by their lowest node. The element loop then walks the nodal arrays
nearly in order, and a contiguous block of elements touches a narrow, contiguous range of nodes, so a
thread's private force buffer only has to be cleared and summed over that range (`explicit.py`). A tensor
grid from `MeshTet.init_tensor` lists its tets type by type, i.e. it sweeps the whole grid six times per step.
Everything downstream (setups, output, fragments) reads `points` and `conn` of the renumbered mesh.

The kernels read compact copies: `kconn` (Ne, 4) uint32 and `kgrad` (Ne, 9) = grad N_1, N_2, N_3 (72 B per
element instead of 96 B + 32 B). grad N_0 = -(grad N_1 + grad N_2 + grad N_3), so the strain is built from
the relative displacements u_a - u_0 and the force on vertex 0 is minus the sum of the other three (equal
to skfem's own grad N_0 to round-off). `kconn` is unsigned because numba wraps negative indices: with a
signed index every one of the 24 nodal loads and stores of an element carries a sign test, and the elastic
element loop was 1.2x slower with int32 (1.89 against 1.53 ms per step on the benchmark's 101,400 tets).
"""
from __future__ import annotations

import dataclasses

import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import reverse_cuthill_mckee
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
    kconn: np.ndarray = None  # (Ne, 4) uint32: conn for the kernels
    kgrad: np.ndarray = None  # (Ne, 9) grad N_1..N_3 for the kernels

    @property
    def points(self) -> np.ndarray:
        return np.ascontiguousarray(self.mesh.p.T)

    @property
    def n_nodes(self) -> int:
        return self.mesh.p.shape[1]

    @property
    def n_elements(self) -> int:
        return self.conn.shape[0]


def renumbered(mesh: MeshTet) -> MeshTet:
    """The same mesh with nodes in reverse Cuthill-McKee order and elements sorted by (lowest, highest) node.

    Vertex order inside each element is kept, so the orientation (V > 0) is too."""
    t = mesh.t
    nn = mesh.p.shape[1]
    rows = np.repeat(t, 4, axis=0).ravel()
    cols = np.tile(t, (4, 1)).ravel()
    graph = coo_matrix((np.ones(rows.size, np.int8), (rows, cols)), shape=(nn, nn)).tocsr()
    perm = np.asarray(reverse_cuthill_mckee(graph, symmetric_mode=True))  # new -> old
    new = np.empty(nn, np.int64)
    new[perm] = np.arange(nn)
    t2 = new[t]
    order = np.lexsort((t2.max(axis=0), t2.min(axis=0)))
    return MeshTet(np.ascontiguousarray(mesh.p[:, perm]), np.ascontiguousarray(t2[:, order]))


def discretise(mesh: MeshTet, renumber: bool = True) -> Discretisation:
    if renumber:
        mesh = renumbered(mesh)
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
    grad = np.ascontiguousarray(grad)
    return Discretisation(mesh=mesh, conn=conn, grad=grad, vol=vol, band=band,
                          altitude=altitude, volume_mass=volume_mass, node_ptr=node_ptr,
                          node_elem=(order // 4).astype(np.int64), node_local=(order % 4).astype(np.int64),
                          kconn=conn.astype(np.uint32), kgrad=np.ascontiguousarray(grad[:, 1:, :].reshape(-1, 9)))
