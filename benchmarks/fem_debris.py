"""femcut's eroded rock deleted or kept as debris (IndentationSetup / LinearCutSetup.debris_friction): the
indentation F-max to the first chip per layer and tip radius, and the linear cut, with and without it.

    .venv/bin/python benchmarks/fem_debris.py [layers, default b] [frictions, default none,0.5]
        [tip radii in mm, default 0.5] [fidelity, default coarse] [--cut] [--study=FOLDER] [--tip-zone=MM]

"none" is the default model (eroded rock deleted); a number keeps the debris with that grain friction. Each
run calls femcut with compare's set-up and the layer's calibration from the one cache (the calibration does
not depend on the debris, which only the pick tests have). A tip radius other than the pick's (0.5 mm) is the
wear mechanism's (docs/mechanisms.md). --cut also runs the linear cut of each layer at the pick's own tip.
--study runs another study than cases/chuanyandong (e.g. a copy whose [model] switches on other laws).
--tip-zone refines the indentation's elements under the tip to MM (IndentationSetup.tip_resolution).
Prints one line a run: F-max (compare's rule), its depth, whether a chip formed, the steps and the stepping
time, and the energy dissipated in friction (pick and debris) against the pick's work.
Writes benchmarks/results/fem_debris_<study>_<fidelity>_<layers>.json. The wall times are speed figures only on an
idle machine.
"""
import dataclasses
import json
import sys
import time
from pathlib import Path

import numpy as np

import femcut
from compare import units
from compare.case import load_study
from compare.metrics import summarize_indentation, summarize_linear_cut
from compare.runner import build_inputs, calibration
from femcut.mechanisms import Wear

HERE = Path(__file__).resolve().parent


def _friction(text):
    return None if text == "none" else float(text)


def _energy(res):
    e = res.info["energy"]
    return {"work_pick_j": e["work_pick"], "friction_j": e["friction"], "damping_j": e["damping"],
            "kinetic_j": e["kinetic"]}


def indentation(study, layer, fidelity, friction, tip_radius_mm, tip_zone_mm=None):
    _, material = calibration(study, layer, "fem", fidelity, log=lambda *a: None)
    pick, setup, cfg = build_inputs(study, femcut, "indentation", fidelity, method="fem")
    setup = dataclasses.replace(setup, debris_friction=friction, snapshots=0,
                                tip_resolution=None if tip_zone_mm is None else tip_zone_mm * units.MM)
    mech = () if tip_radius_mm == pick.tip_radius * 1e3 else (Wear(tip_radius=tip_radius_mm * units.MM),)
    t0 = time.perf_counter()
    res = femcut.run_indentation(material, pick, setup, mechanisms=mech)
    s = summarize_indentation(res, cfg["drop_fraction"], cfg["min_chip_volume_mm3"] * units.MM3)
    return {"test": "indentation", "layer": layer, "debris_friction": friction, "tip_radius_mm": tip_radius_mm,
            "tip_zone_mm": tip_zone_mm,
            "fmax_kn": s["fmax_kn"], "depth_at_fmax_mm": s.get("depth_at_fmax_mm"), "chipped": s.get("chipped"),
            "steps": res.steps, "stepping_s": res.wall_s, "wall_s": time.perf_counter() - t0,
            "n_eroded": res.info.get("n_eroded"), **_energy(res)}


def linear_cut(study, layer, fidelity, friction):
    _, material = calibration(study, layer, "fem", fidelity, log=lambda *a: None)
    pick, setup, cfg = build_inputs(study, femcut, "linear_cut", fidelity, method="fem")
    setup = dataclasses.replace(setup, debris_friction=friction, snapshots=0)
    t0 = time.perf_counter()
    res = femcut.run_linear_cut(material, pick, setup)
    s = summarize_linear_cut(res, cfg["steady_from_mm"] * units.MM, cfg["drop_fraction"])
    chips = res.info.get("chip_volumes_m3") or []
    return {"test": "linear_cut", "layer": layer, "debris_friction": friction,
            "fbar_max_kn": s["fmax_kn"], "mean_fc_kn": s["fmean_kn"],
            "volume_cm3": float(res.cut_volume[-1]) * 1e6, "chips_10mm3": int(sum(v >= 10e-9 for v in chips)),
            "zero_force_samples": int(np.sum(np.abs(res.force_cutting) < 1.0)), "samples": int(res.force_cutting.size),
            "steps": res.steps, "stepping_s": res.wall_s, "wall_s": time.perf_counter() - t0, **_energy(res)}


def main():
    args = [a for a in sys.argv[1:] if not a.startswith("--")]
    layers = (args[0] if len(args) > 0 else "b").split(",")
    frictions = [_friction(t) for t in (args[1] if len(args) > 1 else "none,0.5").split(",")]
    radii = [float(t) for t in (args[2] if len(args) > 2 else "0.5").split(",")]
    fidelity = args[3] if len(args) > 3 else "coarse"
    folder = next((a.split("=", 1)[1] for a in sys.argv[1:] if a.startswith("--study=")),
                  HERE.parent / "cases" / "chuanyandong")
    study = load_study(Path(folder))
    zone = next((float(a.split("=", 1)[1]) for a in sys.argv[1:] if a.startswith("--tip-zone=")), None)
    rows = []
    for layer in layers:
        for mu in frictions:
            for rt in radii:
                r = indentation(study, layer, fidelity, mu, rt, zone)
                rows.append(r)
                print(f"{layer} indentation debris {mu} r_t {rt} mm{'' if zone is None else f' (tip zone {zone} mm)'}: F-max {r['fmax_kn']:.3f} kN at "
                      f"{r['depth_at_fmax_mm']:.2f} mm, chip {r['chipped']}; {r['steps']} steps, {r['stepping_s']:.0f} s; "
                      f"friction {r['friction_j']:.3f} of the pick's {r['work_pick_j']:.3f} J", flush=True)
            if "--cut" in sys.argv:
                r = linear_cut(study, layer, fidelity, mu)
                rows.append(r)
                print(f"{layer} linear cut debris {mu}: F-bar-max {r['fbar_max_kn']:.3f} kN, mean Fc "
                      f"{r['mean_fc_kn']:.3f} kN, "
                      f"V {r['volume_cm3']:.3f} cm3, chips >= 10 mm3 {r['chips_10mm3']}, samples with Fc < 1 N "
                      f"{r['zero_force_samples']} of {r['samples']}; {r['steps']} steps, {r['stepping_s']:.0f} s; "
                      f"friction {r['friction_j']:.3f} of the pick's {r['work_pick_j']:.3f} J", flush=True)
    zone_tag = "" if zone is None else f"_zone{zone:g}"
    out = HERE / "results" / f"fem_debris_{Path(folder).name}_{fidelity}{zone_tag}_{'-'.join(layers)}.json"
    out.parent.mkdir(exist_ok=True)
    out.write_text(json.dumps({"date": time.strftime("%Y-%m-%d %H:%M"), "study": str(folder),
                               "model": study.setups.get("model", {}), "runs": rows}, indent=1))
    print(f"wrote {out}")


if __name__ == "__main__":
    main()
