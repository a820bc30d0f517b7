"""The two pick tests of the contract: indentation of a cube and the linear cut of a block.

Both build a graded tensor mesh (fine where the pick works), fix the base, drive the rigid pick at
constant speed (short velocity ramp), and record the pick's reaction, cut volume and crack counts.
Forces in a sample are means over the sample's steps (a sample is about 0.01 mm of travel).
"""
from __future__ import annotations

import dataclasses
import math
import time
from pathlib import Path

import numpy as np

from . import checkpoint
from . import explicit as ex
from . import mechanisms as mech_
from .discretise import discretise
from .mechanisms import confinement as confinement_
from .mechanisms import wear as wear_
from .mesh import box, graded_axis, min_altitude, refined_near
from .output import write_history_csv, write_vtu
from .setups import IndentationSetup, LinearCutSetup, Pick
from .simulation import Simulation

SAMPLE_TRAVEL = 0.01e-3     # pick travel per recorded sample
SAMPLES_PER_CHUNK = 10      # samples per compiled call: fragments (chips) are found between calls, every 0.1 mm
# with an output folder, the checkpoint is also written every this many seconds of wall time, so that a process
# that is killed (not only one stopped with Ctrl-C) resumes with at most this much lost
CHECKPOINT_EVERY_S = 300.0


@dataclasses.dataclass
class RunResult:
    displacement: np.ndarray
    force_cutting: np.ndarray
    force_normal: np.ndarray
    force_side: np.ndarray
    cut_volume: np.ndarray
    chip_volume: np.ndarray      # the part of cut_volume in detached pieces of at least setup.min_chip_volume
    cracks_tensile: np.ndarray
    cracks_shear: np.ndarray
    n_bodies: int
    steps: int
    wall_s: float
    interrupted: bool
    info: dict


# ------------------------------------------------------------------------------------------------ meshes
def indentation_mesh(setup: IndentationSetup):
    """The cube's mesh: `indentation_box`, with its tip zone bisected finer if the set-up asks for one."""
    return tip_zone(indentation_box(setup), setup)


def tip_zone(mesh, setup: IndentationSetup):
    if setup.tip_resolution is None:
        return mesh
    ed, tw = setup.edge_distance, setup.tip_half_width
    return refined_near(mesh, (ed - tw, -tw, -tw), (ed + tw, tw, 0.0), setup.tip_resolution)


def indentation_box(setup: IndentationSetup):
    """The graded tensor grid of the cube (no tip zone)."""
    sx, sy, sz = setup.model_region or setup.specimen_size
    w, ed, h = setup.fine_half_width, setup.edge_distance, setup.resolution
    hmax = max(8 * h, 6e-3)
    x_lo = ed - w if ed - w > 2 * h else 0.0  # a thin coarse strip at the free face would be worse
    x = graded_axis(0.0, sx, x_lo, ed + w, h, setup.growth, hmax, through=ed)
    y = graded_axis(-sy / 2, sy / 2, -w, w, h, setup.growth, hmax, through=0.0)
    z = graded_axis(-sz, 0.0, -setup.fine_depth, 0.0, h, setup.growth, hmax)
    return box(x, y, z)


def linear_cut_mesh(setup: LinearCutSetup, pick: Pick):
    lx, ly, lz = setup.block_size
    h = setup.resolution
    hmax = max(8 * h, 5e-3)
    x_end = min(lx, setup.travel + 3 * setup.depth_of_cut + 2 * h)
    x = graded_axis(0.0, lx, 0.0, x_end, h, setup.growth, hmax)
    y = graded_axis(-ly / 2, ly / 2, -setup.fine_half_width, setup.fine_half_width, h, setup.growth, hmax,
                    through=0.0)
    z = graded_axis(-lz, 0.0, -setup.fine_depth, 0.0, h, setup.growth, hmax)
    return box(x, y, z)


def cone_radius_at(pick: Pick, height_above_tip: float, flat: float = -math.inf) -> float:
    """Radius of the pick's section at a height above its lowest point (worn flat, spherical tip, then cone;
    `flat` is the flat's axial position from the tip-sphere centre, mechanisms/wear.py)."""
    return wear_.section_radius(pick.tip_angle_deg, pick.tip_radius, flat, height_above_tip)


