"""Where a jointed femcut run's time goes: the joint law's own cost against the extra fracture it causes.

One coarse indentation of layer b with joints 20 mm apart (the condition of benchmarks/mechanism_cost.py), run
to a depth with the chip stop off; then, on its end state, the element-force phase of one step timed three
ways (each call repeated on that state):
  (a) every live element through the element loop, the joint elements as plain rock (no joint law);
  (b) the element loop skipping the joint elements, plus `joint_elements` (what a jointed step does);
  (c) the element loop with the damage histories raised out of reach, i.e. every element on the fast path.
(b) / (a) is the joint law's overhead on the same state; the damaged-element counts say how much more of the
jointed block takes the damage update than of the block without joints (the same run without joints is made
first, to the same depth). Run it alone on an idle machine. Writes benchmarks/results/fem_joint_cost.json.

    .venv/bin/python benchmarks/fem_joint_cost.py [depth_mm, default 4.5] [repeats, default 200]
"""
import dataclasses
import json
import sys
import time
from pathlib import Path

import numba
import numpy as np

import femcut
import femcut.cutting as cutting
from compare import runner
from compare.case import load_study
from compare.conditions import solver_mechanisms
from femcut import explicit as ex

HERE = Path(__file__).resolve().parent
STATE = ("kt", "kc", "dmt", "dmc", "alive", "cause", "crack")


def kept_simulation(material, pick, setup, mechs):
    """Run the indentation and return (result, its Simulation at the end)."""
    kept = {}
    drive = cutting._drive

    def keep(sim, **kw):
        kept["sim"] = sim
        return drive(sim, **kw)

    cutting._drive = keep
    try:
        res = femcut.run_indentation(material, pick, setup, mechanisms=mechs)
    finally:
        cutting._drive = drive
    return res, kept["sim"]


def phase_times(sim, repeats):
    d = sim.disc
    buf = sim._buffers()
    elo, nlo, nhi, _, _ = sim._blocks(buf.shape[0])
    jblk = (np.searchsorted(elo.astype(np.int64), sim.jlist, side="right") - 1).astype(np.int64)
    saved = {k: getattr(sim, k).copy() for k in STATE}

    def state(**change):
        a = {k: v.copy() for k, v in saved.items()}
        a.update(change)
        return [a[k] for k in STATE]

    def loop(a):
        ex.element_forces(sim.u, d.kconn, d.kgrad, d.vol, sim.eprop, sim.prm, *a, buf, elo, nlo, nhi)

    def mark(a):
        alive = a[4]
        alive[sim.jlist[alive[sim.jlist] == 1]] = ex.JOINT_PASS

    def joint_pass(a):
        if sim.jlist.size:
            ex.joint_elements(sim.jlist, jblk, sim.jn, sim.u, d.kconn, d.kgrad, d.vol, sim.eprop, sim.prm, *a, buf)

    def jointed(a):
        mark(a)
        loop(a)
        joint_pass(a)

    def marked_loop(a):
        mark(a)
        loop(a)

    def marked_pass(a):
        mark(a)
        joint_pass(a)

    def timed(step, a):
        # The state is the end state for every call: the damage histories only grow, so after the first call
        # at this u they stay put, but an element that erodes would be skipped from then on, so `alive` is
        # restored before each call (its copy, 0.1 MB, is timed alone and taken off).
        alive0 = a[4].copy()
        step(a)                                   # compiled, caches warm
        np.copyto(a[4], alive0)
        t0 = time.perf_counter()
        for _ in range(repeats):
            np.copyto(a[4], alive0)
        t_copy = time.perf_counter() - t0
        t0 = time.perf_counter()
        for _ in range(repeats):
            np.copyto(a[4], alive0)
            step(a)
        return (time.perf_counter() - t0 - t_copy) / repeats * 1e3

    out_of_reach = np.full_like(saved["kt"], 1.0)
    with numba.parallel_chunksize(1):
        plain = timed(loop, state())
        with_law = timed(jointed, state())
        loop_only = timed(marked_loop, state())
        pass_only = timed(marked_pass, state())
        fast = timed(loop, state(kt=out_of_reach, kc=out_of_reach.copy(), dmt=np.zeros_like(saved["dmt"]),
                                 dmc=np.zeros_like(saved["dmc"])))
    return plain, with_law, fast, loop_only, pass_only


def counts(sim):
    live = sim.alive == 1
    damaged = live & ((sim.dmt > 0) | (sim.dmc > 0))
    joint = np.zeros(sim.disc.n_elements, bool)
    joint[sim.jlist] = True
    return {"live": int(live.sum()), "damaged_live": int(damaged.sum()), "joint_live": int((joint & live).sum()),
            "damaged_joint_live": int((damaged & joint).sum()),
            "open_joint": int(((sim.crack & 8) != 0).sum())}


def main():
    depth_mm = float(sys.argv[1]) if len(sys.argv) > 1 else 4.5
    repeats = int(sys.argv[2]) if len(sys.argv) > 2 else 200
    study = load_study(HERE.parent / "cases" / "chuanyandong")
    _, material = runner.calibration(study, "b", "fem", "coarse", 0)
    pick, setup, _ = runner.build_inputs(study, femcut, "indentation", "coarse", method="fem")
    setup = dataclasses.replace(setup, max_depth=depth_mm * 1e-3, stop_after_drop=False)
    joints = solver_mechanisms("fem", femcut, {"joints": None}, {"joint_spacing_mm": 20.0}, study.layer("b"), 0,
                               pick.tip_radius)
    out = {"depth_mm": depth_mm, "repeats": repeats, "threads": numba.get_num_threads(), "runs": {}}
    for label, mechs in (("off", ()), ("joints", joints)):
        t0 = time.perf_counter()
        res, sim = kept_simulation(material, pick, setup, mechs)
        wall = time.perf_counter() - t0
        plain, with_law, fast, loop_only, pass_only = phase_times(sim, repeats)
        row = {"wall_s": wall, "steps": int(res.steps), "ms_per_step": wall / res.steps * 1e3,
               "element_phase_ms": {"as_rock": plain, "with_joint_law": with_law, "all_fast_path": fast,
                                    "loop_without_joint_elements": loop_only, "joint_pass": pass_only},
               **counts(sim)}
        out["runs"][label] = row
        print(f"{label}: {wall:.1f} s, {res.steps} steps ({row['ms_per_step']:.3f} ms/step); end state: "
              f"{row['live']} live, {row['damaged_live']} damaged ({row['damaged_joint_live']} of "
              f"{row['joint_live']} joint elements); element phase {plain:.3f} ms as rock, {with_law:.3f} ms with "
              f"the joint law (loop {loop_only:.3f} + joint pass {pass_only:.3f}), {fast:.3f} ms all on the fast path",
              flush=True)
    off, jt = out["runs"]["off"], out["runs"]["joints"]
    out["whole_run_ratio"] = jt["wall_s"] / off["wall_s"]
    out["joint_law_overhead"] = jt["element_phase_ms"]["with_joint_law"] / jt["element_phase_ms"]["as_rock"]
    print(f"whole run {out['whole_run_ratio']:.2f}x; on the jointed end state the joint law costs "
          f"{out['joint_law_overhead']:.2f}x the same elements as rock; damaged elements {jt['damaged_live']} "
          f"against {off['damaged_live']} without joints")
    (HERE / "results").mkdir(exist_ok=True)
    (HERE / "results" / "fem_joint_cost.json").write_text(json.dumps(out, indent=1))


if __name__ == "__main__":
    main()
