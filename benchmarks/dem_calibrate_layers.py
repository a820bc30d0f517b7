"""Calibrate demcut to the study's layers (layers.toml, Table 3) at a fidelity, through compare's one calibration
cache; writes benchmarks/results/dem_calibration_<fidelity>.json and prints a table.

    NUMBA_NUM_THREADS=1 .venv/bin/python benchmarks/dem_calibrate_layers.py [coarse] [layers...]
"""
import json
import sys
from pathlib import Path

from compare.case import load_study
from compare.runner import calibration, write_json

HERE = Path(__file__).resolve().parent
STUDY = HERE.parent / "cases" / "chuanyandong"


def main():
    fid = sys.argv[1] if len(sys.argv) > 1 else "coarse"
    study = load_study(STUDY)
    layers = sys.argv[2:] or list(study.layers)
    out_path = HERE / "results" / f"dem_calibration_{fid}.json"
    out_path.parent.mkdir(exist_ok=True)
    for name in layers:
        data, _ = calibration(study, name, "dem", fid, log=lambda *a: None)
        # re-read before writing: several layers may be calibrated by parallel processes
        out = json.loads(out_path.read_text()) if out_path.exists() else {}
        out[name] = data
        write_json(out_path, out)
        t = data["targets"]
        print(f"{name}: UCS {data['ucs_mpa']:.2f}/{t['ucs_mpa']} BTS {data['bts_mpa']:.2f}/{t['bts_mpa']} "
              f"E {data['e_gpa']:.2f}/{t['e_gpa']} ratio {data['ucs_bts_ratio']['achieved']:.2f}/"
              f"{data['ucs_bts_ratio']['target']:.2f} iters {len(data['iterations'])} {data['wall_s']:.0f} s "
              f"{data['notes']}", flush=True)


if __name__ == "__main__":
    main()
