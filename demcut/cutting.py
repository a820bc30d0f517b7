"""Pick tests: indentation and linear cutting on a graded bonded packing (docs/solver-api.md).

Both share one driver: build (or resume) the simulation, run compiled chunks of `record_every`
steps, record the chunk-mean pick reaction, find fragments every few chunks, write VTK snapshots at
a few displacements, call `progress`, and on Ctrl-C write `checkpoint.npz` and return the partial
result (interrupted=True). With an output folder the checkpoint is also written every CHECKPOINT_EVERY_S
of wall time (a killed process resumes from it), and removed when the run finishes.
"""
from __future__ import annotations

import math
import time
from dataclasses import asdict
from pathlib import Path

import numpy as np

from . import checkpoint
from . import mechanisms as M
from .engine import Simulation, material_par
from .fragments import detached_mask
from .output import write_snapshot, write_history_csv
from .packing import PackingSpec, get_packing, overlap_stats
from .result import RunResult
from .mechanisms import softening
from .mechanisms.wear import flat_geometry, lowest_point
from .mechanisms.confinement import UPDATE_EVERY
from .walls import pick_distance

FRAGMENT_EVERY = 5          # chunks between fragment (connected-component) updates
# An indentation whose force stays below this share of its peak for a grain diameter of travel has lost the
# rock ahead of the tip: that is its first chip, at the start of the fall, even when the fragment search finds
# no detached body (a chip hinged on compressed bonds, or rock pushed aside). Layer bU with softening bonds,
# coarse: 2.07 kN at 0.72 mm, under 0.01 kN from 1.4 mm on, and no detached body up to 2.1 mm; the run went on
# to the 8 mm limit. A shorter fall is a grain under the tip breaking loose: with the fall alone as the rule,
# four of five brittle coarse packings of b "chipped" at 0.3-0.8 mm with no detached body, at F-max 0.11-0.50
# kN, one grain after the first contact. Checked from LOST_CONTACT_FROM on, past the first contact's rattle.
LOST_CONTACT_SHARE = 0.05
LOST_CONTACT_FROM = 0.1e-3
# with an output folder, the checkpoint is also written every this many seconds of wall time, so that a process
# that is killed (not only one stopped with Ctrl-C) resumes with at most this much lost
CHECKPOINT_EVERY_S = 300.0


def _pick_top_radius(pick, height, s_low=None):
    """Radius of the pick surface at `height` above the lowest tip point (s_low: its axial position
    from the tip sphere's centre; -tip_radius without a worn flat)."""
    al = math.radians(pick.tip_angle_deg / 2)
    s = height - pick.tip_radius if s_low is None else s_low + height
    return (pick.tip_radius + s * math.sin(al)) / math.cos(al)


def _flat(pick, mechs):
    """(s_f, rho_f) of the pick's worn flat ((0, 0): none)."""
    if "wear" not in mechs:
        return 0.0, 0.0
    return flat_geometry(pick.tip_angle_deg / 2, pick.tip_radius, mechs["wear"].flat_diameter)


def _build(material, pick, spec, *, damping, elastic, seed, mass_scaling, dt_safety, packing=None, mechs=None,
           frame_shift=(0.0, 0.0, 0.0), contact_damping=0.0):
    pk = packing if packing is not None else get_packing(spec)
    sim = Simulation(pk.pos, pk.radius, material.density * mass_scaling,
                     material_par(material, damping=damping, elastic=elastic, contact_damping=contact_damping))
    rng = np.random.default_rng(seed + 7919)
    sim.bond(gamma=material.bond_range, tensile=material.bond_tensile_strength,
             cohesion=material.bond_cohesion, scatter=material.strength_scatter, rng=rng,
             slit_fraction=material.slit_fraction)
    softening.apply(sim, material.fracture_energy, pk.porosity)
    if mechs and "joints" in mechs:
        mechs["joints"].apply(sim, frame_shift=frame_shift, porosity=pk.porosity)
        sim.rebuild()
    sim.dt = sim.critical_dt(dt_safety)
    return sim, pk


