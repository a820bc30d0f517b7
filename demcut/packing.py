"""Dense isotropic polydisperse sphere packings, built from a seed and cached on disk.

Method: radius growth with overlap relaxation inside a box. Centres are drawn uniformly (with a
local number density matched to the local particle size when the size is graded), radii start at
half size and grow to full size while a Jacobi overlap-removal sweep pushes pairs apart; a last phase
relaxes at full size. Growth from random centres keeps the fabric isotropic. Locked-in stress is
removed by construction downstream: every overlapping pair is bonded stress-free (d0 = current
distance), so the remaining overlaps carry no force.
"""
from __future__ import annotations

import hashlib
import json
import os
from dataclasses import dataclass, asdict
from pathlib import Path

import numpy as np
from numba import njit


RADIUS_RATIO = 1.66      # rmax / rmin, as in the seed study's class of models


@dataclass(frozen=True)
class PackingSpec:
    box: tuple                         # (lx, ly, lz), m; box from the origin
    mean_radius: float                 # mean radius in the fine zone, m
    seed: int = 0
    radius_ratio: float = RADIUS_RATIO
    solid_fraction: float = 0.61       # jams near 0.60-0.62 for this size spread in a walled box
    # optional graded size: zone box (lo, hi) where the size is mean_radius; outside radii grow
    # linearly with the distance to the zone up to grade_factor x over grade_length.
    zone_lo: tuple | None = None
    zone_hi: tuple | None = None
    grade_factor: float = 1.0
    grade_length: float = 1.0
    sweeps: int = 800


@dataclass
class Packing:
    pos: np.ndarray
    radius: np.ndarray
    box: tuple
    porosity: float
    spec: PackingSpec

    @property
    def n(self):
        return len(self.radius)


def cache_dir() -> Path:
    d = Path(os.environ.get("DEMCUT_CACHE", Path.home() / ".cache" / "rockcut" / "packings"))
    d.mkdir(parents=True, exist_ok=True)
    return d


def _key(spec: PackingSpec) -> str:
    s = json.dumps(asdict(spec), sort_keys=True, default=list) + "v1"
    return hashlib.sha1(s.encode()).hexdigest()[:16]


def size_scale(points, spec: PackingSpec):
    """Local size multiplier (>= 1) at the given points."""
    if spec.zone_lo is None or spec.grade_factor <= 1.0:
        return np.ones(len(points))
    lo = np.asarray(spec.zone_lo); hi = np.asarray(spec.zone_hi)
    dist = np.linalg.norm(np.maximum(0.0, np.maximum(lo - points, points - hi)), axis=1)
    return np.minimum(spec.grade_factor, 1.0 + (spec.grade_factor - 1.0) * dist / spec.grade_length)


@njit(cache=True)
def _relax(pos, rad_target, lo, hi, sweeps, grow_sweeps, relax_gain):
    n = len(rad_target)
    rmax = rad_target.max()
    disp = np.zeros((n, 3))
    cnt = np.zeros(n)
    cell = 2.0 * rmax
    nc = np.empty(3, np.int64)
    for k in range(3):
        nc[k] = max(1, int((hi[k] - lo[k]) / cell))
    ncell = nc[0] * nc[1] * nc[2]
    head = np.empty(ncell, np.int64)
    nxt = np.empty(n, np.int64)
    rad = rad_target.copy()
    for sweep in range(sweeps):
        g = min(1.0, 0.5 + 0.5 * sweep / max(1, grow_sweeps))
        for p in range(n):
            rad[p] = g * rad_target[p]
        head[:] = -1
        for p in range(n):
            c = np.empty(3, np.int64)
            for k in range(3):
                c[k] = min(nc[k] - 1, max(0, int((pos[p, k] - lo[k]) / (hi[k] - lo[k]) * nc[k])))
            ci = (c[0] * nc[1] + c[1]) * nc[2] + c[2]
            nxt[p] = head[ci]
            head[ci] = p
        disp[:] = 0.0
        cnt[:] = 0.0
        for p in range(n):
            cx = min(nc[0] - 1, max(0, int((pos[p, 0] - lo[0]) / (hi[0] - lo[0]) * nc[0])))
            cy = min(nc[1] - 1, max(0, int((pos[p, 1] - lo[1]) / (hi[1] - lo[1]) * nc[1])))
            cz = min(nc[2] - 1, max(0, int((pos[p, 2] - lo[2]) / (hi[2] - lo[2]) * nc[2])))
            for ax in range(max(0, cx - 1), min(nc[0], cx + 2)):
                for ay in range(max(0, cy - 1), min(nc[1], cy + 2)):
                    for az in range(max(0, cz - 1), min(nc[2], cz + 2)):
                        q = head[(ax * nc[1] + ay) * nc[2] + az]
                        while q >= 0:
                            if q > p:
                                dx = pos[q, 0] - pos[p, 0]
                                dy = pos[q, 1] - pos[p, 1]
                                dz = pos[q, 2] - pos[p, 2]
                                d2 = dx * dx + dy * dy + dz * dz
                                s = rad[p] + rad[q]
                                if d2 < s * s:
                                    d = np.sqrt(d2) + 1e-30
                                    ov = s - d
                                    # split the push by inverse volume so big spheres move less
                                    wp = rad[q] ** 3 / (rad[p] ** 3 + rad[q] ** 3)
                                    fx = ov * dx / d
                                    fy = ov * dy / d
                                    fz = ov * dz / d
                                    disp[p, 0] -= wp * fx
                                    disp[p, 1] -= wp * fy
                                    disp[p, 2] -= wp * fz
                                    disp[q, 0] += (1 - wp) * fx
                                    disp[q, 1] += (1 - wp) * fy
                                    disp[q, 2] += (1 - wp) * fz
                                    cnt[p] += 1
                                    cnt[q] += 1
                            q = nxt[q]
        for p in range(n):
            # under-relaxed Jacobi step, capped so that no sphere jumps through another
            f = relax_gain / max(1.0, np.sqrt(cnt[p]))
            for k in range(3):
                dk = f * disp[p, k]
                lim = 0.2 * rad[p]
                if dk > lim:
                    dk = lim
                elif dk < -lim:
                    dk = -lim
                x = pos[p, k] + dk
                # box walls: keep the whole sphere inside
                if x < lo[k] + rad[p]:
                    x = lo[k] + rad[p]
                if x > hi[k] - rad[p]:
                    x = hi[k] - rad[p]
                pos[p, k] = x
    return pos


