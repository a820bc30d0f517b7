"""Neighbour search: cell list over the particles' bounding box, pairs closer than r_i + r_j + skin.
Pairs that are bonded (intact or broken) are excluded: they live in the bond list, so a bonded pair
never also gets a contact force. Contact shear history is carried over from the previous list.
"""
import numpy as np
from numba import njit


@njit(cache=True)
def find_pairs(pos, rad, reach, skin):
    """All pairs (i < j) with |xi - xj| < reach (ri + rj) + skin. reach = 1 for contacts,
    gamma for bonding.

    Cell list for graded packings: cells are sized for the common (small) particles, not the largest,
    and each pair is found once, by its larger particle, which searches as many cells around it as its
    own size needs (a partner is never larger, so reach (ri + rj) + skin <= 2 reach ri + skin). With cells
    sized for the largest particle, a 0.25 mm grain of a cutting zone graded to 1 mm tested ~2,700
    neighbours and a rebuild of the paper-fidelity cut took 1.5 s.

    The particles are copied into cell order (a counting sort), so that a row of cells along z is one
    contiguous run of memory: a linked list per cell jumped through memory at every candidate and took
    2.5x as long (17 ms against 7 ms for a 6,000-particle cut). Within a cell the copy keeps the linked
    list's order (highest index first), so the pairs come out in the same order as before."""
    n = len(rad)
    lo = np.empty(3); hi = np.empty(3)
    for c in range(3):
        lo[c] = pos[:, c].min() - 1e-12
        hi[c] = pos[:, c].max() + 1e-12
    cell = 2.0 * reach * np.median(rad) + skin  # sized for the median particle (see above)
    nc = np.empty(3, np.int64)
    width = np.empty(3)
    # at most cap_c cells a side. Where the particles spread wider (debris thrown far from the block), the
    # grid is a window of cap_c cells around their mean and a particle outside it goes into the window's
    # edge cell: the cell index is then a clamped, still non-decreasing function of the position, so every
    # pair within reach lies in the cells searched. Stretching the grid over the debris instead made the
    # cells wider than the block's grains and a cut's rebuild 1.6x as slow.
    cap_c = max(4, int(4.0 * n ** (1.0 / 3.0)))
    for c in range(3):
        span_c = hi[c] - lo[c]
        if span_c <= cap_c * cell:
            nc[c] = max(1, int(span_c / cell))
            width[c] = span_c / nc[c]
        else:
            nc[c] = cap_c
            width[c] = cell
            mid = pos[:, c].mean()
            lo[c] = min(max(mid - 0.5 * cap_c * cell, lo[c]), hi[c] - cap_c * cell)
    ncell = nc[0] * nc[1] * nc[2]
    start = np.zeros(ncell + 1, np.int64)
    home = np.empty(n, np.int64)
    for p in range(n):
        a = min(nc[0] - 1, max(0, int((pos[p, 0] - lo[0]) / width[0])))  # as the search bounds below
        b = min(nc[1] - 1, max(0, int((pos[p, 1] - lo[1]) / width[1])))
        c = min(nc[2] - 1, max(0, int((pos[p, 2] - lo[2]) / width[2])))
        home[p] = (a * nc[1] + b) * nc[2] + c
        start[home[p] + 1] += 1
    for h in range(ncell):
        start[h + 1] += start[h]
    fill = start[1:].copy()
    cell_index = np.empty(n, np.int64)
    cell_pos = np.empty((n, 3))
    cell_rad = np.empty(n)
    for p in range(n):
        h = home[p]
        fill[h] -= 1            # filled from the cell's end: the highest index ends up first
        e = fill[h]
        cell_index[e] = p
        cell_rad[e] = rad[p]
        for c in range(3):
            cell_pos[e, c] = pos[p, c]
    cap = 8 * n + 16
    out_i = np.empty(cap, np.int32)
    out_j = np.empty(cap, np.int32)
    m = 0
    for p in range(n):
        rp = rad[p]
        px = pos[p, 0]; py = pos[p, 1]; pz = pos[p, 2]
        span = (2.0 * reach * rp + skin) * (1.0 + 1e-9)  # a hair more: the cell bounds are rounded
        # the cells that overlap the cube of half-side span around p (clamped to the window like the cells)
        a0 = min(nc[0] - 1, max(0, int((px - span - lo[0]) / width[0])))
        a1 = max(0, min(nc[0] - 1, int((px + span - lo[0]) / width[0])))
        b0 = min(nc[1] - 1, max(0, int((py - span - lo[1]) / width[1])))
        b1 = max(0, min(nc[1] - 1, int((py + span - lo[1]) / width[1])))
        c0 = min(nc[2] - 1, max(0, int((pz - span - lo[2]) / width[2])))
        c1 = max(0, min(nc[2] - 1, int((pz + span - lo[2]) / width[2])))
        for ax in range(a0, a1 + 1):
            for ay in range(b0, b1 + 1):
                row = (ax * nc[1] + ay) * nc[2]
                for e in range(start[row + c0], start[row + c1 + 1]):
                    rq = cell_rad[e]
                    q = cell_index[e]
                    if rq < rp or (rq == rp and q > p):   # the larger one of the pair finds it
                        dx = cell_pos[e, 0] - px
                        dy = cell_pos[e, 1] - py
                        dz = cell_pos[e, 2] - pz
                        s = reach * (rp + rq) + skin
                        if dx * dx + dy * dy + dz * dz < s * s:
                            if m == cap:
                                cap *= 2
                                grown = np.empty(cap, np.int32); grown[:m] = out_i[:m]; out_i = grown
                                grown = np.empty(cap, np.int32); grown[:m] = out_j[:m]; out_j = grown
                            out_i[m] = min(p, q)
                            out_j[m] = max(p, q)
                            m += 1
    return out_i[:m].copy(), out_j[:m].copy()