def _resuming(out_dir, resume):
    return bool(resume and out_dir and (Path(out_dir) / "checkpoint.npz").exists())


def _confine(sim, mechs, candidates, resuming):
    """Confinement on: load the lateral faces and equilibrate (before the pick is placed); returns the
    per-chunk update (None when off). The pressure's work is external work in the energy balance."""
    if "confinement" not in mechs:
        return None
    conf = mechs["confinement"]
    base = ~candidates
    if not resuming:
        sim.confinement_steps = conf.equilibrate(sim, candidates, base=base)

    count = [0]

    def update():
        if count[0] % UPDATE_EVERY == 0:
            conf.update(sim, candidates, base=base)
        count[0] += 1
    return update


def _fix_layer(sim, mask):
    sim.fixmode[mask] = 1
    sim.vpresc[mask] = 0.0


def _drive(sim, *, kind, total_steps, disp_of, force_of, base_mask, porosity, out_dir, progress,
           record_every, vtk_at, hist, meta, t_prev, chip_volume=None, after_chip=0.0, drop_fraction=None,
           before_chunk=None, lost_contact_travel=0.0):
    """Run to total_steps in chunks. With chip_volume (indentation): after the first detached body of
    at least chip_volume bulk volume (or a fall of the force below LOST_CONTACT_SHARE of its peak that lasts
    lost_contact_travel: the first chip) appears, stop once the force falls below
    (1 - drop_fraction) x its peak so far, or `after_chip` of pick travel after the chip, whichever
    comes first. The cut volume is recorded raw (no running maximum), so an accounting error shows."""
    t0 = time.time()
    solid = 4.0 / 3.0 * np.pi * sim.rad ** 3
    out = Path(out_dir) if out_dir else None
    interrupted = False
    chunk_no = len(hist["displacement"])
    loose0 = np.zeros(sim.n, bool)
    loose0[np.asarray(meta.get("loose0", []), np.int64)] = True
    saved_at = time.time()
    try:
        while sim.step < total_steps:
            n = min(record_every, total_steps - sim.step)
            if before_chunk is not None:
                before_chunk()
            pf, _ = sim.run(n)
            chunk_no += 1
            fc, fn, fs = force_of(pf)
            last = sim.step >= total_steps
            if chunk_no % FRAGMENT_EVERY == 0 or last:
                bi, bj = sim.intact_bonds()
                det, lab = detached_mask(sim.n, bi, bj, base_mask)
                vol = solid[det].sum() / (1 - porosity) - meta["volume_baseline"]
                meta["volume"] = float(vol)
                # the bulk volumes of the bodies detached since the pick moved (grains loose before it are
                # not cut rock): the pieces of the cut, and the first chip of an indentation
                fresh = det & ~loose0
                pieces = np.bincount(lab[fresh], weights=solid[fresh]) / (1 - porosity)
                meta["pieces_m3"] = pieces[pieces > 0].tolist()
                if chip_volume is not None and meta.get("chip_at") is None and fresh.any():
                    big = pieces.max()
                    if big >= chip_volume:
                        meta["chip_at"] = disp_of()
                        meta["chip_volume"] = float(big)
                        meta["chip_by"] = "detached body"
            d = disp_of()
            if chip_volume is not None and meta.get("chip_at") is None and hist["fc"] and d >= LOST_CONTACT_FROM:
                if fc >= LOST_CONTACT_SHARE * max(hist["fc"]):
                    meta["lost_since"] = None
                elif meta.get("lost_since") is None:
                    meta["lost_since"] = d
                if meta.get("lost_since") is not None and d - meta["lost_since"] >= lost_contact_travel - 1e-12:
                    meta["chip_at"] = meta["lost_since"]
                    meta["chip_by"] = "lost contact"
            hist["displacement"].append(d); hist["fc"].append(fc); hist["fn"].append(fn)
            hist["fs"].append(fs); hist["vol"].append(meta["volume"])
            hist["ct"].append(int(sim.acc[5])); hist["cs"].append(int(sim.acc[6]))
            if out is not None and meta["vtk_done"] < len(vtk_at) and d >= vtk_at[meta["vtk_done"]] - 1e-12:
                bi, bj = sim.intact_bonds()
                _, lab = detached_mask(sim.n, bi, bj, base_mask)
                write_snapshot(out, f"{kind}_{meta['vtk_done'] + 1:02d}", sim, lab)
                meta["vtk_done"] += 1
            if progress is not None:
                progress(sim.step, total_steps, d, fc, t_prev + time.time() - t0)
            if meta.get("chip_at") is not None:
                if d >= meta["chip_at"] + after_chip:
                    meta["stopped_by"] = "after_chip"
                    break
                if drop_fraction is not None and fc < (1.0 - drop_fraction) * max(hist["fc"]):
                    meta["stopped_by"] = "force drop"
                    break
            if out is not None and time.time() - saved_at >= CHECKPOINT_EVERY_S:
                _save_checkpoint(out, sim, hist, meta, t_prev + time.time() - t0)
                saved_at = time.time()
    except KeyboardInterrupt:
        interrupted = True
        if out is not None:
            _save_checkpoint(out, sim, hist, meta, t_prev + time.time() - t0)
    if not interrupted and out is not None:
        (out / "checkpoint.npz").unlink(missing_ok=True)      # finished: nothing to resume
    return interrupted, t_prev + time.time() - t0


