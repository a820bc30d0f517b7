"""Fragments: connected components of the live elements (joined through shared nodes).

The component that holds an anchor node (the fixed base) is the block; every other intact live element
belongs to a fragment. A chip hanging on by a single node still counts as attached: the cut is
conservative (it under- rather than over-counts detached volume).
"""
from __future__ import annotations

import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components


def fragment_labels(conn: np.ndarray, alive: np.ndarray, anchor: np.ndarray, n_nodes: int,
                    cracked: np.ndarray | None = None) -> np.ndarray:
    """Per element: -1 if dead, cracked through or attached to the anchors, else a fragment index 0, 1, ...

    Cracked-through elements (`cracked`, d_t >= d_crit) hold nothing together: they are left out of
    the graph, so a chip ringed by cracks is a fragment although its cracked rim still touches the block.
    """
    keep = alive == 1
    if cracked is not None:
        keep &= ~cracked
    live = np.nonzero(keep)[0]
    out = np.full(conn.shape[0], -1, np.int64)
    if live.size == 0:
        return out
    c = conn[live]
    rows = np.concatenate([c[:, 0], c[:, 0], c[:, 0]])
    cols = np.concatenate([c[:, 1], c[:, 2], c[:, 3]])
    g = coo_matrix((np.ones(rows.size, np.int8), (rows, cols)), shape=(n_nodes, n_nodes))
    _, comp = connected_components(g, directed=False)
    attached = np.zeros(comp.max() + 1, bool)
    attached[comp[anchor]] = True
    ec = comp[c[:, 0]]
    loose = ~attached[ec]
    if loose.any():
        _, idx = np.unique(ec[loose], return_inverse=True)
        out[live[loose]] = idx
    return out
