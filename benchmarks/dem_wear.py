"""Indentation F-max (largest force before the first chip) against the pick's tip radius (the wear
mechanism), layer b at coarse fidelity, the study's set-up with mass scaling 16: the runs of
tests/test_demcut_mechanisms_slow.py::test_wear_fmax_grows_with_tip_radius, for any seeds.

    NUMBA_NUM_THREADS=1 .venv/bin/python benchmarks/dem_wear.py MATERIAL_JSON [seeds, e.g. 2 or 0,1,2]

MATERIAL_JSON: a calibrated Material's fields, or {"material": {...}} (e.g. a saved demcut.calibrate result).
"""
import dataclasses
import json
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
from demcut import IndentationSetup, Material, Pick, Wear, run_indentation   # noqa: E402


def main():
    d = json.load(open(sys.argv[1]))
    mat = Material(**d.get("material", d))
    seeds = [int(s) for s in (sys.argv[2] if len(sys.argv) > 2 else "0,1").split(",")]
    st = IndentationSetup(resolution=1e-3, mass_scaling=16.0)
    for s in seeds:
        for r in (0.5e-3, 1e-3, 2e-3):
            res = run_indentation(mat, Pick(), dataclasses.replace(st, seed=s), mechanisms=(Wear(r),))
            chip = res.info["chip_at"]
            k = len(res.force_cutting) if chip is None else int(np.searchsorted(res.displacement, chip)) + 1
            print(f"seed {s} tip {r * 1e3:.1f} mm: F-max {res.force_cutting[:k].max() / 1e3:.3f} kN, chip at "
                  f"{'none' if chip is None else format(chip * 1e3, '.2f')} mm, {res.steps} steps, {res.wall_s:.0f} s",
                  flush=True)


if __name__ == "__main__":
    main()