# ------------------------------------------------------------------------------------------------ mechanisms
def _mechanisms(material, pick, mechanisms):
    """Check the mechanisms; the material and pick they change, and the worn flat's position."""
    mech = mech_.collect(mechanisms)
    material = mech_.strength_material(material, mech)
    flat = -math.inf
    if "wear" in mech:
        pick = mech["wear"].apply_pick(pick)
        flat = mech["wear"].flat_position(pick.tip_angle_deg)
    return mech, material, pick, flat


def _apply_mechanisms(sim, mech, elastic, size):
    """Joints into the element data, then the confining preload; returns what to put in info."""
    info = {"mechanisms": [type(m).__name__ for m in mech_.key(mech)]}
    d = sim.disc
    if "joints" in mech and not elastic:
        j = mech["joints"]
        jn = j.element_normals(d.points, d.conn)
        sim.set_joints(jn, *j.kernel_params())
        info["joint_elements"] = int(jn[:, 3].sum())
        info["joint_offset_m"] = j.plane_offset()
    if "confinement" in mech:
        forces = mech["confinement"].box_forces(d.points, d.conn)
        done = None if sim.jlist.size else confinement_.preload_static(sim, forces, max(size))
        info.update(done or confinement_.preload(sim, forces, max(size)))
    return info


# ------------------------------------------------------------------------------------------------ driver
def _drive(sim: Simulation, *, total_travel, speed, to_contract, out_dir, progress, resume, key, snapshots,
           stop_on_drop=None, n_bodies, mechanisms=()):
    """Chunk loop shared by both tests: progress, fragments, snapshots, Ctrl-C checkpoint, resume. With an
    output folder the checkpoint is also written every CHECKPOINT_EVERY_S of wall time (a killed process
    resumes from it), and removed when the run finishes."""
    t0 = time.perf_counter()
    hist = {k: [] for k in ("t", "travel", "fx", "fy", "fz", "eroded", "fragments", "chips", "ct", "cs")}
    out_dir = Path(out_dir) if out_dir is not None else None
    if out_dir is not None:
        out_dir.mkdir(parents=True, exist_ok=True)
    wall_before = 0.0
    if resume and out_dir is not None:
        loaded = checkpoint.load(out_dir, key, mechanisms)
        if loaded is not None:
            st, h = loaded
            sim.load_state(st)
            hist = {k: list(h[k]) for k in hist}
            wall_before = float(h.get("wall", np.array(0.0)))
    dt = sim.stable_dt()
    sample_every = max(1, int(round(SAMPLE_TRAVEL / (speed * dt))))
    chunk = sample_every * SAMPLES_PER_CHUNK
    total_steps = int(math.ceil(total_travel / (speed * dt)))
    snap_at = [total_travel * (i + 1) / snapshots for i in range(snapshots)]
    snaps_done = sum(1 for s in snap_at if hist["travel"] and hist["travel"][-1] >= s)
    interrupted, stopped_by_drop = False, False
    saved_at = time.perf_counter()
    try:
        while sim.acc[ex.ACC_TRAVEL] < total_travel:
            rows = sim.run_chunk(chunk, sample_every)
            frag = sim.detach_fragments()
            chips = sim.chip_volume
            for r in rows:
                hist["t"].append(r[ex.S_T])
                hist["travel"].append(r[ex.S_TRAVEL])
                hist["fx"].append(r[ex.S_FPX])
                hist["fy"].append(r[ex.S_FPY])
                hist["fz"].append(r[ex.S_FPZ])
                hist["eroded"].append(r[ex.S_ERODED_VOL])
                hist["fragments"].append(frag)
                hist["chips"].append(chips)
                hist["ct"].append(r[ex.S_CRACK_T])
                hist["cs"].append(r[ex.S_CRACK_S])
            travel = sim.acc[ex.ACC_TRAVEL]
            if progress:
                f_now = to_contract(np.array(hist["fx"][-1:]), np.array(hist["fy"][-1:]),
                                    np.array(hist["fz"][-1:]))[0]
                progress(sim.steps, max(total_steps, sim.steps), float(travel), float(f_now[0]),
                         wall_before + time.perf_counter() - t0)
            while out_dir is not None and snaps_done < snapshots and travel >= snap_at[snaps_done] - 1e-12:
                write_vtu(out_dir / f"femcut_{snaps_done:02d}_{travel * 1e3:05.2f}mm.vtu", sim)
                snaps_done += 1
            if stop_on_drop is not None and stop_on_drop(hist):
                stopped_by_drop = True
                break
            if out_dir is not None and time.perf_counter() - saved_at >= CHECKPOINT_EVERY_S:
                checkpoint.save(out_dir, key, sim.state(), {**hist, "wall": wall_before + time.perf_counter() - t0},
                                mechanisms)
                saved_at = time.perf_counter()
    except KeyboardInterrupt:
        interrupted = True
    wall = wall_before + time.perf_counter() - t0
    if interrupted and out_dir is not None:
        checkpoint.save(out_dir, key, sim.state(), {**hist, "wall": wall}, mechanisms)
    if not interrupted and out_dir is not None:
        (out_dir / checkpoint.NAME).unlink(missing_ok=True)   # finished: nothing to resume
    if out_dir is not None and not interrupted and snaps_done < snapshots:
        write_vtu(out_dir / f"femcut_{snaps_done:02d}_final.vtu", sim)
    fc, fn, fs = to_contract(np.array(hist["fx"]), np.array(hist["fy"]), np.array(hist["fz"]))
    # the accounted volume as it is: eroded (and, with crushed_keeps_pressure, crushed in place) + fragments,
    # each element counted once (explicit.one_element, Simulation.detach_fragments), so it cannot decrease
    vol = np.array(hist["eroded"]) + np.array(hist["fragments"]) if hist["t"] else np.zeros(0)
    en = sim.energies()
    work = en["work_pick"]
    pieces = sim.piece_volumes()
    info = {"dt": float(sim.dt if hasattr(sim, "dt") else dt), "mass_scaling": sim.mass_scaling,
            "damping_cundall_alpha": sim.damping, "energy": en,
            "kinetic_fraction": en["kinetic"] / work if work > 0 else None,
            "n_eroded": int(sim.acc[ex.ACC_N_ERODED]), "eroded_volume_m3": float(sim.acc[ex.ACC_ERODED_VOL]),
            "fragment_volume_m3": sim.fragment_volume, "n_fragments": int(pieces.size),
            "chip_volumes_m3": sorted((float(v) for v in pieces[pieces >= sim.min_chip_volume]), reverse=True),
            "stopped_by_drop": stopped_by_drop,
            "sample_travel_m": SAMPLE_TRAVEL, "n_nodes": sim.disc.n_nodes}
    res = RunResult(displacement=np.array(hist["travel"]), force_cutting=fc, force_normal=fn, force_side=fs,
                    cut_volume=vol, chip_volume=np.array(hist["chips"]),
                    cracks_tensile=np.array(hist["ct"], dtype=np.int64), cracks_shear=np.array(hist["cs"], dtype=np.int64), n_bodies=n_bodies, steps=sim.steps,
                    wall_s=wall, interrupted=interrupted, info=info)
    if out_dir is not None:
        write_history_csv(out_dir / "history.csv", res)
    return res