def _save_checkpoint(out, sim, hist, meta, wall):
    out.mkdir(parents=True, exist_ok=True)
    meta["wall_s"] = wall
    checkpoint.save(out / "checkpoint.npz", sim, hist, meta)


def _result(sim, hist, meta, wall, interrupted, info, out_dir):
    arr = {k: np.asarray(v) for k, v in hist.items()}
    res = RunResult(displacement=arr["displacement"].astype(float), force_cutting=arr["fc"].astype(float),
                    force_normal=arr["fn"].astype(float), force_side=arr["fs"].astype(float),
                    cut_volume=arr["vol"].astype(float), cracks_tensile=arr["ct"].astype(int),
                    cracks_shear=arr["cs"].astype(int), n_bodies=int(sim.n), steps=int(sim.step),
                    wall_s=float(wall), interrupted=interrupted, info=info)
    eb = sim.energy_balance()
    info.update(dt=sim.dt, energy={k: float(v) for k, v in eb.items()},
                kinetic_fraction=float(eb["kinetic"] / max(eb["work"], 1e-300)),
                n_bonds=int(sim.nb), contact_rebuilds=int(getattr(sim, "n_rebuilds", 0)))
    if out_dir:
        Path(out_dir).mkdir(parents=True, exist_ok=True)
        write_history_csv(Path(out_dir) / "dem_history.csv", res)
    return res


def _pieces_info(meta, min_chip_volume):
    """The detached bodies at the last fragment pass, as femcut reports its fragments: their number, their
    bulk volume, and the volumes of those of at least min_chip_volume (the chips), largest first."""
    pieces = np.asarray(meta.get("pieces_m3", []), float)
    return {"n_fragments": int(pieces.size), "fragment_volume_m3": float(pieces.sum()),
            "chip_volumes_m3": sorted((float(v) for v in pieces[pieces >= min_chip_volume]), reverse=True)}


def _new_hist():
    return {k: [] for k in ["displacement", "fc", "fn", "fs", "vol", "ct", "cs"]}


