"""Time femcut's explicit step on a 100k-tet mesh: (a) elastic internal force step, (b) full step with
damage, erosion bookkeeping and contact, (c) one scipy CSR stiffness matvec; at 1 and 2 threads.

Writes benchmarks/results/fem_step.json: {"threads": {"1": {"elastic": P, "full": P, "csr": P}, ...},
"n_elements": N}, P in element-steps per second.   Run: .venv/bin/python benchmarks/fem_step.py
"""
from __future__ import annotations

import json
import time
from pathlib import Path

import numba
import numpy as np
from skfem import Basis, ElementTetP1, ElementVector, asm
from skfem.models.elasticity import lame_parameters, linear_elasticity

from femcut import Material, Pick
from femcut.discretise import discretise
from femcut.mesh import box
from femcut.simulation import Simulation

STEPS = 200


def build(n_cells=(26, 26, 25)):
    nx, ny, nz = n_cells  # 26 x 26 x 25 cells x 6 tets = 101,400 tets
    return box(np.linspace(0, 0.026, nx + 1), np.linspace(0, 0.026, ny + 1), np.linspace(-0.025, 0, nz + 1))


def rock():
    return Material.from_lab(density=2750.0, young=3.1e9, poisson=0.22, bts=4.13e6, cohesion=4.7e6,
                             friction_angle_deg=42.52)


def loaded_sim(disc, elastic):
    """A compressed, partly damaged block with the pick pressed into its top: every branch is live."""
    mat = rock()
    sim = Simulation(disc, mat, elastic=elastic, damping=0.02)
    x = disc.points
    base = np.nonzero(x[:, 2] < -0.025 + 1e-9)[0]
    for i in range(3):
        sim.prescribe(base, i)
    sim.anchor = base
    # a strain field that puts about 30 % of the elements (the top of the block) past the damage
    # onsets, as in a cut where damage is confined to the zone around the pick
    rng = np.random.default_rng(0)
    weight = np.clip((x[:, 2] + 0.0075) / 0.0075, 0.0, 1.0)[:, None] ** 2
    sim.u[:] = weight * 2.0e-3 * x * np.array([0.6, -0.6, -1.2]) + 1e-7 * rng.normal(size=x.shape)
    if not elastic:
        sim.set_pick(Pick(), (0.013, 0.013, 0.5e-3 - 1e-3), (0, 0, 1), (0, 0, -0.5))
    return sim


def rate(sim, steps=STEPS):
    sim.run_chunk(5, 5)  # compile / warm
    t = time.perf_counter()
    sim.run_chunk(steps, steps)
    return sim.disc.n_elements * steps / (time.perf_counter() - t)


def csr_rate(disc, reps=50):
    mat = rock()
    lam, mu = lame_parameters(mat.young, mat.poisson)
    k = asm(linear_elasticity(lam, mu), Basis(disc.mesh, ElementVector(ElementTetP1()))).tocsr()
    u = np.random.default_rng(0).normal(size=k.shape[0])
    k @ u
    t = time.perf_counter()
    for _ in range(reps):
        k @ u
    return disc.n_elements * reps / (time.perf_counter() - t)


def main():
    disc = discretise(build())
    out = {"threads": {}, "n_elements": disc.n_elements}
    csr = csr_rate(disc)
    for n in (1, 2):
        numba.set_num_threads(min(n, numba.config.NUMBA_NUM_THREADS))
        el = rate(loaded_sim(disc, True))
        full_sim = loaded_sim(disc, False)
        full = rate(full_sim)
        damaged = float(np.mean((full_sim.dmt > 0) | (full_sim.dmc > 0)))
        out["threads"][str(n)] = {"elastic": el, "full": full, "csr": csr, "damaged_fraction": damaged}
        print(f"{n} thread(s): elastic {el / 1e6:.1f} M el-steps/s, full {full / 1e6:.1f}, csr {csr / 1e6:.1f}; "
              f"full/elastic cost {el / full:.2f}x, elastic/csr cost {csr / el:.2f}x "
              f"({damaged:.0%} of elements damaged)")
    path = Path(__file__).parent / "results" / "fem_step.json"
    path.parent.mkdir(exist_ok=True)
    path.write_text(json.dumps(out, indent=2))
    print(f"wrote {path} ({disc.n_elements} elements)")


if __name__ == "__main__":
    main()
