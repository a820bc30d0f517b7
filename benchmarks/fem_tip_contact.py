"""The first few tenths of a millimetre of femcut's coarse indentation: what the rock under the tip carries.

For each layer, three runs of the same coarse indentation, each on the layer's own calibration, run to DEPTH
without the chip stop: the elastic mesh (`elastic=True`), the default law (crushed elements erode), and the law
whose crushed core keeps its pressure (`[model] fem_crushed_rock = "keeps_pressure"`, calibrated with it; the
study is changed in memory, not copied). Per sample it prints the pick's axial force, the tensile and shear
crack counts and the chip volume, and per run the largest force before the first chip with the mean pressure
it puts on the pick's section at that depth (F / (pi r^2), r the worn-tip-aware section radius), as a multiple
of the layer's lab UCS.

    .venv/bin/python benchmarks/fem_tip_contact.py [layers, default aD,b] [depth_mm, default 0.4] [--every=N]

Writes benchmarks/results/fem_tip_contact_<layers>.json. The wall times are speed figures only on an idle machine.
"""
import dataclasses
import json
import math
import sys
import time
from pathlib import Path

import numpy as np

import femcut
from compare import units
from compare.case import load_study
from compare.runner import build_inputs, calibration
from femcut.cutting import cone_radius_at

HERE = Path(__file__).resolve().parent
STUDY = HERE.parent / "cases" / "chuanyandong"
LAWS = (("elastic", "erodes", True), ("erodes", "erodes", False), ("keeps_pressure", "keeps_pressure", False))


def with_law(study, law):
    model = {**study.setups.get("model", {})}
    if law == "keeps_pressure":
        model["fem_crushed_rock"] = law
    return dataclasses.replace(study, setups={**study.setups, "model": model})


def one_run(study, layer, depth, elastic):
    _, material = calibration(study, layer, "fem", "coarse", log=lambda *a: None)
    pick, setup, _ = build_inputs(study, femcut, "indentation", "coarse", method="fem")
    setup = dataclasses.replace(setup, snapshots=0, max_depth=depth, stop_after_drop=False)
    t0 = time.perf_counter()
    res = femcut.run_indentation(material, pick, setup, elastic=elastic)
    d = np.asarray(res.displacement)
    f = np.asarray(res.force_cutting)
    chip = np.asarray(res.chip_volume)
    first = int(np.argmax(chip > 0)) if (chip > 0).any() else d.size
    i = int(np.argmax(f[:first])) if first > 0 else 0
    r = cone_radius_at(pick, d[i])
    ucs = study.layers[layer].properties["ucs_mpa"]
    return {
        "tensile_strength_mpa": material.tensile_strength / units.MPA, "cohesion_mpa": material.cohesion / units.MPA,
        "young_gpa": material.young / 1e9,
        "fmax_before_chip_kn": float(f[i]) / units.KN, "at_depth_mm": float(d[i]) / units.MM,
        "chip_at_mm": float(d[first]) / units.MM if first < d.size else None,
        "chip_volume_mm3": float(chip[-1]) / units.MM3,
        "mean_pressure_over_ucs": float(f[i]) / (math.pi * r * r) / (ucs * units.MPA) if r > 0 else math.inf,
        "n_eroded": res.info.get("n_eroded"), "steps": res.steps, "wall_s": time.perf_counter() - t0,
        "samples": {"depth_mm": (d / units.MM).tolist(), "force_kn": (f / units.KN).tolist(),
                    "cracks_tensile": np.asarray(res.cracks_tensile).tolist(),
                    "cracks_shear": np.asarray(res.cracks_shear).tolist(),
                    "chip_volume_mm3": (chip / units.MM3).tolist()},
    }


def main(argv):
    flags = [a for a in argv if a.startswith("--")]
    args = [a for a in argv if not a.startswith("--")]
    layers = (args[0] if args else "aD,b").split(",")
    depth = float(args[1]) * units.MM if len(args) > 1 else 0.4 * units.MM
    every = next((int(a.split("=", 1)[1]) for a in flags if a.startswith("--every=")), 2)
    study0 = load_study(STUDY)
    out = {"date": time.strftime("%Y-%m-%d %H:%M"), "depth_mm": depth / units.MM, "layers": {}}
    for layer in layers:
        runs = {name: one_run(with_law(study0, law), layer, depth, elastic) for name, law, elastic in LAWS}
        out["layers"][layer] = runs
        print(f"\n{layer}: " + "; ".join(
            f"{k} E {v['young_gpa']:.2f} GPa ft {v['tensile_strength_mpa']:.2f} c {v['cohesion_mpa']:.2f} MPa"
            for k, v in runs.items() if k != "elastic"))
        print("depth mm | " + " | ".join(f"{k}: F kN (tensile, shear cracks) chip mm3" for k in runs))
        n = len(runs["elastic"]["samples"]["depth_mm"])
        for j in range(0, n, every):
            cells = []
            for v in runs.values():
                s = v["samples"]
                if j < len(s["depth_mm"]):
                    cells.append(f"{s['force_kn'][j]:7.3f} ({s['cracks_tensile'][j]}, {s['cracks_shear'][j]}) "
                                 f"{s['chip_volume_mm3'][j]:.0f}")
            print(f"{runs['elastic']['samples']['depth_mm'][j]:.3f} | " + " | ".join(cells))
        for k, v in runs.items():
            print(f"  {k}: F-max before the chip {v['fmax_before_chip_kn']:.3f} kN at {v['at_depth_mm']:.3f} mm "
                  f"({v['mean_pressure_over_ucs']:.1f} x UCS on the pick's section), chip at {v['chip_at_mm']} mm "
                  f"({v['chip_volume_mm3']:.0f} mm3), {v['n_eroded']} eroded, {v['wall_s']:.0f} s")
    path = HERE / "results" / f"fem_tip_contact_{'-'.join(layers)}.json"
    path.parent.mkdir(exist_ok=True)
    path.write_text(json.dumps(out, indent=1))
    print("wrote", path)


if __name__ == "__main__":
    main(sys.argv[1:])