def _resume_or_baseline(sim, out_dir, resume, base, porosity, hist, meta):
    """Continue from the checkpoint, or record the bulk volume already detached before the pick moves
    (loose grains of the packing are not cut rock). Returns (history, meta, wall time already spent)."""
    ck = _start(out_dir, resume, meta.get("mechanisms"))
    if ck is not None:
        state, hist, meta = ck
        sim.load_state(state)
        return hist, meta, meta.get("wall_s", 0.0)
    bi, bj = sim.intact_bonds()
    det, _ = detached_mask(sim.n, bi, bj, base)
    meta["volume_baseline"] = float((4 / 3 * np.pi * sim.rad[det] ** 3).sum() / (1 - porosity))
    meta["loose0"] = np.nonzero(det)[0].tolist()
    return hist, meta, 0.0


def _start(out_dir, resume, mechanisms=None):
    if resume and out_dir and (Path(out_dir) / "checkpoint.npz").exists():
        ck = checkpoint.load(Path(out_dir) / "checkpoint.npz")
        checkpoint.check_mechanisms(ck[2], mechanisms or {})
        return ck
    return None


def run_linear_cut(material, pick, setup, *, mechanisms=(), out_dir=None, progress=None, resume=False,
                   elastic=False):
    """Linear cut: block on a fixed base, pick axis vertical (+z), tip `depth_of_cut` below the
    top, starting just clear of the front face x = 0 and travelling +x. `mechanisms`: a tuple of
    demcut.mechanisms objects (at most one of each kind; docs/mechanisms.md)."""
    mechs = M.resolve(mechanisms)
    material, pick = M.apply_material(material, mechs), M.apply_pick(pick, mechs)
    s_f, rho_f = _flat(pick, mechs)
    s_low = lowest_point(pick.tip_radius, s_f, rho_f)
    Lx, Ly, Lz = setup.block_size
    yc = 0.5 * Ly
    hw, zd = setup.zone_half_width, setup.zone_depth
    spec = PackingSpec(box=tuple(setup.block_size), mean_radius=0.5 * setup.resolution, seed=setup.seed,
                       zone_lo=(0.0, yc - hw, Lz - zd), zone_hi=(min(Lx, setup.travel + 8e-3), yc + hw, Lz),
                       grade_factor=setup.grade_factor, grade_length=setup.grade_length)
    sim, pk = _build(material, pick, spec, damping=setup.local_damping, elastic=elastic, seed=setup.seed,
                     mass_scaling=setup.mass_scaling, dt_safety=setup.dt_safety, mechs=mechs,
                     contact_damping=setup.contact_damping)
    base = (sim.pos[:, 2] - sim.rad) < 0.3 * sim.rad
    _fix_layer(sim, base)
    confine = _confine(sim, mechs, ~base, _resuming(out_dir, resume))
    x0 = -(_pick_top_radius(pick, setup.depth_of_cut, s_low if rho_f > 0 else None) + 0.3 * setup.resolution)
    top = (sim.pos[:, 2] + sim.rad).max()
    sim.set_pick([x0, yc, top - setup.depth_of_cut - s_low], [0, 0, 1], pick.tip_angle_deg / 2,
                 pick.tip_radius, pick.friction, [setup.velocity, 0, 0], flat=(s_f, rho_f))
    hist, meta = _new_hist(), {"volume": 0.0, "vtk_done": 0, "x0": x0, "mechanisms": M.describe(mechs),
                               "step0": int(sim.step)}
    hist, meta, t_prev = _resume_or_baseline(sim, out_dir, resume, base, pk.porosity, hist, meta)
    # (step0: the steps spent before the pick moves, e.g. equilibrating a confinement)
    total = meta.get("step0", 0) + int(math.ceil(setup.travel / setup.velocity / sim.dt))
    vtk_at = [setup.travel * (k + 1) / setup.vtk_snapshots for k in range(setup.vtk_snapshots)]

    def disp():
        return float(sim.pick_c[0] - meta["x0"])

    def forces(pf):     # pf: force of the pick ON the particles (chunk mean)
        return float(pf[0]), float(-pf[2]), float(-pf[1])

    interrupted, wall = _drive(sim, kind="cut", total_steps=total, disp_of=disp, force_of=forces,
                               base_mask=base, porosity=pk.porosity, out_dir=out_dir, progress=progress,
                               record_every=setup.record_every, vtk_at=vtk_at, hist=hist, meta=meta,
                               t_prev=t_prev, before_chunk=confine)
    ov = overlap_stats(pk.pos, pk.radius)
    info = {"porosity": pk.porosity, "mass_scaling": setup.mass_scaling, "damping": setup.local_damping,
            "initial_overlap_mean": ov[0], "coordination": ov[2], "rmin": float(sim.rad.min()),
            "rmax": float(sim.rad.max()), "setup": asdict(setup), "material": asdict(material),
            **_pieces_info(meta, setup.min_chip_volume)}
    _mech_info(info, sim, mechs)
    return _result(sim, hist, meta, wall, interrupted, info, out_dir)


