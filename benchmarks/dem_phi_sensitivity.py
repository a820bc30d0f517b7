"""Which of demcut's micro-parameters moves the triaxial friction angle: layer b's coarse calibration (the study's
default model, through compare), with one parameter changed at a time and not calibrated again, run through
the virtual UCS, Brazilian and triaxial (5 and 10 MPa) tests.

    NUMBA_NUM_THREADS=1 .venv/bin/python benchmarks/dem_phi_sensitivity.py [layer, default b]

Parameters: the bonds' friction angle phi_b (Table 5: 20 deg), the grain friction mu (0.2) and the rolling
resistance mu_r (0). Writes benchmarks/results/dem_phi_sensitivity_<layer>.json.
"""
import dataclasses
import json
import sys
import time
from pathlib import Path

import demcut
from compare import units
from compare.case import load_study
from compare.lab import triaxial_fit
from compare.runner import calibration

HERE = Path(__file__).resolve().parent
CHANGES = [("calibrated", {}),
           ("bond_friction_angle_deg", {"bond_friction_angle_deg": 35.0}),
           ("bond_friction_angle_deg", {"bond_friction_angle_deg": 50.0}),
           ("friction", {"friction": 0.5}),
           ("friction", {"friction": 0.8}),
           ("rolling_resistance", {"rolling_resistance": 0.1}),
           ("rolling_resistance", {"rolling_resistance": 0.3}),
           ("friction + rolling", {"friction": 0.5, "rolling_resistance": 0.3})]


def main():
    layer = sys.argv[1] if len(sys.argv) > 1 else "b"
    study = load_study(HERE.parent / "cases" / "chuanyandong")
    res = study.setups["fidelity"]["coarse"]["resolution_mm"] * units.MM
    _, base = calibration(study, layer, "dem", "coarse", log=lambda *a: None)
    out = {"layer": layer, "base": dataclasses.asdict(base), "rows": []}
    for name, change in CHANGES:
        mat = dataclasses.replace(base, **change)
        t0 = time.perf_counter()
        ucs = demcut.virtual_test(mat, "ucs", resolution=res, fidelity="coarse")
        bts = demcut.virtual_test(mat, "bts", resolution=res, fidelity="coarse")
        tri = [demcut.virtual_test(mat, "triaxial", confining_stress=p * units.MPA, resolution=res, fidelity="coarse")
               for p in (5.0, 10.0)]
        fit = triaxial_fit([0.0, 5.0, 10.0], [ucs.peak / 1e6] + [t.peak / 1e6 for t in tri])
        row = {"change": change, "ucs_mpa": ucs.peak / 1e6, "bts_mpa": bts.peak / 1e6,
               "triaxial_mpa": [t.peak / 1e6 for t in tri], "phi_deg": fit.friction_angle_deg,
               "cohesion_mpa": fit.cohesion, "wall_s": time.perf_counter() - t0}
        out["rows"].append(row)
        print(f"{layer} {name} {change}: UCS {row['ucs_mpa']:.2f}, BTS {row['bts_mpa']:.2f}, triaxial "
              f"{row['triaxial_mpa'][0]:.2f} / {row['triaxial_mpa'][1]:.2f} MPa at 5 / 10; phi {row['phi_deg']:.1f} "
              f"deg, c {row['cohesion_mpa']:.2f} MPa ({row['wall_s']:.0f} s)", flush=True)
        (HERE / "results").mkdir(exist_ok=True)
        (HERE / "results" / f"dem_phi_sensitivity_{layer}.json").write_text(json.dumps(out, indent=1))


if __name__ == "__main__":
    main()