def _generate(spec: PackingSpec) -> Packing:
    rng = np.random.default_rng(spec.seed)
    box = np.asarray(spec.box, float)
    rmin = 2.0 * spec.mean_radius / (1.0 + spec.radius_ratio)
    rmax = spec.radius_ratio * rmin
    target_solid = spec.solid_fraction * np.prod(box)
    pos_list, rad_list, solid = [], [], 0.0
    while solid < target_solid:
        m = 20000
        pts = rng.random((m, 3)) * box
        g = size_scale(pts, spec)
        keep = rng.random(m) < 1.0 / g ** 3        # number density ~ 1 / size^3
        pts, g = pts[keep], g[keep]
        r = g * rng.uniform(rmin, rmax, len(pts))
        vol = 4.0 / 3.0 * np.pi * r ** 3
        cum = solid + np.cumsum(vol)
        k = np.searchsorted(cum, target_solid) + 1
        pos_list.append(pts[:k]); rad_list.append(r[:k])
        solid = cum[min(k, len(cum)) - 1]
    pos = np.concatenate(pos_list)
    rad = np.concatenate(rad_list)
    pos = _relax(pos, rad, np.zeros(3), box, spec.sweeps, int(0.6 * spec.sweeps), 1.5)
    porosity = 1.0 - (4.0 / 3.0 * np.pi * rad ** 3).sum() / np.prod(box)
    return Packing(pos, rad, tuple(box), float(porosity), spec)


def spatial_order(pos, bits=10):
    """Permutation that puts particles in Morton (Z-curve) order of their cell on a 2^bits grid over
    the bounding box: particles close in space get close indices, so the bond and contact loops
    touch nearby memory (the same physics, a few times fewer cache misses)."""
    pos = np.asarray(pos, float)
    lo = pos.min(axis=0); span = np.maximum(pos.max(axis=0) - lo, 1e-300)
    q = np.minimum(((pos - lo) / span * (1 << bits)).astype(np.int64), (1 << bits) - 1)
    code = np.zeros(len(pos), np.int64)
    for b in range(bits):
        for c in range(3):
            code |= ((q[:, c] >> b) & 1) << (3 * b + c)
    return np.argsort(code, kind="stable")


def get_packing(spec: PackingSpec) -> Packing:
    """Packing for `spec`, from the disk cache when it exists, particles in spatial order."""
    path = cache_dir() / f"pack_{_key(spec)}.npz"
    if path.exists():
        z = np.load(path)
        p = Packing(z["pos"], z["radius"], tuple(z["box"]), float(z["porosity"]), spec)
    else:
        p = _generate(spec)
        tmp = path.with_suffix(".tmp.npz")
        np.savez(tmp, pos=p.pos, radius=p.radius, box=np.asarray(p.box), porosity=p.porosity)
        os.replace(tmp, path)
    o = spatial_order(p.pos)
    return Packing(np.ascontiguousarray(p.pos[o]), np.ascontiguousarray(p.radius[o]), p.box, p.porosity, spec)


def overlap_stats(pos, rad):
    """Mean and max relative overlap of touching pairs (locked-in strain indicator)."""
    from scipy.spatial import cKDTree
    t = cKDTree(pos)
    pairs = t.query_pairs(2 * rad.max(), output_type="ndarray")
    d = np.linalg.norm(pos[pairs[:, 1]] - pos[pairs[:, 0]], axis=1)
    s = rad[pairs[:, 0]] + rad[pairs[:, 1]]
    ov = (s - d) / s
    ov = ov[ov > 0]
    return (float(ov.mean()) if len(ov) else 0.0, float(ov.max()) if len(ov) else 0.0,
            2.0 * len(ov) / len(rad))