def _mech_info(info, sim, mechs):
    if mechs:
        info["mechanisms"] = M.describe(mechs)
        if "joints" in mechs:
            info["joint_bonds"] = int(getattr(sim, "n_joint_bonds", 0))
        if "confinement" in mechs:
            info["confinement_steps"] = int(getattr(sim, "confinement_steps", 0))


DEFAULT_REGION = (0.028, 0.028, 0.024)


def run_indentation(material, pick, setup, *, mechanisms=(), out_dir=None, progress=None, resume=False,
                    elastic=False):
    """Indentation: pick axis vertical, `edge_distance` from the free face x = 0, into the top.
    Only `model_region` is modelled: the base is fixed, faces that are cuts through the specimen
    (not its real free faces) are held by a fixed particle layer; with confinement they carry the
    confining pressure instead (mechanisms/confinement.py)."""
    mechs = M.resolve(mechanisms)
    material, pick = M.apply_material(material, mechs), M.apply_pick(pick, mechs)
    s_f, rho_f = _flat(pick, mechs)
    s_low = lowest_point(pick.tip_radius, s_f, rho_f)
    SX, SY, SZ = setup.specimen_size
    Rx, Ry, Rz = setup.model_region or DEFAULT_REGION
    Rx, Ry, Rz = min(Rx, SX), min(Ry, SY), min(Rz, SZ)
    e = setup.edge_distance
    # One packing (of the largest region) for every region that fits in it, cropped keeping the free
    # face x = 0 and the top flat: a region-size study then changes only the boundary, not the grains.
    pr = setup.pack_region or (Rx, Ry, Rz)
    Px, Py, Pz = max(Rx, pr[0]), max(Ry, pr[1]), max(Rz, pr[2])
    Px, Py, Pz = min(Px, SX), min(Py, SY), min(Pz, SZ)
    pyc = 0.5 * Py
    zone = 2.0 * setup.max_depth + 2e-3
    spec = PackingSpec(box=(Px, Py, Pz), mean_radius=0.5 * setup.resolution, seed=setup.seed,
                       zone_lo=(0.0, pyc - zone, Pz - zone), zone_hi=(e + zone, pyc + zone, Pz),
                       grade_factor=setup.grade_factor, grade_length=setup.grade_length)
    pk = get_packing(spec)
    keep = (pk.pos[:, 0] < Rx) & (np.abs(pk.pos[:, 1] - pyc) < 0.5 * Ry) & (pk.pos[:, 2] > Pz - Rz)
    pos = pk.pos[keep] - np.array([0.0, pyc - 0.5 * Ry, Pz - Rz])
    from .packing import Packing
    crop = Packing(pos, pk.radius[keep], (Rx, Ry, Rz), pk.porosity, spec)
    yc = 0.5 * Ry
    # the modelled region in the specimen frame (joint planes): at the free face, centred in y, at the top
    shift = (0.0, 0.5 * (SY - Ry), SZ - Rz)
    sim, pk = _build(material, pick, spec, damping=setup.local_damping, elastic=elastic, seed=setup.seed,
                     mass_scaling=setup.mass_scaling, dt_safety=setup.dt_safety, packing=crop, mechs=mechs,
                     frame_shift=shift, contact_damping=setup.contact_damping)
    x, r = sim.pos, sim.rad
    base = (x[:, 2] - r) < 0.3 * r if Rz >= Pz else x[:, 2] - r < 0.5 * r.max()
    held = base.copy()
    if Rx < SX:
        held |= (x[:, 0] + r) > Rx - 0.3 * r
    if Ry < SY:
        held |= ((x[:, 1] - r) < 0.3 * r) | ((x[:, 1] + r) > Ry - 0.3 * r)
    if "confinement" in mechs:
        held = base.copy()        # the cut faces carry the confining pressure instead of being held
    _fix_layer(sim, held)
    confine = _confine(sim, mechs, ~base, _resuming(out_dir, resume))
    x = sim.pos
    top = (x[:, 2] + r).max()
    c = np.array([e, yc, top - s_low + 0.5 * setup.resolution])
    al = math.radians(pick.tip_angle_deg / 2)
    geom = np.array([math.sin(al), math.cos(al), pick.tip_radius, pick.friction, s_f, rho_f])
    gap = min(pick_distance(x[p, 0], x[p, 1], x[p, 2], c, np.array([0.0, 0, 1]), geom)[0] - r[p]
              for p in range(sim.n) if abs(x[p, 0] - e) < 4e-3 and abs(x[p, 1] - yc) < 4e-3)
    c[2] -= gap            # first contact at displacement 0
    sim.set_pick(c, [0, 0, 1], pick.tip_angle_deg / 2, pick.tip_radius, pick.friction, [0, 0, -setup.velocity],
                 flat=(s_f, rho_f))
    hist, meta = _new_hist(), {"volume": 0.0, "vtk_done": 0, "z0": float(c[2]), "mechanisms": M.describe(mechs),
                               "step0": int(sim.step)}
    hist, meta, t_prev = _resume_or_baseline(sim, out_dir, resume, base, pk.porosity, hist, meta)
    total = meta.get("step0", 0) + int(math.ceil(setup.max_depth / setup.velocity / sim.dt))
    vtk_at = [setup.max_depth * (k + 1) / setup.vtk_snapshots for k in range(setup.vtk_snapshots)]

    def disp():
        return float(meta["z0"] - sim.pick_c[2])

    def forces(pf):
        # cutting = along the axis, resisting; normal = towards the near free face (-x); side = y
        return float(-pf[2]), float(pf[0]), float(-pf[1])

    interrupted, wall = _drive(sim, kind="indent", total_steps=total, disp_of=disp, force_of=forces,
                               base_mask=base, porosity=pk.porosity, out_dir=out_dir, progress=progress,
                               record_every=setup.record_every, vtk_at=vtk_at, hist=hist, meta=meta,
                               t_prev=t_prev, chip_volume=setup.min_chip_volume if setup.stop_at_chip else None,
                               after_chip=setup.after_chip, drop_fraction=setup.drop_fraction,
                               before_chunk=confine, lost_contact_travel=setup.resolution)
    info = {"porosity": pk.porosity, "mass_scaling": setup.mass_scaling, "damping": setup.local_damping,
            "chip_at": meta.get("chip_at"), "chip_volume": meta.get("chip_volume"), "chip_by": meta.get("chip_by"),
            "model_region": [Rx, Ry, Rz], "rmin": float(sim.rad.min()), "rmax": float(sim.rad.max()),
            "setup": asdict(setup), "material": asdict(material), "stopped_by": meta.get("stopped_by"),
            **_pieces_info(meta, setup.min_chip_volume)}
    _mech_info(info, sim, mechs)
    return _result(sim, hist, meta, wall, interrupted, info, out_dir)
