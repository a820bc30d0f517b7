"""What each mechanism costs: one coarse indentation of layer b per mechanism, against the same run with every
mechanism off, in the same process (the brief's goal: at most 1.2x).

Each run goes to the same depth with the chip stop off, so that a mechanism that changes the physics does not
change the travel counted. Two ratios: the run's wall time (what the user pays, including a mechanism's own
steps, e.g. the confining preload) and the wall time per time step (the kernels' overhead).
The run with the mechanisms off is made between every two mechanism runs (off, m1, off, m2, ..., off), and each
mechanism run is measured against the mean of the two off runs beside it: a machine whose speed drifts over
minutes (this one's did by 15 % within one benchmark) then moves both sides of a ratio alike. The spread of all
the off runs says how steady the machine was. Run it alone on an idle machine.
Writes benchmarks/results/mechanism_cost_<method>.json (with every mechanism, once each), or
mechanism_cost_<method>_<names>.json.

    .venv/bin/python benchmarks/mechanism_cost.py [fem|dem] [depth_mm, default 1.5] [fidelity, default coarse]
                                                  [mechanisms, comma-separated, default all] [repeats, default 1]
"""
import dataclasses
import json
import statistics
import sys
import time
from pathlib import Path

from compare import runner
from compare.case import load_study
from compare.conditions import solver_mechanisms
from compare.inputs import MECHANISMS

HERE = Path(__file__).resolve().parent
STUDY = HERE.parent / "cases" / "chuanyandong"
# one condition per mechanism, each within the reference study's range of tests
CONDITIONS = {"confining_stress_mpa": 5.0, "water_state": "saturated", "joint_spacing_mm": 20.0,
              "tip_radius_mm": 1.0, "loading_rate_mm_s": 1.0}


def one_run(solver, material, pick, setup, mechs):
    t0 = time.perf_counter()
    res = solver.run_indentation(material, pick, setup, mechanisms=mechs)
    wall = time.perf_counter() - t0
    return {"wall_s": wall, "steps": int(res.steps), "s_per_step": wall / max(int(res.steps), 1),
            "fmax_kn": float(max(res.force_cutting, default=0.0)) / 1e3}


def main():
    method = sys.argv[1] if len(sys.argv) > 1 else "fem"
    depth_mm = float(sys.argv[2]) if len(sys.argv) > 2 else 1.5
    fidelity = sys.argv[3] if len(sys.argv) > 3 else "coarse"
    names = sys.argv[4].split(",") if len(sys.argv) > 4 else list(MECHANISMS)
    repeats = int(sys.argv[5]) if len(sys.argv) > 5 else 1
    unknown = [n for n in names if n not in MECHANISMS]
    if unknown or repeats < 1:
        sys.exit(f"mechanism_cost.py: unknown mechanism {unknown} (known: {', '.join(MECHANISMS)}) or repeats < 1")
    study = load_study(STUDY)
    solver = runner.solver_module(method)
    _, material = runner.calibration(study, "b", method, fidelity, 0)
    pick, setup, _ = runner.build_inputs(study, solver, "indentation", fidelity, method=method)
    changes = {"max_depth": depth_mm * 1e-3}
    for stop in ("stop_after_drop", "stop_at_chip"):           # the same travel in every run
        if stop in {f.name for f in dataclasses.fields(setup)}:
            changes[stop] = False
    setup = dataclasses.replace(setup, **changes)
    warm = dataclasses.replace(setup, max_depth=0.2e-3)
    # compile every kernel variant first, and make one whole run without mechanisms that is not counted: the
    # first run of a process pays one-time costs beyond compiling (a demcut reference run took 21.0 s first and
    # 16.0 s last over 1 mm, with only a 0.2 mm warm-up before it)
    solver.run_indentation(material, pick, setup, mechanisms=())
    for name in names:
        solver.run_indentation(material, pick, warm, mechanisms=solver_mechanisms(
            method, solver, {name: None}, CONDITIONS, study.layer("b"), 0, pick.tip_radius))
    out = {"method": method, "fidelity": fidelity, "depth_mm": depth_mm, "conditions": CONDITIONS,
           "mechanisms": names, "repeats": repeats, "runs": []}
    runs = out["runs"]
    runs.append({"label": "off", **one_run(solver, material, pick, setup, ())})
    for _ in range(repeats):
        for name in names:
            mechs = solver_mechanisms(method, solver, {name: None}, CONDITIONS, study.layer("b"), 0, pick.tip_radius)
            runs.append({"label": name, **one_run(solver, material, pick, setup, mechs)})
            runs.append({"label": "off", **one_run(solver, material, pick, setup, ())})
            print(f"{method} {name}: {runs[-2]['s_per_step'] * 1e3:.3f} ms/step; off beside it "
                  f"{runs[-3]['s_per_step'] * 1e3:.3f}, {runs[-1]['s_per_step'] * 1e3:.3f}", flush=True)
    off = [r["s_per_step"] for r in runs if r["label"] == "off"]
    out["reference_spread"] = (max(off) - min(off)) / (sum(off) / len(off))
    per_step = {name: [] for name in names}
    wall = {name: [] for name in names}
    for i, r in enumerate(runs):
        if r["label"] != "off":
            before, after = runs[i - 1], runs[i + 1]
            per_step[r["label"]].append(r["s_per_step"] / (0.5 * (before["s_per_step"] + after["s_per_step"])))
            wall[r["label"]].append(r["wall_s"] / (0.5 * (before["wall_s"] + after["wall_s"])))
    out["ratio_per_step"] = {name: statistics.median(v) for name, v in per_step.items()}
    out["ratio_wall"] = {name: statistics.median(v) for name, v in wall.items()}
    out["ratio_per_step_each"], out["ratio_wall_each"] = per_step, wall
    print(f"\n{method} ({fidelity}, {depth_mm:g} mm): cost with the mechanism on / off, each against the off runs "
          f"beside it{', median of ' + str(repeats) if repeats > 1 else ''} (spread of the {len(off)} off runs "
          f"{out['reference_spread']:.1%})")
    for name in names:
        r, w = out["ratio_per_step"][name], out["ratio_wall"][name]
        each = "" if repeats == 1 else "  (" + ", ".join(f"{x:.2f}" for x in per_step[name]) + ")"
        print(f"  {name:<12} per step {r:5.2f}x  whole run {w:5.2f}x  "
              f"{'ok' if max(r, w) <= 1.2 else 'OVER the 1.2x goal'}{each}")
    (HERE / "results").mkdir(exist_ok=True)
    tag = "" if (names == list(MECHANISMS) and repeats == 1) else "_" + "_".join(names) + (
        f"_x{repeats}" if repeats > 1 else "")
    path = HERE / "results" / f"mechanism_cost_{method}{tag}.json"
    path.write_text(json.dumps(out, indent=2) + "\n")
    print(f"wrote {path}")


if __name__ == "__main__":
    main()