def _first_chip(drop_fraction, extra_travel):
    """Stop once a chip has separated and the force has dropped from its peak, or `extra_travel` after the
    chip separated if the force keeps up (the chip is what the test is about; what follows is a new cycle)."""
    def stop(hist):
        chips = np.array(hist["chips"])
        if chips.size < 3 or chips[-1] <= 0.0:
            return False
        fz = np.array(hist["fz"])
        travel = np.array(hist["travel"])
        i_chip = int(np.argmax(chips > 0.0))
        peak = np.max(fz[:i_chip + 1])
        return fz[-1] < (1.0 - drop_fraction) * peak or travel[-1] >= travel[i_chip] + extra_travel
    return stop


# ------------------------------------------------------------------------------------------------ tests
def run_indentation(material, pick: Pick, setup: IndentationSetup, *, mechanisms=(), out_dir=None, progress=None,
                    resume=False, elastic=False) -> RunResult:
    material0, pick0 = material, pick
    mech, material, pick, flat = _mechanisms(material, pick, mechanisms)
    plain = indentation_box(setup)
    disc = discretise(tip_zone(plain, setup))
    # a tip zone keeps the time step of the mesh without it (selective mass scaling)
    keep_step = None if setup.tip_resolution is None else min_altitude(plain)
    sim = Simulation(disc, material, elastic=elastic, mass_scaling=setup.mass_scaling, damping=setup.damping,
                     min_altitude=keep_step, seed=setup.seed)
    x = disc.points
    sz = (setup.model_region or setup.specimen_size)[2]
    base = np.nonzero(x[:, 2] < -sz + 1e-9)[0]
    sim.prescribe(base, 0)
    sim.prescribe(base, 1)
    sim.prescribe(base, 2)
    sim.anchor = base
    sim.min_chip_volume = setup.min_chip_volume
    sim.fragments_through = setup.fragments_through
    sim.set_debris(setup.debris_friction)
    # lowest pick point (the tip, or the worn flat) on the top face (z = 0)
    centre = (setup.edge_distance, 0.0, wear_.lowest_depth(pick.tip_angle_deg, pick.tip_radius, flat))
    sim.set_pick(pick, centre, (0, 0, 1), (0, 0, -setup.velocity), setup.penalty_scale, flat)
    sim.ramp_time = 0.05e-3 / setup.velocity  # reach full speed within the first 0.025 mm
    mech_info = _apply_mechanisms(sim, mech, elastic, setup.model_region or setup.specimen_size)

    def to_contract(fx, fy, fz):  # cutting = along the axis (resisting +), normal = towards x = 0
        return fz, -fx, fy

    stop = _first_chip(setup.drop_fraction, 0.25e-3) if (setup.stop_after_drop and not elastic) else None
    key = checkpoint.inputs_key("indentation", material0, pick0, setup, elastic, *_key_tail(mech))
    res = _drive(sim, total_travel=setup.max_depth, speed=setup.velocity, to_contract=to_contract,
                 out_dir=out_dir, progress=progress, resume=resume, key=key, snapshots=setup.snapshots,
                 stop_on_drop=stop, n_bodies=disc.n_elements, mechanisms=mech_.key(mech))
    res.info.update(mech_info)
    return res


