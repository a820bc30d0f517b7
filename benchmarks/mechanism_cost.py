"""What each mechanism costs: one coarse indentation of layer b per mechanism, against the same run with every
mechanism off, in the same process (the brief's goal: at most 1.2x).

Each run goes to the same depth with the chip stop off, so that a mechanism that changes the physics does not
change the travel counted. Two ratios: the run's wall time (what the user pays, including a mechanism's own
steps, e.g. the confining preload) and the wall time per time step (the kernels' overhead).
The run with the mechanisms off is made before and after the others; their mean is the reference, and their
spread says how steady the machine was. Run it alone on an idle machine.
Writes benchmarks/results/mechanism_cost_<method>.json.

    .venv/bin/python benchmarks/mechanism_cost.py [fem|dem] [depth_mm, default 1.5] [fidelity, default coarse]
"""
import dataclasses
import json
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
    for name in MECHANISMS:
        solver.run_indentation(material, pick, warm, mechanisms=solver_mechanisms(
            method, solver, {name: None}, CONDITIONS, study.layer("b"), 0, pick.tip_radius))
    out = {"method": method, "fidelity": fidelity, "depth_mm": depth_mm, "conditions": CONDITIONS, "runs": {}}
    out["runs"]["off_before"] = one_run(solver, material, pick, setup, ())
    for name in MECHANISMS:
        mechs = solver_mechanisms(method, solver, {name: None}, CONDITIONS, study.layer("b"), 0, pick.tip_radius)
        out["runs"][name] = one_run(solver, material, pick, setup, mechs)
        print(f"{method} {name}: {out['runs'][name]['s_per_step'] * 1e3:.3f} ms/step", flush=True)
    out["runs"]["off_after"] = one_run(solver, material, pick, setup, ())
    ref = 0.5 * (out["runs"]["off_before"]["s_per_step"] + out["runs"]["off_after"]["s_per_step"])
    out["reference_spread"] = abs(out["runs"]["off_before"]["s_per_step"] / out["runs"]["off_after"]["s_per_step"] - 1)
    ref_wall = 0.5 * (out["runs"]["off_before"]["wall_s"] + out["runs"]["off_after"]["wall_s"])
    out["ratio_per_step"] = {name: out["runs"][name]["s_per_step"] / ref for name in MECHANISMS}
    out["ratio_wall"] = {name: out["runs"][name]["wall_s"] / ref_wall for name in MECHANISMS}
    print(f"\n{method} ({fidelity}, {depth_mm:g} mm): cost with the mechanism on / off "
          f"(reference spread {out['reference_spread']:.1%})")
    for name in MECHANISMS:
        r, w = out["ratio_per_step"][name], out["ratio_wall"][name]
        print(f"  {name:<12} per step {r:5.2f}x  whole run {w:5.2f}x  {'ok' if max(r, w) <= 1.2 else 'OVER the 1.2x goal'}")
    (HERE / "results").mkdir(exist_ok=True)
    path = HERE / "results" / f"mechanism_cost_{method}.json"
    path.write_text(json.dumps(out, indent=2) + "\n")
    print(f"wrote {path}")


if __name__ == "__main__":
    main()
