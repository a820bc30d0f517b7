"""demcut's time step: how far the bound of demcut/timestep.py is from the true stable step, and whether
results change with the step. Layer b at coarse fidelity, compare's calibration (the one cache).

    .venv/bin/python benchmarks/dem_timestep.py [seeds, e.g. 0-2]

1. The bound against the exact one: the largest eigenvalue of M^-1/2 K M^-1/2 of the bonded linear-cut block
   (scipy's eigsh), and the older per-pair estimate (0.25 min sqrt(m_eff / k)) that set the step before.
2. An elastic indentation to 1.5 mm at three fractions of the bound (0.35, 0.7, 1.0): the force at 0.5, 1.0
   and 1.5 mm and the energy balance. Elastic runs are smooth, so they must agree closely.
3. 5 mm of the linear cut at 0.35 and 0.7 on each seed: mean cutting force, cracks and the energy balance.
   A cut is chaotic, so one seed's two runs differ like two seeds; the test is whether the step's effect is
   within the seed scatter (Welch's t on the per-seed values).
Prints each run; writes benchmarks/results/dem_timestep.json.
"""
import dataclasses
import sys
import time
from pathlib import Path

import numpy as np
from scipy.stats import ttest_ind

from compare.case import load_study
from compare.report import parse_seeds
from compare.runner import build_inputs, calibration, write_json
import demcut
from demcut import cutting, laws
from demcut.timestep import critical_dt, exact_critical_dt

HERE = Path(__file__).resolve().parent
CUT_TRAVEL = 5e-3


def built_cut(material, pick, setup):
    """The linear-cut simulation as built (bonded, before the pick moves)."""
    held = {}
    original = cutting._build

    def keep(*a, **k):
        sim, pk = original(*a, **k)
        held["sim"] = sim
        return sim, pk
    cutting._build = keep
    try:
        cutting.run_linear_cut(material, pick, dataclasses.replace(setup, travel=1e-12))
    finally:
        cutting._build = original
    return held["sim"]


def old_step(sim):
    """The estimate the step came from before timestep.py: 0.25 min sqrt(m_eff / k) over pairs and walls."""
    par, r, m, inertia = sim.par, sim.rad, sim.mass, sim.inertia
    t = np.sqrt(m / (np.pi * r * par[laws.EC])).min()
    i, j = sim.ii, sim.jj
    L = r[i] + r[j]
    rmin = np.minimum(r[i], r[j])
    Rb = par[laws.LAMBDA] * rmin
    kn = np.maximum(np.pi * Rb ** 2 * par[laws.EB] / L, np.pi * rmin ** 2 * par[laws.EC] / L)
    ib = 0.25 * np.pi * Rb ** 4 * par[laws.EB] / L
    t = min(t, np.sqrt(m[i] * m[j] / (m[i] + m[j]) / kn).min())
    krot = ib + kn / par[laws.KRATIO] * np.maximum(r[i], r[j]) ** 2
    t = min(t, np.sqrt(inertia[i] * inertia[j] / (inertia[i] + inertia[j]) / krot).min())
    return 0.25 * t


def run(kind, material, pick, setup, safety):
    t0 = time.monotonic()
    if kind == "elastic":
        res = cutting.run_indentation(material, pick, dataclasses.replace(setup, dt_safety=safety, max_depth=1.5e-3),
                                      elastic=True)
    else:
        res = cutting.run_linear_cut(material, pick, dataclasses.replace(setup, dt_safety=safety, travel=CUT_TRAVEL))
    wall = time.monotonic() - t0
    e = res.info["energy"]
    out = {"safety": safety, "dt_s": res.info["dt"], "steps": res.steps, "wall_s": wall,
           "energy_relative_error": e["relative_error"], "damping_over_work": e["damping"] / e["work"],
           "mean_force_kn": float(res.force_cutting.mean() / 1e3), "fmax_kn": float(res.force_cutting.max() / 1e3),
           "cracks": int(res.cracks_tensile[-1] + res.cracks_shear[-1])}
    if kind == "elastic":
        out["force_kn_at_mm"] = {f"{h:g}": float(np.interp(h * 1e-3, res.displacement, res.force_cutting) / 1e3)
                                 for h in (0.5, 1.0, 1.5)}
    return out


