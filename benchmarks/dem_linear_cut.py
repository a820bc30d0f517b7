"""Linear cut of layer b (calibrated material from dem_calibration_coarse.json) against the paper's
simulated values (F-bar-max 1.5 kN, mean 0.80 kN, V 0.42 cm3 over 20 mm, SE 10 kWh/m3), with the
volume's linearity in displacement. Writes benchmarks/results/dem_linear_cut_<res>mm_ms<s>.json.

    NUMBA_NUM_THREADS=1 .venv/bin/python benchmarks/dem_linear_cut.py [resolution_mm] [mass_scaling] [out_dir]
"""
import json
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent))
from demcut import LinearCutSetup, Pick, run_linear_cut, Material, table5_material  # noqa: E402
from compare.metrics import summarize_linear_cut  # noqa: E402


def main():
    res = float(sys.argv[1]) * 1e-3 if len(sys.argv) > 1 else 1e-3
    ms = float(sys.argv[2]) if len(sys.argv) > 2 else 1.0
    out_dir = sys.argv[3] if len(sys.argv) > 3 else None
    cal = HERE / "results" / "dem_calibration_coarse.json"
    mat = Material(**json.loads(cal.read_text())["b"]["material"]) if cal.exists() else table5_material()

    def prog(step, total, d, f, el):
        if step % 20000 < 400:
            print(f"  {step}/{total} {d*1e3:.2f} mm F {f:.0f} N {el:.0f} s", flush=True)
    r = run_linear_cut(mat, Pick(), LinearCutSetup(resolution=res, mass_scaling=ms, record_every=400),
                       out_dir=out_dir, progress=prog)
    m = summarize_linear_cut(r, 4e-3)
    lin = m["volume_r2"]
    row = {"metrics": m, "volume_linearity": lin, "n": r.n_bodies, "steps": r.steps, "wall_s": r.wall_s,
           "info": {k: v for k, v in r.info.items() if k not in ("setup", "material")}}
    print(json.dumps(row, indent=1, default=float))
    (HERE / "results").mkdir(exist_ok=True)
    (HERE / "results" / f"dem_linear_cut_{res*1e3:.1f}mm_ms{ms:g}.json").write_text(json.dumps(row, indent=1, default=float))


if __name__ == "__main__":
    main()
