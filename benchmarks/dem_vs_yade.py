"""demcut vs YADE JCFpm on the shared reference workload (benchmarks/yade-jcfpm/README.md).

Same spheres, same bonds, the JCFpm-equivalent law of demcut (laws.LAW_JCFPM), same loading, 2,000
timed steps. Checks the physics (about 17.2 MPa and 73 broken bonds at step 2,000), runs YADE back to
back where `yade` is installed, prints particle-steps per second for 1 and 2 threads and the ratio,
and writes benchmarks/results/dem_vs_yade.json.

    NUMBA_NUM_THREADS=2 .venv/bin/python benchmarks/dem_vs_yade.py [--steps 2000] [--no-yade]
"""
import argparse
import json
import math
import os
import re
import shutil
import subprocess
import tempfile
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
DATA = HERE / "yade-jcfpm"

from demcut import laws
from demcut.engine import Simulation
from demcut.packing import spatial_order

E, KS_OVER_KN, RHO, DAMP, DT = 30e9, 0.3, 2650.0, 0.4, 2.602245e-8
SIG_T, COH, PHI_DEG = 10e6, 40e6, 30.0
V_END = 0.5 * 20 * 1.709133300e-02           # 0.1709133 m/s
P0, P1 = 0.423767e-3, 17.51510e-3
AREA = 7.997e-5
SKIN = 8.7556e-5


def build():
    pk = np.loadtxt(DATA / "packing_9.10x9.10x18.20mm_r0.250mm.txt")
    bonds = np.loadtxt(DATA / "yade_jcfpm_bonds.txt", dtype=np.int64)
    ends = np.loadtxt(DATA / "yade_jcfpm_endids.txt", dtype=np.int64)
    par = np.zeros(laws.NPAR)
    par[laws.LAW] = laws.LAW_JCFPM
    par[laws.EC] = E
    par[laws.KRATIO] = 1.0 / KS_OVER_KN
    par[laws.MU] = math.tan(math.radians(PHI_DEG))
    par[laws.TANPHI_B] = math.tan(math.radians(PHI_DEG))
    par[laws.DAMP] = DAMP
    # demcut's own particle order (packing.spatial_order: Morton), ids of bonds and ends mapped to it
    o = spatial_order(pk[:, :3])
    new_id = np.empty(len(o), np.int64); new_id[o] = np.arange(len(o))
    pk, bonds = pk[o], new_id[bonds]
    sim = Simulation(pk[:, :3], pk[:, 3], RHO, par)
    sim.skin = SKIN
    sim.bond(pairs=bonds, tensile=SIG_T, cohesion=COH)
    sim.dt = DT
    bottom = new_id[ends[ends[:, 0] == -1, 1]]
    top = new_id[ends[ends[:, 0] == 1, 1]]
    z = sim.pos[:, 2]
    sim.vel[:, 2] = V_END - 2 * V_END * (z - P0) / (P1 - P0)
    sim.fixmode[bottom] = 2
    sim.fixmode[top] = 2
    sim.vpresc[bottom, 2] = V_END
    sim.vpresc[top, 2] = -V_END
    return sim, bottom, top


def run_demcut(steps, threads):
    import numba
    numba.set_num_threads(threads)
    sim, bottom, top = build()
    sim.threads = threads
    sim.parallel_min_interactions = 0 if threads > 1 else 10 ** 12
    warm, _, _ = build()              # compile outside the timing
    warm.threads = sim.threads; warm.parallel_min_interactions = sim.parallel_min_interactions
    warm.run(5)
    t = time.perf_counter()
    sim.run(steps)
    wall = time.perf_counter() - t
    f = sim.force_out
    stress = (f[top, 2].sum() - f[bottom, 2].sum()) / (2 * AREA)
    broken = int((sim.kind[:sim.nb] == laws.BROKEN).sum())
    return {"particle_steps_per_s": sim.n * steps / wall, "wall_s": wall, "stress_mpa": stress / 1e6,
            "broken_bonds": broken, "tensile": int(sim.acc[5]), "shear": int(sim.acc[6]),
            "rebuilds": int(sim.n_rebuilds)}


def run_yade(steps, threads):
    exe = shutil.which("yade")
    if exe is None:
        return None
    with tempfile.TemporaryDirectory() as tmp:
        for f in DATA.iterdir():
            shutil.copy(f, tmp)
        env = dict(os.environ, OMP_NUM_THREADS=str(threads), STEPS=str(steps))
        p = subprocess.run([exe, "-n", "-x", f"-j{threads}", "yade_jcfpm_ucs.py"], cwd=tmp, env=env,
                           capture_output=True, text=True, timeout=1800)
    line = [l for l in p.stdout.splitlines() if l.startswith("RESULT")]
    if not line:
        print(p.stdout[-2000:], p.stderr[-2000:])
        return None
    kv = dict(re.findall(r"(\w+)=(\S+)", line[0]))
    return {"particle_steps_per_s": float(kv["particle_steps_per_s"]), "wall_s": float(kv["wall_s"]),
            "stress_mpa": float(kv["stress_end_MPa"]), "bonds_end": int(kv["bonds_end"]),
            "bonds_start": int(kv["bonds_start"])}


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--steps", type=int, default=2000)
    ap.add_argument("--no-yade", action="store_true")
    a = ap.parse_args()
    out = {"threads": {}, "steps": a.steps}
    for th in (1, 2):
        d = run_demcut(a.steps, th)
        y = None if a.no_yade else run_yade(a.steps, th)
        row = {"demcut": d["particle_steps_per_s"], "yade": y and y["particle_steps_per_s"],
               "ratio": (d["particle_steps_per_s"] / y["particle_steps_per_s"]) if y else None,
               "demcut_detail": d, "yade_detail": y}
        out["threads"][str(th)] = row
        print(f"threads={th}: demcut {d['particle_steps_per_s']:.3g} particle-steps/s "
              f"(stress {d['stress_mpa']:.3f} MPa, broken {d['broken_bonds']}), "
              + (f"yade {y['particle_steps_per_s']:.3g} (stress {y['stress_mpa']:.3f} MPa, broken "
                 f"{y['bonds_start'] - y['bonds_end']}), ratio {row['ratio']:.2f}" if y else
                 "YADE not run (not installed or --no-yade)"), flush=True)
        out["stress_mpa"] = d["stress_mpa"]
        out["broken_bonds"] = d["broken_bonds"]
    (HERE / "results").mkdir(exist_ok=True)
    (HERE / "results" / "dem_vs_yade.json").write_text(json.dumps(out, indent=1))
    ok = abs(out["stress_mpa"] - 17.20) / 17.20 < 0.02 and abs(out["broken_bonds"] - 73) <= 5
    print("physics check (17.20 MPa +-2 %, 73 +-5 broken):", "PASS" if ok else "FAIL")


if __name__ == "__main__":
    main()
