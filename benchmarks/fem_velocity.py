"""Velocity study of the femcut linear cut (layer b): 0.25, 0.5, 1, 2, 4 m/s.

Takes layer b's calibration at `--fidelity` (coarse: 1 mm) from compare's one calibration cache (calibrating
once if it is not there), then cuts `--travel` mm at each speed with that fidelity's set-up and reduces every
history with compare's metrics. Writes benchmarks/results/fem_velocity.json.
Run: .venv/bin/python benchmarks/fem_velocity.py --travel 8 --fidelity coarse
"""
from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import femcut
from compare.case import load_study
from compare.metrics import summarize_linear_cut
from compare.runner import calibration

STUDY = Path(__file__).resolve().parents[1] / "cases" / "chuanyandong"


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--travel", type=float, default=8.0, help="mm")
    ap.add_argument("--fidelity", default="coarse", choices=("smoke", "coarse", "paper"))
    ap.add_argument("--speeds", default="0.25,0.5,1,2,4")
    args = ap.parse_args()
    study = load_study(STUDY)
    _, material = calibration(study, "b", "fem", args.fidelity)
    args.resolution = study.test_setup("linear_cut", args.fidelity)["resolution_mm"]
    rows = []
    for v in (float(s) for s in args.speeds.split(",")):
        t0 = time.perf_counter()
        setup = femcut.LinearCutSetup(resolution=args.resolution * 1e-3, velocity=v, travel=args.travel * 1e-3)
        res = femcut.run_linear_cut(material, femcut.Pick(), setup)
        m = summarize_linear_cut(res, steady_from=min(4e-3, 0.4 * args.travel * 1e-3))
        rows.append({"velocity_m_s": v, "wall_s": time.perf_counter() - t0, "n_elements": res.n_bodies,
                     "steps": res.steps, "kinetic_fraction": res.info["kinetic_fraction"],
                     **{k: m[k] for k in ("fmax_kn", "fpeak_kn", "fmean_kn", "fnormal_mean_kn", "volume_cm3",
                                          "se_kwh_m3", "volume_r2")},
                     "chip_volume_cm3": float(res.chip_volume[-1]) * 1e6 if len(res.chip_volume) else 0.0,
                     "eroded_volume_cm3": res.info["eroded_volume_m3"] * 1e6,
                     "cracks_tensile": int(res.cracks_tensile[-1]), "cracks_shear": int(res.cracks_shear[-1]),
                     "energy": res.info["energy"]})
        print(json.dumps(rows[-1]), flush=True)
    out = Path(__file__).parent / "results" / "fem_velocity.json"
    out.parent.mkdir(exist_ok=True)
    out.write_text(json.dumps({"travel_mm": args.travel, "resolution_mm": args.resolution, "fidelity": args.fidelity, "runs": rows}, indent=2))


if __name__ == "__main__":
    main()
