"""Where femcut's joint pass spends its time: `explicit.joint_elements` and three variants of it, timed on the
jointed end state of benchmarks/fem_joint_cost.py (a coarse indentation of b with joints 20 mm apart, to 4.5 mm):
the pass with each run's buffer view hoisted and an unsigned element index, the same without the joint law, and
the rock's stress update (`element_stress`) alone; beside them the whole element loop with the joint elements
as rock. Each timing is the median of REPEATS calls on copies of the end state; every pass's figure includes
the marking of the joint elements, timed alone as "mark only". Writes
benchmarks/results/fem_joint_pass.json.

    NUMBA_NUM_THREADS=1 .venv/bin/python benchmarks/fem_joint_pass.py [repeats, default 100]
"""
import dataclasses
import json
import sys
import time
from pathlib import Path

import numba
import numpy as np
from numba import njit, prange

import femcut
from femcut import explicit as ex
from femcut.material import P_J_TAN, P_J_COH
from femcut.mechanisms.joints import joint_cap
from compare import runner
from compare.case import load_study
from compare.conditions import solver_mechanisms
from fem_joint_cost import STATE, kept_simulation

HERE = Path(__file__).resolve().parent

FM = ex.FM


@njit(parallel=True, fastmath=FM)
def pass_hoisted(jlist, starts, gblk, jn, u, kconn, kgrad, vol, eprop, prm, kt, kc, dmt, dmc, alive, cause, crack, buf, cap):
    g = starts.shape[0] - 1
    acc = 0.0
    for k in prange(g):
        res = buf[gblk[k]]
        for j in range(starts[k], starts[k + 1]):
            e = np.uint64(jlist[j])
            if alive[e] != ex.JOINT_PASS:
                continue
            alive[e] = 1
            nt, ns, er, dv, s00, s11, s22, s01, s02, s12 = ex.element_stress(e, u, kconn, kgrad, vol, eprop, prm, kt, kc,
                                                                              dmt, dmc, alive, cause, crack)
            acc += dv
            if er:
                continue
            if cap:
                sc = joint_cap(e, s00, s11, s22, s01, s02, s12, jn, prm[P_J_TAN], prm[P_J_COH], crack)
                ex.add_nodal_forces(e, kconn, kgrad, vol[e], sc[0], sc[1], sc[2], sc[3], sc[4], sc[5], res)
            else:
                ex.add_nodal_forces(e, kconn, kgrad, vol[e], s00, s11, s22, s01, s02, s12, res)
    return acc


@njit(parallel=True, fastmath=FM)
def stress_only(jlist, starts, u, kconn, kgrad, vol, eprop, prm, kt, kc, dmt, dmc, alive, cause, crack):
    g = starts.shape[0] - 1
    acc = 0.0
    for k in prange(g):
        for j in range(starts[k], starts[k + 1]):
            e = np.uint64(jlist[j])
            nt, ns, er, dv, s00, s11, s22, s01, s02, s12 = ex.element_stress(e, u, kconn, kgrad, vol, eprop, prm, kt, kc,
                                                                              dmt, dmc, alive, cause, crack)
            acc += s00
    return acc


def main():
    repeats = int(sys.argv[1]) if len(sys.argv) > 1 else 100
    study = load_study(HERE.parent / "cases" / "chuanyandong")
    _, material = runner.calibration(study, "b", "fem", "coarse", 0)
    pick, setup, _ = runner.build_inputs(study, femcut, "indentation", "coarse", method="fem")
    setup = dataclasses.replace(setup, max_depth=4.5e-3, stop_after_drop=False)
    joints = solver_mechanisms("fem", femcut, {"joints": None}, {"joint_spacing_mm": 20.0}, study.layer("b"), 0, pick.tip_radius)
    res, sim = kept_simulation(material, pick, setup, joints)
    d = sim.disc
    buf = sim._buffers()
    elo, nlo, nhi, _, _ = sim._blocks(buf.shape[0])
    jblk = (np.searchsorted(elo.astype(np.int64), sim.jlist, side="right") - 1).astype(np.int64)
    starts = np.concatenate(([0], np.nonzero(np.diff(jblk))[0] + 1, [jblk.size])).astype(np.int64)
    gblk = jblk[starts[:-1]]
    saved = {k: getattr(sim, k).copy() for k in STATE}
    jl = sim.jlist
    live_j = saved["alive"][jl] == 1
    print(f"{jl.size} joint elements, {live_j.sum()} live; damaged {((saved['dmt'][jl] > 0) | (saved['dmc'][jl] > 0)).sum()}; "
          f"open now {((saved['crack'][jl] & 8) != 0).sum()}; dmt=1 {(saved['dmt'][jl] >= 1).sum()}; groups {len(gblk)}", flush=True)
    def st():
        return [saved[k].copy() for k in STATE]
    def timeit(fn):
        a = st(); fn(a)
        ts = []
        for _ in range(repeats):
            a = st()
            t0 = time.perf_counter(); fn(a); ts.append(time.perf_counter() - t0)
        return np.median(ts) * 1e3
    def mark(a):
        alive = a[4]; alive[jl[alive[jl] == 1]] = ex.JOINT_PASS
    def orig(a):
        mark(a); ex.joint_elements(jl, jblk, sim.jn, sim.u, d.kconn, d.kgrad, d.vol, sim.eprop, sim.prm, *a, buf)
    def hoist(a, cap=True):
        mark(a); pass_hoisted(jl, starts, gblk, sim.jn, sim.u, d.kconn, d.kgrad, d.vol, sim.eprop, sim.prm, *a, buf, cap)
    def sonly(a):
        stress_only(jl, starts, sim.u, d.kconn, d.kgrad, d.vol, sim.eprop, sim.prm, *a)
    def loop(a):
        ex.element_forces(sim.u, d.kconn, d.kgrad, d.vol, sim.eprop, sim.prm, *a, buf, elo, nlo, nhi)
    def mark_only(a):
        mark(a)
    out = {"repeats": repeats, "threads": numba.get_num_threads(), "joint_elements": int(jl.size),
           "live_joint_elements": int(live_j.sum()), "open_joint_elements": int(((saved["crack"][jl] & 8) != 0).sum()),
           "ms": {}}
    with numba.parallel_chunksize(1):
        for name, fn in (("mark only (numpy)", mark_only), ("original pass", orig), ("hoisted, unsigned", hoist),
                         ("hoisted, no joint law", lambda a: hoist(a, False)), ("element_stress only", sonly),
                         ("whole element loop, joints as rock", loop)):
            out["ms"][name] = timeit(fn)
            print(f"{name}: {out['ms'][name]:.3f} ms", flush=True)
    (HERE / "results").mkdir(exist_ok=True)
    (HERE / "results" / "fem_joint_pass.json").write_text(json.dumps(out, indent=1))


if __name__ == "__main__":
    main()
