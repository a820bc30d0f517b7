"""One femcut linear cut (or indentation) with a material from a calibration.json, reduced with
compare's metrics; prints the metrics, wall time and element count, writes them as JSON.

The paper-fidelity cut uses the coarse calibration: the crack band carries the parameters to the
0.5 mm mesh (docs/physics.md).
Run: .venv/bin/python benchmarks/fem_cut_run.py runs/fem_b_cut_coarse_v2/calibration.json \
        --resolution 0.5 --out runs/fem_b_cut_paper
The chip checks of femcut/README.md: --resolution 1 --fragments faces with --fracture-energy-factor 0.25,
--fine-zone 10 6, or --depth 4 --fine-zone 9 8.
"""
from __future__ import annotations

import argparse
import dataclasses
import json
import os
import time
from pathlib import Path

import femcut
from compare.metrics import summarize_indentation, summarize_linear_cut


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("calibration")
    ap.add_argument("--resolution", type=float, default=0.5, help="mm")
    ap.add_argument("--travel", type=float, default=20.0, help="mm")
    ap.add_argument("--velocity", type=float, default=1.0, help="m/s")
    ap.add_argument("--test", default="linear_cut", choices=("linear_cut", "indentation"))
    ap.add_argument("--mass-scaling", type=float, default=1.0, help="density factor s (dt grows by sqrt(s))")
    ap.add_argument("--block", type=float, nargs=3, default=None, metavar=("X", "Y", "Z"),
                    help="linear cut block size in mm (default: the setup's 40 x 40 x 20)")
    ap.add_argument("--depth", type=float, default=None, help="linear cut depth in mm (default: the setup's 2)")
    ap.add_argument("--fine-zone", type=float, nargs=2, default=None, metavar=("HALF_WIDTH", "DEPTH"),
                    help="linear cut fine mesh, mm either side of the path and below the top (default 4.5 4)")
    ap.add_argument("--fragments", choices=("nodes", "faces"), default="nodes", help="what joins two elements")
    ap.add_argument("--fracture-energy-factor", type=float, default=1.0,
                    help="G_f times this, the strengths kept (a tougher or more brittle rock, not recalibrated)")
    ap.add_argument("--out", required=True)
    args = ap.parse_args()
    load0 = os.getloadavg()
    cal = json.loads(Path(args.calibration).read_text())
    material = femcut.Material(**cal["material"])
    material = dataclasses.replace(material, fracture_energy=material.fracture_energy * args.fracture_energy_factor)
    t0 = time.perf_counter()

    def progress(step, total, disp, force, elapsed):
        if step % (20 * 1000) < 1000:
            print(f"step {step}/{total} travel {disp * 1e3:.2f} mm F {force / 1e3:.3f} kN {elapsed:.0f} s", flush=True)

    if args.test == "linear_cut":
        extra = {"block_size": tuple(b * 1e-3 for b in args.block)} if args.block else {}
        if args.depth is not None:
            extra["depth_of_cut"] = args.depth * 1e-3
        if args.fine_zone is not None:
            extra["fine_half_width"], extra["fine_depth"] = (v * 1e-3 for v in args.fine_zone)
        setup = femcut.LinearCutSetup(resolution=args.resolution * 1e-3, travel=args.travel * 1e-3,
                                      velocity=args.velocity, mass_scaling=args.mass_scaling,
                                      fragments_through=args.fragments, **extra)
        res = femcut.run_linear_cut(material, femcut.Pick(), setup, out_dir=args.out, progress=progress)
        metrics = summarize_linear_cut(res, steady_from=4e-3)
    else:
        setup = femcut.IndentationSetup(resolution=args.resolution * 1e-3, velocity=args.velocity,
                                        mass_scaling=args.mass_scaling)
        res = femcut.run_indentation(material, femcut.Pick(), setup, out_dir=args.out, progress=progress)
        metrics = summarize_indentation(res)
    out = {"test": args.test, "resolution_mm": args.resolution, "n_elements": res.n_bodies, "steps": res.steps,
           "wall_s": time.perf_counter() - t0, "interrupted": res.interrupted, **metrics,
           "cracks_tensile": int(res.cracks_tensile[-1]), "cracks_shear": int(res.cracks_shear[-1]),
           "mass_scaling": args.mass_scaling, "block_mm": args.block, "depth_mm": args.depth,
           "fine_zone_mm": args.fine_zone, "fragments": args.fragments,
           "fracture_energy_factor": args.fracture_energy_factor, "n_fragments": res.info.get("n_fragments"),
           "fragment_volume_mm3": (res.info.get("fragment_volume_m3") or 0.0) * 1e9,
           "chip_volumes_mm3": [v * 1e9 for v in res.info.get("chip_volumes_m3", [])], "kinetic_fraction": res.info.get("kinetic_fraction"),
           "load_start": load0, "load_end": os.getloadavg(), "info": res.info}
    Path(args.out, "summary.json").write_text(json.dumps(out, indent=2, default=float))
    print(json.dumps({k: v for k, v in out.items() if k != "info"}, default=float))


if __name__ == "__main__":
    main()
