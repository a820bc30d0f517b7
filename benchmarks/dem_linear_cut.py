"""Linear cut of layer b (calibrated material from dem_calibration_coarse.json) against the paper's
simulated values (F-bar-max 1.5 kN, mean 0.80 kN, V 0.42 cm3 over 20 mm, SE 10 kWh/m3), with the
volume's linearity in displacement. Writes benchmarks/results/dem_linear_cut_<res>mm_ms<s>.json.

    NUMBA_NUM_THREADS=1 .venv/bin/python benchmarks/dem_linear_cut.py [resolution_mm] [mass_scaling]
        [--grade-factor G] [--velocity M_S] [--travel-mm L] [--out DIR]

Paper fidelity (0.5 mm in the cutting zone, graded to 4 x outside it, 20 mm at 1 m/s):
    NUMBA_NUM_THREADS=2 .venv/bin/python benchmarks/dem_linear_cut.py 0.5 16 --grade-factor 4 --out runs/dem-cut-b-paper
"""
import argparse
import json
from pathlib import Path

HERE = Path(__file__).resolve().parent
from demcut import LinearCutSetup, Pick, run_linear_cut, Material, table5_material
from compare.metrics import summarize_linear_cut


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("resolution_mm", nargs="?", type=float, default=1.0)
    ap.add_argument("mass_scaling", nargs="?", type=float, default=1.0)
    ap.add_argument("--grade-factor", type=float, default=LinearCutSetup.grade_factor)
    ap.add_argument("--velocity", type=float, default=LinearCutSetup.velocity)
    ap.add_argument("--travel-mm", type=float, default=LinearCutSetup.travel * 1e3)
    ap.add_argument("--out", default=None)
    a = ap.parse_args()
    res, ms = a.resolution_mm * 1e-3, a.mass_scaling
    cal = HERE / "results" / "dem_calibration_coarse.json"
    mat = Material(**json.loads(cal.read_text())["b"]["material"]) if cal.exists() else table5_material()
    print(f"material: {'calibrated, ' + str(cal) if cal.exists() else 'Table 5 (no calibration file)'}", flush=True)

    def prog(step, total, d, f, el):
        if step % 20000 < 400:
            left = el / max(step, 1) * (total - step)
            print(f"  {step}/{total} {d*1e3:.2f} mm F {f:.0f} N {el:.0f} s, about {left:.0f} s left", flush=True)
    setup = LinearCutSetup(resolution=res, mass_scaling=ms, record_every=400, grade_factor=a.grade_factor,
                           velocity=a.velocity, travel=a.travel_mm * 1e-3)
    r = run_linear_cut(mat, Pick(), setup, out_dir=a.out, progress=prog)
    m = summarize_linear_cut(r, 4e-3)
    lin = m["volume_r2"]
    row = {"metrics": m, "volume_linearity": lin, "n": r.n_bodies, "steps": r.steps, "wall_s": r.wall_s,
           "interrupted": r.interrupted, "grade_factor": a.grade_factor, "velocity": a.velocity,
           "info": {k: v for k, v in r.info.items() if k not in ("setup", "material")}}
    print(json.dumps(row, indent=1, default=float))
    (HERE / "results").mkdir(exist_ok=True)
    tag = f"{res*1e3:.1f}mm_ms{ms:g}"
    if a.grade_factor != LinearCutSetup.grade_factor:
        tag += f"_g{a.grade_factor:g}"
    if a.velocity != LinearCutSetup.velocity:
        tag += f"_v{a.velocity:g}"
    (HERE / "results" / f"dem_linear_cut_{tag}.json").write_text(json.dumps(row, indent=1, default=float))


if __name__ == "__main__":
    main()
