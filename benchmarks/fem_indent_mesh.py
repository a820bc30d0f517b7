"""Mesh objectivity of femcut's indentation F-max (first chip, compare's chip rule): one layer, the
coarse calibration (the crack band carries it to other element sizes), fine-zone element sizes given. The
study's model, but uniform rock (its fem_strength_cov, if any, is left out).
Writes benchmarks/results/fem_indent_mesh_<layer>.json.

    .venv/bin/python benchmarks/fem_indent_mesh.py [layer] [sizes in mm, comma-separated]
    e.g. .venv/bin/python benchmarks/fem_indent_mesh.py b 1.5,1.0,0.75
"""
import dataclasses
import json
import sys
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
import femcut
from compare import units
from compare.case import load_study, without_model
from compare.metrics import summarize_indentation
from compare.runner import build_inputs, calibration


def main():
    layer = sys.argv[1] if len(sys.argv) > 1 else "b"
    sizes = [float(x) for x in (sys.argv[2] if len(sys.argv) > 2 else "1.5,1.0,0.75").split(",")]
    study = load_study(HERE.parent / "cases" / "chuanyandong")
    # uniform rock: a strength draw per element would change with the mesh, and mix the draw into the mesh check
    study = without_model(study, "fem_strength_cov")
    material = calibration(study, layer, "fem", "coarse", log=lambda *a: None)[1]
    pick, setup, cfg = build_inputs(study, femcut, "indentation", "coarse", layer=study.layer(layer))
    out = {"layer": layer, "runs": []}
    for h in sizes:
        t0 = time.perf_counter()
        res = femcut.run_indentation(material, pick, dataclasses.replace(setup, resolution=h * units.MM),
                                     out_dir=f"runs/fem_indent_mesh/{layer}/{h}mm")
        m = summarize_indentation(res, cfg["drop_fraction"], cfg["min_chip_volume_mm3"] * units.MM3)
        row = {"resolution_mm": h, "fmax_kn": m["fmax_kn"], "chipped": m["chipped"],
               "depth_at_fmax_mm": m["depth_at_fmax_mm"], "chip_volume_cm3": m.get("chip_volume_cm3"),
               "n_elements": res.n_bodies, "steps": res.steps, "wall_s": time.perf_counter() - t0}
        out["runs"].append(row)
        print(f"{layer} at {h} mm: F-max {row['fmax_kn']:.3f} kN at {row['depth_at_fmax_mm']:.2f} mm "
              f"({'chip ' + format(row['chip_volume_cm3'] or 0, '.2f') + ' cm3' if row['chipped'] else 'NO chip'}), "
              f"{res.n_bodies} elements, {res.steps} steps, {row['wall_s']:.0f} s", flush=True)
    f = [r["fmax_kn"] for r in out["runs"]]
    out["change_between_last_two"] = f[-1] / f[-2] - 1 if len(f) > 1 else None
    (HERE / "results").mkdir(exist_ok=True)
    (HERE / "results" / f"fem_indent_mesh_{layer}.json").write_text(json.dumps(out, indent=1))


if __name__ == "__main__":
    main()
