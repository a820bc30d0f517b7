"""femcut's indentation F-max (compare's rule: the largest force before the first chip) against the pick's tip
radius (the wear mechanism), layer b, the study's set-up (9 mm edge distance, 8 mm depth limit), at a chosen
element size in the fine zone. The calibration is compare's coarse one (the one cache: made once if missing);
femcut's virtual tests carry their own meshes, so it does not depend on the element size of the run.

    NUMBA_NUM_THREADS=1 .venv/bin/python benchmarks/fem_wear.py [element size, mm, default 1] [radii, mm, default 0.5,1,2]

At 1 mm a 0.5-2 mm tip sphere is at the element size; 0.5 mm puts two to eight elements across it (451,200
tetrahedra against 97,200; 15-40 min a run on one core). Prints each run and writes
benchmarks/results/fem_wear_<size>mm.json.
"""
import dataclasses
import sys
import time
from pathlib import Path

import femcut
from compare.case import load_study
from compare.metrics import indentation_fmax
from compare.runner import calibration, write_json
from femcut import IndentationSetup, Pick, Wear

HERE = Path(__file__).resolve().parent


def main():
    size_mm = float(sys.argv[1]) if len(sys.argv) > 1 else 1.0
    radii = [float(r) for r in (sys.argv[2] if len(sys.argv) > 2 else "0.5,1,2").split(",")]
    study = load_study(HERE.parent / "cases" / "chuanyandong")
    _, material = calibration(study, "b", "fem", "coarse", 0)
    setup = dataclasses.replace(IndentationSetup(), resolution=size_mm * 1e-3, max_depth=8e-3)
    rows = []
    for rt in radii:
        t0 = time.perf_counter()
        res = femcut.run_indentation(material, Pick(), setup, mechanisms=(Wear(tip_radius=rt * 1e-3),))
        f, _, chipped = indentation_fmax(res.force_cutting, setup.drop_fraction, res.chip_volume,
                                         setup.min_chip_volume)
        rows.append({"tip_radius_mm": rt, "fmax_kn": f / 1e3, "chipped": bool(chipped),
                     "depth_run_mm": float(res.displacement[-1]) * 1e3, "steps": int(res.steps),
                     "wall_s": time.perf_counter() - t0})
        print(f"element {size_mm:g} mm, tip radius {rt:g} mm: F-max {f / 1e3:.3f} kN "
              f"({'chip' if chipped else 'no chip'}; run to {rows[-1]['depth_run_mm']:.2f} mm), "
              f"{rows[-1]['wall_s']:.0f} s", flush=True)
    (HERE / "results").mkdir(exist_ok=True)
    write_json(HERE / "results" / f"fem_wear_{size_mm:g}mm.json", {"element_mm": size_mm, "runs": rows})


if __name__ == "__main__":
    main()