@njit(cache=True)
def csr_by_first(n, ii, jj):
    """CSR of pairs by their first particle: ptr (n+1), partner (m), index (m)."""
    m = len(ii)
    cnt = np.zeros(n + 1, np.int64)
    for k in range(m):
        cnt[ii[k] + 1] += 1
    for p in range(n):
        cnt[p + 1] += cnt[p]
    fill = cnt[:-1].copy()
    partner = np.empty(m, np.int32)
    idx = np.empty(m, np.int64)
    for k in range(m):
        e = fill[ii[k]]
        partner[e] = jj[k]
        idx[e] = k
        fill[ii[k]] += 1
    return cnt, partner, idx


@njit(cache=True)
def contact_pairs(pos, rad, skin, bptr, bpartner, old_ii, old_jj, old_fs, old_np, old_mb):
    """New contact list excluding bonded pairs, with the history (shear force, previous normal, rolling
    moment) carried over from the old list where the pair persists."""
    ci, cj = find_pairs(pos, rad, 1.0, skin)
    n = len(rad)
    keep = np.ones(len(ci), np.bool_)
    for k in range(len(ci)):
        i = ci[k]; j = cj[k]
        for e in range(bptr[i], bptr[i + 1]):
            if bpartner[e] == j:
                keep[k] = False
                break
    ci = ci[keep]; cj = cj[keep]
    optr, opartner, oidx = csr_by_first(n, old_ii, old_jj)
    fs = np.zeros((len(ci), 3))
    nprev = np.zeros((len(ci), 3))
    mb = np.zeros((len(ci), 3))
    for k in range(len(ci)):
        i = ci[k]; j = cj[k]
        found = False
        for e in range(optr[i], optr[i + 1]):
            if opartner[e] == j:
                o = oidx[e]
                for c in range(3):
                    fs[k, c] = old_fs[o, c]
                    nprev[k, c] = old_np[o, c]
                    mb[k, c] = old_mb[o, c]
                found = True
                break
        if not found:
            dx = pos[j, 0] - pos[i, 0]; dy = pos[j, 1] - pos[i, 1]; dz = pos[j, 2] - pos[i, 2]
            d = np.sqrt(dx * dx + dy * dy + dz * dz)
            nprev[k, 0] = dx / d; nprev[k, 1] = dy / d; nprev[k, 2] = dz / d
    return ci, cj, fs, nprev, mb


@njit(cache=True)
def particle_adjacency(n, ii, jj):
    """For the force gather: per particle, the interactions it takes part in and on which side."""
    m = len(ii)
    ptr = np.zeros(n + 1, np.int64)
    for k in range(m):
        ptr[ii[k] + 1] += 1
        ptr[jj[k] + 1] += 1
    for p in range(n):
        ptr[p + 1] += ptr[p]
    fill = ptr[:-1].copy()
    adj_k = np.empty(2 * m, np.int64)
    side = np.empty(2 * m, np.int8)
    for k in range(m):
        a = fill[ii[k]]; adj_k[a] = k; side[a] = 0; fill[ii[k]] += 1
        b = fill[jj[k]]; adj_k[b] = k; side[b] = 1; fill[jj[k]] += 1
    return ptr, adj_k, side
