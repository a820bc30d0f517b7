"""Linear-cut velocity study (0.25-4 m/s): mean cutting force and cut volume; writes
benchmarks/results/dem_velocity_<res>mm_ms<s>_<travel>mm.json.

    NUMBA_NUM_THREADS=1 .venv/bin/python benchmarks/dem_velocity.py [resolution_mm] [travel_mm] [mass_scaling]
        [v1,v2,...]
Each velocity's row is merged into benchmarks/results/dem_velocity_<res>mm_ms<s>_<travel>mm.json as it
finishes, so the velocities can be split over processes.
"""
import json
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
from demcut import LinearCutSetup, Pick, run_linear_cut, Material, table5_material
from compare.metrics import summarize_linear_cut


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
        m = summarize_linear_cut(r, 0.2 * travel)
        row = {"fmean_kn": m["fmean_kn"], "fbar_max_kn": m["fmax_kn"], "fnormal_mean_kn": m["fnormal_mean_kn"],
               "volume_cm3": m["volume_cm3"], "se_kwh_m3": m["se_kwh_m3"], "volume_r2": m["volume_r2"],
               "cracks": int(r.cracks_tensile[-1] + r.cracks_shear[-1]), "n": r.n_bodies, "steps": r.steps,
               "wall_s": r.wall_s, "kinetic_fraction": r.info["kinetic_fraction"],
               "energy": r.info["energy"]}
        out[str(v)] = row
        print(v, {k: row[k] for k in ("fmean_kn", "fbar_max_kn", "volume_cm3", "se_kwh_m3", "cracks", "wall_s")},
              "damping/work %.2f" % (row["energy"]["damping"] / row["energy"]["work"]), flush=True)
        save(res, travel, ms, {str(v): row})


def save(res, travel, ms, rows):
    """Merge rows into the study's JSON (velocities may run in separate processes, one core each)."""
    (HERE / "results").mkdir(exist_ok=True)
    path = HERE / "results" / f"dem_velocity_{res*1e3:.1f}mm_ms{ms:g}_{travel*1e3:g}mm.json"
    old = json.loads(path.read_text()) if path.exists() else {}
    old.update(rows)
    path.write_text(json.dumps(dict(sorted(old.items(), key=lambda kv: float(kv[0]))), indent=1))


if __name__ == "__main__":
    main()
