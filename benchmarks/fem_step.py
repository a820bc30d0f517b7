"""Time femcut's explicit step on a 100k-tet mesh: (a) the elastic internal-force computation, (b) the full
step with damage, erosion bookkeeping and contact, (c) one scipy CSR stiffness matvec; at 1 and 2 threads.

(a) "elastic" is the element loop of one step with damage switched off: strains, stresses and nodal forces
into the per-thread buffers, the like-for-like of the CSR product K u (which also only computes forces).
"elastic_step" is the whole elastic time step through `Simulation.run_chunk` (element loop, sum of the
buffers, contact, damped integration), reported beside it. (b) "full" is the whole time step with damage on.

(b) is timed on two loaded states of the same block:
- "cut" (the one reported as "full"): what a linear cut leaves behind. An eroded groove 4 mm wide and 2 mm
  deep along x up to the pick, damaged rock around it (d_t, d_c > 0 in about 5 % of the elements: the
  1 mm linear cut of layer b has 5.3 % damaged at 20 mm, the 0.5 mm one 2.6 % at 5 mm and 5.3 % at 10 mm),
  the pick in contact at the groove's end moving at 1 m/s, and a displacement field that loads the rock in
  front of the tip past the damage onsets (those elements take the eigenvalue path every step).
- "uniform" (the previous benchmark's state): the top 7.5 mm compressed past the onsets, 46 % of the
  elements damaged. No cut looks like this; kept as a worst case.

Timings on a shared machine are noisy: each quantity is timed in several interleaved rounds and the best
round is kept (contention only ever slows a round down). The load average is recorded. At 1 thread the
process CPU time is recorded too ("cpu_rates"): it is what the same work costs on an idle core, give or
take the cache contention of the other jobs (at 2 threads it would count the threads' waiting as well).

Writes benchmarks/results/fem_step.json: {"threads": {"1": {"elastic": P, "full": P, "csr": P, ...}, ...},
"n_elements": N}, P in element-steps per second.   Run: .venv/bin/python benchmarks/fem_step.py
"""
from __future__ import annotations

import json
import math
import os
import time
from pathlib import Path

import numba
import numpy as np
from skfem import Basis, ElementTetP1, ElementVector, asm
from skfem.models.elasticity import lame_parameters, linear_elasticity

from femcut import Material, Pick
from femcut import explicit as ex
from femcut.contact import apply_contact
from femcut.cutting import cone_radius_at
from femcut.discretise import discretise
from femcut.mesh import box
from femcut.simulation import Simulation

STEPS = 100
ROUNDS = 9
L, D = 0.026, 0.025  # block 26 x 26 x 25 mm, 1 mm cells


def build(n_cells=(26, 26, 25)):
    nx, ny, nz = n_cells  # 26 x 26 x 25 cells x 6 tets = 101,400 tets
    return box(np.linspace(0, L, nx + 1), np.linspace(0, L, ny + 1), np.linspace(-D, 0, nz + 1))


def rock():
    return Material.from_lab(density=2750.0, young=3.1e9, poisson=0.22, bts=4.13e6, cohesion=4.7e6,
                             friction_angle_deg=42.52)


def _fixed_base(sim, disc):
    base = np.nonzero(disc.points[:, 2] < -D + 1e-9)[0]
    for i in range(3):
        sim.prescribe(base, i)
    sim.anchor = base


def uniform_sim(disc, elastic):
    """The previous benchmark's state: the top of the block compressed past the onsets (46 % damaged)."""
    sim = Simulation(disc, rock(), elastic=elastic, damping=0.02)
    _fixed_base(sim, disc)
    x = disc.points
    rng = np.random.default_rng(0)
    weight = np.clip((x[:, 2] + 0.0075) / 0.0075, 0.0, 1.0)[:, None] ** 2
    sim.u[:] = weight * 2.0e-3 * x * np.array([0.6, -0.6, -1.2]) + 1e-7 * rng.normal(size=x.shape)
    if not elastic:
        sim.set_pick(Pick(), (0.013, 0.013, 0.5e-3 - 1e-3), (0, 0, 1), (0, 0, -0.5))
    return sim


