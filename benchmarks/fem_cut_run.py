"""One femcut linear cut (or indentation) with a material from a calibration.json, reduced with
compare's metrics; prints the metrics, wall time and element count, writes them as JSON.

The paper-fidelity cut uses the coarse calibration: the crack band carries the parameters to the
0.5 mm mesh (docs/physics.md).
Run: .venv/bin/python benchmarks/fem_cut_run.py runs/fem_b_cut_coarse_v2/calibration.json \
        --resolution 0.5 --out runs/fem_b_cut_paper
The chip checks of femcut/README.md: --resolution 1 --fragments faces with --fracture-energy-factor 0.25,
--fine-zone 10 6, or --depth 4 --fine-zone 9 8.
--jitter A moves every node inside the block (not on its faces) by up to A times its local grid spacing in
each direction, drawn from --jitter-seed: whether the tensor grid's planes steer the cracks.
"""
from __future__ import annotations

import argparse
import dataclasses
import json
import os
import time
from pathlib import Path

import numpy as np
from skfem import MeshTet

import femcut
import femcut.cutting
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
    ap.add_argument("--strain-limit", type=float, default=None,
                    help="erosion's largest principal strain (default: the calibration's material)")
    ap.add_argument("--jitter", type=float, default=0.0, help="node jitter, a share of the local grid spacing")
    ap.add_argument("--jitter-seed", type=int, default=0)
    ap.add_argument("--out", required=True)
    args = ap.parse_args()
    if args.jitter:
        jitter_linear_cut_mesh(args.jitter, args.jitter_seed)
    load0 = os.getloadavg()
    cal = json.loads(Path(args.calibration).read_text())
    material = femcut.Material(**cal["material"])
    material = dataclasses.replace(material, fracture_energy=material.fracture_energy * args.fracture_energy_factor)
    if args.strain_limit is not None:
        material = dataclasses.replace(material, strain_limit=args.strain_limit)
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
           "fracture_energy_factor": args.fracture_energy_factor, "strain_limit": material.strain_limit,
           "jitter": args.jitter, "jitter_seed": args.jitter_seed, "n_fragments": res.info.get("n_fragments"),
           "fragment_volume_mm3": (res.info.get("fragment_volume_m3") or 0.0) * 1e9,
           "chip_volumes_mm3": [v * 1e9 for v in res.info.get("chip_volumes_m3", [])], "kinetic_fraction": res.info.get("kinetic_fraction"),
           "load_start": load0, "load_end": os.getloadavg(), "info": res.info}
    Path(args.out, "summary.json").write_text(json.dumps(out, indent=2, default=float))
    print(json.dumps({k: v for k, v in out.items() if k != "info"}, default=float))


def jittered(mesh, share, seed):
    """The tensor-grid mesh (its tets positively oriented) with its interior nodes moved by up to `share` of the
    local spacing along each axis (the smaller of the two grid gaps beside the node), the box's faces kept
    plane; refused if a tet inverts."""
    p = mesh.p.copy()
    rng = np.random.default_rng(seed)
    for axis in range(3):
        coords = np.unique(p[axis])
        gaps = np.diff(coords)
        local = np.minimum(np.r_[np.inf, gaps], np.r_[gaps, np.inf])
        h = local[np.searchsorted(coords, p[axis])]
        interior = (p[axis] > coords[0]) & (p[axis] < coords[-1])
        p[axis] += np.where(interior, share * h * rng.uniform(-1.0, 1.0, p.shape[1]), 0.0)
    t = mesh.t
    d = p[:, t[1:]] - p[:, t[0]][:, None, :]
    det = np.einsum("ij,ij->j", d[:, 0], np.cross(d[:, 1], d[:, 2], axis=0))
    if (det <= 0).any():
        raise SystemExit(f"--jitter {share}: {int((det <= 0).sum())} tets invert; use a smaller share")
    return MeshTet(p, t)


def jitter_linear_cut_mesh(share, seed):
    plain = femcut.cutting.linear_cut_mesh
    femcut.cutting.linear_cut_mesh = lambda setup, pick: jittered(plain(setup, pick), share, seed)


if __name__ == "__main__":
    main()
