"""Indentation model-region convergence: fmax (compare.metrics.indentation_fmax) for growing
modelled regions around the indentation point. Writes benchmarks/results/dem_indent_region.json.

    NUMBA_NUM_THREADS=1 .venv/bin/python benchmarks/dem_indent_region.py [resolution_mm] [layer]
"""
import json
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
from demcut import IndentationSetup, Pick, run_indentation, table5_material, Material
from compare.metrics import indentation_fmax


def main():
    res = float(sys.argv[1]) * 1e-3 if len(sys.argv) > 1 else 2e-3
    mat = table5_material()
    cal = HERE / "results" / "dem_calibration_coarse.json"
    if cal.exists() and "b" in json.loads(cal.read_text()):
        mat = Material(**json.loads(cal.read_text())["b"]["material"])
    out = {}
    for region in [(0.020, 0.020, 0.016), (0.028, 0.028, 0.024), (0.040, 0.040, 0.032)]:  # same grains: cropped from one packing
        r = run_indentation(mat, Pick(), IndentationSetup(resolution=res, model_region=region))
        fmax, _, chipped = indentation_fmax(r.force_cutting)
        out["x".join(f"{v*1e3:.0f}" for v in region)] = {"fmax_kn": fmax / 1e3, "n": r.n_bodies,
                                                          "wall_s": r.wall_s, "chipped": chipped}
        print(region, f"fmax {fmax/1e3:.3f} kN  n {r.n_bodies}  {r.wall_s:.0f}s", flush=True)
    (HERE / "results").mkdir(exist_ok=True)
    (HERE / "results" / f"dem_indent_region_{res*1e3:.1f}mm.json").write_text(json.dumps(out, indent=1))


if __name__ == "__main__":
    main()