def cut_sim(disc, elastic):
    """A block as a linear cut leaves it: groove, damaged rim, pick at the groove's end (see the docstring)."""
    mat = rock()
    sim = Simulation(disc, mat, elastic=elastic, damping=0.02)
    _fixed_base(sim, disc)
    x = disc.points
    xc = x[disc.conn].mean(axis=1)
    xp, yc, depth = 0.018, 0.5 * L, 2e-3  # pick position along the groove, groove centre line, cut depth
    rng = np.random.default_rng(0)
    # displacement: the rock ahead of the tip pushed forward and down, decaying over 2 mm (peak strain about
    # 4 x the tensile onset next to the tip, elastic a few mm away)
    tip = np.array([xp, yc, -depth])
    r2 = np.sum((x - tip) ** 2, axis=1)
    sim.u[:] = 1.5e-5 * np.exp(-r2 / (2e-3) ** 2)[:, None] * np.array([1.0, 0.0, -0.5]) \
        + 1e-8 * rng.normal(size=x.shape)
    if not elastic:
        groove = (xc[:, 0] < xp) & (np.abs(xc[:, 1] - yc) < 2e-3) & (xc[:, 2] > -depth)
        rim = (xc[:, 0] < xp + 1e-3) & (np.abs(xc[:, 1] - yc) < 5e-3) & (xc[:, 2] > -4e-3) & ~groove
        e0t, e0c = mat.tensile_strength / mat.young, mat.compressive_strength / mat.young
        n = int(rim.sum())
        sim.dmt[rim] = rng.uniform(0.0, 0.95, n) * (rng.random(n) < 0.9)
        sim.dmc[rim] = rng.uniform(0.0, 0.95, n) * (rng.random(n) < 0.65)
        sim.kt[rim] = np.where(sim.dmt[rim] > 0, 3.0 * e0t, e0t)
        sim.kc[rim] = np.where(sim.dmc[rim] > 0, 2.0 * e0c, e0c)
        sim.alive[groove] = 0
        sim.cause[groove] = 2
        sim.node_live[:] = np.bincount(disc.conn[sim.alive == 1].ravel(), minlength=disc.n_nodes)
        r_top = cone_radius_at(Pick(), depth)
        centre = (xp - r_top - 0.05e-3, yc, -depth + Pick().tip_radius)
        sim.set_pick(Pick(), centre, (0, 0, 1), (1.0, 0, 0))
    return sim


def chunk_time(sim, steps=STEPS):
    t, c = time.perf_counter(), time.process_time()
    sim.run_chunk(steps, steps)
    return time.perf_counter() - t, time.process_time() - c


def elastic_force_time(sim):
    d = sim.disc
    buf = sim._buffers()
    elo, nlo, nhi, _, _ = sim._blocks(buf.shape[0])
    t, c = time.perf_counter(), time.process_time()
    with numba.parallel_chunksize(1):
        for _ in range(STEPS):
            ex.element_forces(sim.u, d.kconn, d.kgrad, d.vol, sim.eprop, sim.prm, sim.kt, sim.kc, sim.dmt, sim.dmc,
                              sim.alive, sim.cause, sim.crack, buf, elo, nlo, nhi)
    return time.perf_counter() - t, time.process_time() - c


def pieces(sim):
    """Seconds per step of each phase of the full step, called one by one (a profile, not the step)."""
    d = sim.disc
    buf = sim._buffers()
    elo, nlo, nhi, bfirst, bend = sim._blocks(buf.shape[0])
    dt = sim.stable_dt()
    cforce = np.zeros((max(1, sim.cand.size), 3))
    cout = np.zeros(4)
    u, v, kt, kc, dmt, dmc = (a.copy() for a in (sim.u, sim.v, sim.kt, sim.kc, sim.dmt, sim.dmc))
    alive, cause, crack, node_live = sim.alive.copy(), sim.cause.copy(), sim.crack.copy(), sim.node_live.copy()
    out = {}

    def best(f, n=20):
        f()
        b = math.inf
        for _ in range(3):
            t = time.perf_counter()
            for _ in range(n):
                f()
            b = min(b, (time.perf_counter() - t) / n)
        return b

    out["element_loop"] = best(lambda: ex.element_forces(u, d.kconn, d.kgrad, d.vol, sim.eprop, sim.prm, kt, kc, dmt,
                                                         dmc, alive, cause, crack, buf, elo, nlo, nhi))
    out["buffer_clear"] = best(lambda: [buf[b, nlo[b]:nhi[b]].fill(0.0) for b in range(buf.shape[0])])
    out["contact"] = best(lambda: apply_contact(sim.cand, sim.x_ref, u, v, sim.mass, node_live, sim.kpen, sim.pk,
                                                dt, cforce, cout)) if sim.cand.size else 0.0
    out["sum_and_integrate"] = best(lambda: ex.integrate(u, v, buf, nlo, nhi, bfirst, bend, cforce, sim.cslot, sim.res,
                                                         sim.inv_mass, node_live, sim.presc, sim.vpresc, 1.0,
                                                         0.02, 1e-12))
    # erosion bookkeeping is a scan of the index range of the elements that died in the step; the worst
    # case (a scan of every element) bounds it
    out["erosion_scan_all"] = best(lambda: _scan(alive, d.kconn))
    out["n_candidates"] = int(sim.cand.size)
    return out


@numba.njit(cache=True)
def _scan(alive, kconn):
    k = 0
    for e in range(alive.shape[0]):
        if alive[e] == -1:
            k += kconn[e, 0]
    return k