def main():
    seeds = parse_seeds(sys.argv[1] if len(sys.argv) > 1 else "0-2")
    study = load_study(HERE.parent / "cases" / "chuanyandong")
    _, material = calibration(study, "b", "dem", "coarse", log=lambda *a: None)
    pick, cut_setup, _ = build_inputs(study, demcut, "linear_cut", "coarse")
    _, ind_setup, _ = build_inputs(study, demcut, "indentation", "coarse")
    sim = built_cut(material, pick, cut_setup)
    bound = critical_dt(sim, 1.0)
    exact = exact_critical_dt(sim)
    before = old_step(sim)
    summary = {"particles": sim.n, "bonds": sim.nb, "bound_s": bound, "exact_s": exact, "old_step_s": before,
               "exact_over_bound": exact / bound, "new_step_over_old": critical_dt(sim) / before}
    print(f"cut block: {sim.n} particles, {sim.nb} bonds; stable step {exact:.3g} s, bound {bound:.3g} s "
          f"({exact / bound:.2f}x below), old step {before:.3g} s; the default step is {critical_dt(sim) / before:.2f}x "
          "the old one", flush=True)
    summary["elastic"] = []
    for s in (0.35, 0.7, 1.0):
        summary["elastic"].append(run("elastic", material, pick, ind_setup, s))
        r = summary["elastic"][-1]
        print(f"elastic indentation at {s}: F at 0.5/1/1.5 mm " + "/".join(f"{v:.3f}" for v in r["force_kn_at_mm"].values())
              + f" kN, energy error {r['energy_relative_error']:.1e}, {r['steps']} steps, {r['wall_s']:.0f} s", flush=True)
    summary["cut"] = []
    for seed in seeds:
        for s in (0.7, 0.35):
            r = run("cut", material, pick, dataclasses.replace(cut_setup, seed=seed), s)
            r["seed"] = seed
            summary["cut"].append(r)
            print(f"cut seed {seed} at {s}: mean Fc {r['mean_force_kn']:.3f} kN, F-max {r['fmax_kn']:.3f} kN, "
                  f"{r['cracks']} cracks, energy error {r['energy_relative_error']:.1e}, {r['steps']} steps, "
                  f"{r['wall_s']:.0f} s", flush=True)
    for key in ("mean_force_kn", "cracks"):
        a = [r[key] for r in summary["cut"] if r["safety"] == 0.7]
        b = [r[key] for r in summary["cut"] if r["safety"] == 0.35]
        p = float(ttest_ind(a, b, equal_var=False).pvalue) if len(a) > 1 else None
        summary[f"cut_{key}"] = {"at_0.7": float(np.mean(a)), "at_0.35": float(np.mean(b)), "ratio": float(np.mean(a) / np.mean(b)),
                                 "sd_0.35": float(np.std(b, ddof=1)) if len(b) > 1 else None, "welch_p": p}
        print(f"cut {key}: {np.mean(a):.3f} at 0.7 vs {np.mean(b):.3f} at 0.35 (ratio {np.mean(a) / np.mean(b):.3f}, "
              f"Welch p {p if p is None else format(p, '.2f')})")
    steps_per_s = {s: np.mean([r["steps"] / r["wall_s"] for r in summary["cut"] if r["safety"] == s]) for s in (0.7, 0.35)}
    summary["cut_steps_per_s"] = {str(k): float(v) for k, v in steps_per_s.items()}
    (HERE / "results").mkdir(exist_ok=True)
    write_json(HERE / "results" / "dem_timestep.json", summary)


if __name__ == "__main__":
    main()
