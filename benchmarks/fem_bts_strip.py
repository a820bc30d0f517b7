"""femcut's Brazilian disc and its loading strip: does a wider loaded arc let the crushed-rock law
(Material.crushed_keeps_pressure) be calibrated to layer b without crushed wedges splitting the disc from its
platens? For each (strip half-angle, law), b is calibrated at coarse fidelity with the virtual tests' strip set
to that half-angle (not through compare's cache: the strip is not one of its inputs), then its indentation F-max
with the 0.25 mm tip zone is run for the worn tips given.

    .venv/bin/python benchmarks/fem_bts_strip.py ANGLES [laws: erodes,keeps_pressure] [tip radii in mm, or none]
                                                 [layers, default b]

e.g. `6,12 keeps_pressure 0.5,2`. The default strip is 6 deg (femcut/virtual_tests.py). The Brazilian strength is
read as 2 F / (pi D t) whatever the arc; for a load spread over +-alpha the centre's tension is about
sin(2 alpha) / (2 alpha) of that (Hondros): 0.98 at 6 deg, 0.97 at 12, 0.93 at 20.
Writes benchmarks/results/fem_bts_strip_<angles>_<laws>.json.
"""
import dataclasses
import json
import sys
import time
from pathlib import Path

import femcut
from compare import units
from compare.case import load_study
from compare.metrics import summarize_indentation
from compare.runner import build_inputs, calibration_inputs

HERE = Path(__file__).resolve().parent


def main():
    angles = [float(a) for a in sys.argv[1].split(",")]
    laws = sys.argv[2].split(",") if len(sys.argv) > 2 else ["erodes", "keeps_pressure"]
    radii = [] if len(sys.argv) <= 3 or sys.argv[3] == "none" else [float(r) for r in sys.argv[3].split(",")]
    layers = sys.argv[4].split(",") if len(sys.argv) > 4 else ["b"]
    study0 = load_study(HERE.parent / "cases" / "chuanyandong")
    pick, base, cfg = build_inputs(study0, femcut, "indentation", "coarse")
    setup = dataclasses.replace(base, tip_resolution=0.25 * units.MM)
    out = {"angles": angles, "laws": laws, "tip_radii_mm": radii, "rows": []}
    for law, layer in [(law, layer) for law in laws for layer in layers]:
        study = dataclasses.replace(study0, setups={**study0.setups, "model": {"fem_crushed_rock": law}})
        targets, cal_setup, start = calibration_inputs(study, layer, femcut, "coarse")
        lab = [sp.fmax_kn for sp in study.specimens_of(layer)]
        for angle in angles:
            t0 = time.perf_counter()
            cal = femcut.calibrate(**targets, resolution=cal_setup["resolution_mm"] * units.MM, fidelity="coarse",
                                   start=start, bts_strip_half_angle_deg=angle)
            m = cal.material
            row = {"layer": layer, "law": law, "strip_half_angle_deg": angle, "achieved": cal.achieved,
                   "lab_fmax_kn": lab,
                   "rel_error": {k: cal.achieved[k] / targets[k] - 1 for k in ("ucs", "bts", "young")},
                   "tensile_strength_mpa": m.tensile_strength / 1e6, "cohesion_mpa": m.cohesion / 1e6,
                   "calibration_s": time.perf_counter() - t0, "fmax": []}
            print(f"{layer}, {law}, strip +-{angle:g} deg: UCS {cal.achieved['ucs'] / 1e6:.2f} ({row['rel_error']['ucs']:+.1%}), "
                  f"BTS {cal.achieved['bts'] / 1e6:.2f} ({row['rel_error']['bts']:+.1%}), E "
                  f"{row['rel_error']['young']:+.1%}; fitted ft {row['tensile_strength_mpa']:.2f} MPa (lab BTS "
                  f"{targets['bts'] / 1e6:.2f}), c {row['cohesion_mpa']:.2f} MPa (lab {targets['cohesion'] / 1e6:.2f}); "
                  f"{row['calibration_s']:.0f} s", flush=True)
            for rt in radii:
                t1 = time.perf_counter()
                res = femcut.run_indentation(m, pick, setup, mechanisms=(femcut.Wear(tip_radius=rt * units.MM),))
                s = summarize_indentation(res, cfg["drop_fraction"], cfg["min_chip_volume_mm3"] * units.MM3)
                row["fmax"].append({"tip_radius_mm": rt, "fmax_kn": s["fmax_kn"], "chipped": s["chipped"],
                                    "depth_at_fmax_mm": s["depth_at_fmax_mm"], "wall_s": time.perf_counter() - t1})
                print(f"  tip radius {rt} mm: F-max {s['fmax_kn']:.3f} kN at {s['depth_at_fmax_mm']:.2f} mm (Table 4 "
                      f"mean {sum(lab) / len(lab):.2f}) "
                      f"({'chip' if s['chipped'] else 'NO chip'}; {time.perf_counter() - t1:.0f} s)", flush=True)
            out["rows"].append(row)
            (HERE / "results").mkdir(exist_ok=True)
            name = (f"fem_bts_strip_{sys.argv[1].replace(',', '_')}_{'_'.join(laws)}"
                    + (f"_{'_'.join(layers)}" if layers != ["b"] else "") + ".json")
            (HERE / "results" / name).write_text(json.dumps(out, indent=1, default=float))


if __name__ == "__main__":
    main()