def csr_setup(disc):
    mat = rock()
    lam, mu = lame_parameters(mat.young, mat.poisson)
    k = asm(linear_elasticity(lam, mu), Basis(disc.mesh, ElementVector(ElementTetP1()))).tocsr()
    u = np.random.default_rng(0).normal(size=k.shape[0])
    return k, u


def csr_time(k, u):
    t, c = time.perf_counter(), time.process_time()
    for _ in range(STEPS):
        k @ u
    return time.perf_counter() - t, time.process_time() - c


def damaged_fraction(sim):
    return float(np.mean((sim.alive == 1) & ((sim.dmt > 0) | (sim.dmc > 0))))


def main():
    disc = discretise(build())
    ne = disc.n_elements
    k, uk = csr_setup(disc)
    out = {"threads": {}, "n_elements": ne, "steps_per_round": STEPS, "rounds": ROUNDS,
           "load_before": os.getloadavg()}
    for n in (1, 2):
        numba.set_num_threads(min(n, numba.config.NUMBA_NUM_THREADS))
        sims = {"elastic_step": cut_sim(disc, True), "full": cut_sim(disc, False),
                "uniform": uniform_sim(disc, False)}
        for s in sims.values():
            s.run_chunk(5, 5)  # compile / warm
        frac = {key: damaged_fraction(s) for key, s in sims.items()}
        eroded = float(np.mean(sims["full"].alive != 1))
        best = {key: math.inf for key in ("elastic", "elastic_step", "full", "uniform", "csr")}
        best_cpu = dict(best)

        def keep(key, tc):
            best[key] = min(best[key], tc[0])
            best_cpu[key] = min(best_cpu[key], tc[1])

        for _ in range(ROUNDS):  # interleaved rounds, best of each
            for key, s in sims.items():
                keep(key, chunk_time(s))
            keep("elastic", elastic_force_time(sims["elastic_step"]))
            keep("csr", csr_time(k, uk))
        rate = {key: ne * STEPS / t for key, t in best.items()}
        cpu_rate = {key: ne * STEPS / t for key, t in best_cpu.items()} if n == 1 else None
        prof = pieces(sims["full"])
        rec = {**rate, "damaged_fraction": frac["full"], "eroded_fraction": eroded,
               "damaged_fraction_uniform": frac["uniform"], "full_over_elastic_cost": rate["elastic"] / rate["full"],
               "elastic_over_csr_cost": rate["csr"] / rate["elastic"],
               "elastic_step_over_csr_cost": rate["csr"] / rate["elastic_step"],
               "full_over_elastic_step_cost": rate["elastic_step"] / rate["full"],
               "uniform_over_elastic_cost": rate["elastic"] / rate["uniform"], "pieces_s_per_step": prof,
               "cpu_rates": cpu_rate, "load": os.getloadavg()}
        out["threads"][str(n)] = rec
        m = 1e6
        print(f"{n} thread(s), M element-steps/s: (a) elastic internal force {rate['elastic'] / m:.1f} (whole elastic "
              f"step {rate['elastic_step'] / m:.1f}), (b) full step {rate['full'] / m:.1f} ({frac['full']:.1%} "
              f"damaged, {eroded:.1%} eroded), (c) csr {rate['csr'] / m:.1f}")
        print(f"    (b)/(a) cost {rec['full_over_elastic_cost']:.2f}x (goal <= 2), (a)/(c) cost "
              f"{rec['elastic_over_csr_cost']:.2f}x (goal <= 1.5); whole elastic step/csr "
              f"{rec['elastic_step_over_csr_cost']:.2f}x, full/whole elastic step "
              f"{rec['full_over_elastic_step_cost']:.2f}x; uniform state ({frac['uniform']:.0%} damaged) "
              f"{rate['uniform'] / m:.1f} M/s = {rec['uniform_over_elastic_cost']:.2f}x (a)")
        if cpu_rate:
            print(f"    by CPU time: (a) {cpu_rate['elastic'] / m:.1f}, whole elastic step {cpu_rate['elastic_step'] / m:.1f},"
                  f" (b) {cpu_rate['full'] / m:.1f}, (c) {cpu_rate['csr'] / m:.1f}; (b)/(a) "
                  f"{cpu_rate['elastic'] / cpu_rate['full']:.2f}x, (a)/(c) {cpu_rate['csr'] / cpu_rate['elastic']:.2f}x")
        print("    pieces [ms/step]: " + ", ".join(f"{key} {v * 1e3:.3f}" for key, v in prof.items()
                                                  if key != "n_candidates")
              + f" ({prof['n_candidates']} contact candidates); load {rec['load'][0]:.2f}")
    path = Path(__file__).parent / "results" / "fem_step.json"
    path.parent.mkdir(exist_ok=True)
    path.write_text(json.dumps(out, indent=2))
    print(f"wrote {path} ({ne} elements)")


if __name__ == "__main__":
    main()
