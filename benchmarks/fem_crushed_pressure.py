"""What the crushed-zone mechanism buys: femcut with and without `crushed_keeps_pressure` (crushed rock
keeps its pressure and cohesionless frictional shear and stays in place, instead of eroding at d_c =
d_crit), on layer b at coarse fidelity: the linear cut (against the paper's simulated cut) and the
indentation (against Table 4). Writes benchmarks/results/fem_crushed_pressure.json.

    NUMBA_NUM_THREADS=1 .venv/bin/python benchmarks/fem_crushed_pressure.py [cut travel mm, default 10]
"""
import dataclasses
import json
import sys
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
import femcut
from compare import units
from compare.case import load_study
from compare.metrics import summarize_indentation, summarize_linear_cut
from compare.runner import build_inputs, calibration


def main():
    travel = float(sys.argv[1]) if len(sys.argv) > 1 else 10.0
    study = load_study(HERE.parent / "cases" / "chuanyandong")
    base = calibration(study, "b", "fem", "coarse", log=lambda *a: None)[1]
    out = {"travel_mm": travel, "runs": []}
    for keeps in (False, True):
        mat = dataclasses.replace(base, crushed_keeps_pressure=keeps)
        pick, cut, cfg = build_inputs(study, femcut, "linear_cut", "coarse")
        t0 = time.perf_counter()
        res = femcut.run_linear_cut(mat, pick, dataclasses.replace(cut, travel=travel * units.MM))
        m = summarize_linear_cut(res, cfg["steady_from_mm"] * units.MM, cfg["drop_fraction"])
        row = {"crushed_keeps_pressure": keeps, "test": "linear_cut", "wall_s": time.perf_counter() - t0,
               **{k: m[k] for k in ("fmax_kn", "fmean_kn", "fnormal_mean_kn", "volume_cm3", "se_kwh_m3")},
               "chip_volume_cm3": float(res.chip_volume[-1]) / units.CM3}
        out["runs"].append(row)
        print(json.dumps(row), flush=True)
        pick, ind, cfg = build_inputs(study, femcut, "indentation", "coarse")
        t0 = time.perf_counter()
        res = femcut.run_indentation(mat, pick, ind)
        m = summarize_indentation(res, cfg["drop_fraction"], cfg["min_chip_volume_mm3"] * units.MM3)
        row = {"crushed_keeps_pressure": keeps, "test": "indentation", "wall_s": time.perf_counter() - t0,
               **{k: m[k] for k in ("fmax_kn", "chipped", "depth_at_fmax_mm", "volume_cm3")},
               "chip_volume_cm3": m.get("chip_volume_cm3")}
        out["runs"].append(row)
        print(json.dumps(row), flush=True)
    (HERE / "results").mkdir(exist_ok=True)
    (HERE / "results" / "fem_crushed_pressure.json").write_text(json.dumps(out, indent=1))


if __name__ == "__main__":
    main()