def _key_tail(mech):
    """The mechanisms in the checkpoint key: nothing without any (the keys of older checkpoints stand)."""
    k = mech_.key(mech)
    return (("mechanisms", k),) if k else ()


def run_linear_cut(material, pick: Pick, setup: LinearCutSetup, *, mechanisms=(), out_dir=None, progress=None,
                   resume=False, elastic=False) -> RunResult:
    material0, pick0 = material, pick
    mech, material, pick, flat = _mechanisms(material, pick, mechanisms)
    disc = discretise(linear_cut_mesh(setup, pick))
    sim = Simulation(disc, material, elastic=elastic, mass_scaling=setup.mass_scaling, damping=setup.damping,
                     seed=setup.seed)
    x = disc.points
    lz = setup.block_size[2]
    base = np.nonzero(x[:, 2] < -lz + 1e-9)[0]
    sim.prescribe(base, 0)
    sim.prescribe(base, 1)
    sim.prescribe(base, 2)
    sim.anchor = base
    sim.min_chip_volume = setup.min_chip_volume
    sim.fragments_through = setup.fragments_through
    sim.set_debris(setup.debris_friction)
    r_top = cone_radius_at(pick, setup.depth_of_cut, flat)
    low = wear_.lowest_depth(pick.tip_angle_deg, pick.tip_radius, flat)
    centre = (-r_top - setup.start_clearance, 0.0, -setup.depth_of_cut + low)
    sim.set_pick(pick, centre, (0, 0, 1), (setup.velocity, 0, 0), setup.penalty_scale, flat)
    sim.ramp_time = 0.5 * setup.start_clearance / setup.velocity
    mech_info = _apply_mechanisms(sim, mech, elastic, setup.block_size)

    def to_contract(fx, fy, fz):  # cutting resists +x travel, normal pushes the pick up out of the rock
        return -fx, fz, fy

    key = checkpoint.inputs_key("linear_cut", material0, pick0, setup, elastic, *_key_tail(mech))
    res = _drive(sim, total_travel=setup.travel, speed=setup.velocity, to_contract=to_contract, out_dir=out_dir,
                 progress=progress, resume=resume, key=key, snapshots=setup.snapshots, n_bodies=disc.n_elements,
                 mechanisms=mech_.key(mech))
    res.info["pick_start_x_m"] = centre[0]
    res.info.update(mech_info)
    return res
