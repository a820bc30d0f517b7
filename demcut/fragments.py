"""Fragments: connected components of the intact-bond graph. The component holding most of the
fixed base is the block; every other component (including single particles that lost all their
bonds) is detached rock. Not in the time step: called every few chunks.
"""
import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components


def components(n, bi, bj):
    g = coo_matrix((np.ones(len(bi), np.int8), (bi, bj)), shape=(n, n))
    return connected_components(g, directed=False)[1]


def detached_mask(n, bi, bj, base_mask):
    """Boolean mask of particles not in the block (the component holding the most base particles)."""
    lab = components(n, bi, bj)
    counts = np.bincount(lab[base_mask], minlength=lab.max() + 1)
    block = int(np.argmax(counts))
    return lab != block, lab
