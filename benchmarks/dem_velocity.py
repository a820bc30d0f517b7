"""Linear-cut velocity study (0.25-4 m/s): mean cutting force and cut volume; writes
benchmarks/results/dem_velocity_<res>mm.json.

    NUMBA_NUM_THREADS=1 .venv/bin/python benchmarks/dem_velocity.py [resolution_mm] [travel_mm] [mass_scaling]
"""
import json
import sys
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent))
from demcut import LinearCutSetup, Pick, run_linear_cut, Material, table5_material  # noqa: E402
from compare.metrics import fbar_max, mean_over  # noqa: E402


def main():
    res = float(sys.argv[1]) * 1e-3 if len(sys.argv) > 1 else 2e-3
    travel = float(sys.argv[2]) * 1e-3 if len(sys.argv) > 2 else 6e-3
    ms = float(sys.argv[3]) if len(sys.argv) > 3 else 1.0
    vels = [float(v) for v in sys.argv[4].split(",")] if len(sys.argv) > 4 else [0.25, 0.5, 1.0, 2.0, 4.0]
    cal = HERE / "results" / "dem_calibration_coarse.json"
    mat = Material(**json.loads(cal.read_text())["b"]["material"]) if cal.exists() else table5_material()
    out = {}
    for v in vels:
        r = run_linear_cut(mat, Pick(), LinearCutSetup(resolution=res, travel=travel, velocity=v, mass_scaling=ms,
                                                       record_every=200))
        steady = 0.2 * travel
        fm = mean_over(r.displacement, r.force_cutting, steady)
        vol = r.cut_volume[-1]
        row = {"fmean_kn": fm / 1e3, "fbar_max_kn": fbar_max(r.force_cutting)[0] / 1e3,
               "volume_cm3": vol * 1e6, "se_kwh_m3": fm * travel / vol / 3.6e6 if vol > 0 else None,
               "cracks": int(r.cracks_tensile[-1] + r.cracks_shear[-1]), "n": r.n_bodies, "steps": r.steps,
               "wall_s": r.wall_s, "kinetic_fraction": r.info["kinetic_fraction"],
               "energy": r.info["energy"]}
        out[str(v)] = row
        print(v, {k: row[k] for k in ("fmean_kn", "fbar_max_kn", "volume_cm3", "se_kwh_m3", "cracks", "wall_s")},
              "damping/work %.2f" % (row["energy"]["damping"] / row["energy"]["work"]), flush=True)
    (HERE / "results").mkdir(exist_ok=True)
    (HERE / "results" / f"dem_velocity_{res*1e3:.1f}mm_ms{ms:g}.json").write_text(json.dumps(out, indent=1))


if __name__ == "__main__":
    main()
