"""demcut's damping in the pick tests: the reference study's local damping 0.7 against little local damping with
the grains' normal dashpot (mechanisms/contact_damping.py), on compare's calibration and set-ups.

    .venv/bin/python benchmarks/dem_quasi_static.py [layers, default b] [alpha:zeta,..., default 0.7:0,0.1:0,0.1:0.1]
        [seeds, default 0] [--cut] [--cut-only] [--velocity=M_S] [--fidelity=F]

Each alpha:zeta pair is one run of the indentation (and with --cut of the linear cut; --cut-only runs only the
linear cut) per layer and seed: alpha
the local damping, zeta the dashpot's ratio of critical damping. Every seed's run uses the layer's seed-0
calibration (its virtual tests keep their own damping) on the seed's own packing: one rock, several specimens,
so that the damping settings are compared on the same specimens. Prints one line a run: F-max (compare's rule) or the cut's F-bar-max and mean
force, the depth, whether it chipped, the shares of the pick's work that local damping and the dashpots
(together), friction and kinetic energy took, and the energy balance's error.
Writes benchmarks/results/dem_quasi_static_<layers>_<fidelity>.json, merging runs already there. The wall times
are speed figures only on an idle machine.
"""
import dataclasses
import json
import sys
import time
from pathlib import Path

import demcut
from compare import units
from compare.case import load_study
from compare.metrics import summarize_indentation, summarize_linear_cut
from compare.runner import build_inputs, calibration, energy_shares

HERE = Path(__file__).resolve().parent
STUDY = HERE.parent / "cases" / "chuanyandong"


def one_run(study, layer, test, fidelity, alpha, zeta, seed, velocity):
    _, material = calibration(study, layer, "dem", fidelity, log=lambda *a: None)
    pick, setup, cfg = build_inputs(study, demcut, test, fidelity, velocity=velocity, seed=seed, method="dem")
    setup = dataclasses.replace(setup, local_damping=alpha, contact_damping=zeta, vtk_snapshots=0)
    run = demcut.run_indentation if test == "indentation" else demcut.run_linear_cut
    t0 = time.perf_counter()
    res = run(material, pick, setup)
    wall = time.perf_counter() - t0
    if test == "indentation":
        s = summarize_indentation(res, cfg["drop_fraction"], cfg["min_chip_volume_mm3"] * units.MM3)
        row = {"fmax_kn": s["fmax_kn"], "depth_at_fmax_mm": s["depth_at_fmax_mm"], "chipped": s["chipped"]}
    else:
        s = summarize_linear_cut(res, cfg["steady_from_mm"] * units.MM, cfg["drop_fraction"])
        row = {"fbar_max_kn": s["fmax_kn"], "fmean_kn": s["fmean_kn"], "volume_cm3": s["volume_cm3"],
               "se_kwh_m3": s["se_kwh_m3"]}
    energy = res.info.get("energy") or {}
    row.update({"shares": energy_shares(res.info), "energy_error": energy.get("relative_error"),
                "steps": res.steps, "wall_s": wall})
    return row


def main(argv):
    flags = [a for a in argv if a.startswith("--")]
    args = [a for a in argv if not a.startswith("--")]
    layers = (args[0] if args else "b").split(",")
    pairs = [tuple(float(x) for x in p.split(":")) for p in (args[1] if len(args) > 1 else "0.7:0,0.1:0,0.1:0.1").split(",")]
    seeds = [int(s) for s in (args[2] if len(args) > 2 else "0").split(",")]
    tests = (["linear_cut"] if "--cut-only" in flags else
             ["indentation"] + (["linear_cut"] if "--cut" in flags else []))
    velocity = next((float(a.split("=", 1)[1]) for a in flags if a.startswith("--velocity=")), None)
    fidelity = next((a.split("=", 1)[1] for a in flags if a.startswith("--fidelity=")), "coarse")
    study = load_study(STUDY)
    path = HERE / "results" / f"dem_quasi_static_{'-'.join(layers)}_{fidelity}.json"
    path.parent.mkdir(exist_ok=True)
    out = json.loads(path.read_text()) if path.exists() else {}
    for layer in layers:
        for test in tests:
            for seed in seeds:
                for alpha, zeta in pairs:
                    row = one_run(study, layer, test, fidelity, alpha, zeta, seed, velocity)
                    key = f"{layer} {test} seed {seed} alpha {alpha:g} zeta {zeta:g} v {velocity or 'set-up'}"
                    out[key] = {"date": time.strftime("%Y-%m-%d %H:%M"), **row}
                    path.write_text(json.dumps(out, indent=1))
                    sh = row["shares"]
                    force = (f"F-max {row['fmax_kn']:.3f} kN at {row['depth_at_fmax_mm']:.2f} mm, "
                             f"{'chipped' if row['chipped'] else 'no chip'}" if test == "indentation" else
                             f"F-bar-max {row['fbar_max_kn']:.3f} kN, mean {row['fmean_kn']:.3f} kN, "
                             f"V {row['volume_cm3']:.3f} cm3")
                    print(f"{key}: {force}; damping {sh['damping']:.2f}, friction {sh['friction']:.2f}, kinetic "
                          f"{sh['kinetic']:.3f} of the pick's work; energy error {row['energy_error']:+.2%}; "
                          f"{row['steps']} steps, {row['wall_s']:.0f} s", flush=True)
    print("wrote", path)


if __name__ == "__main__":
    main(sys.argv[1:])
