"""demcut's indentation F-max with brittle and with softening bonds (setups.toml [model] dem_bonds), against
Table 4, at coarse fidelity, through compare (its calibrations and runs caches). Each bond model is calibrated
to the same lab UCS, BTS and E; softening bonds also spend the layer's fracture energy (docs/physics.md).

    NUMBA_NUM_THREADS=1 .venv/bin/python benchmarks/dem_softening.py BONDS [layers, e.g. b or all] [seeds, e.g. 0-2]
                                                                       [max depth, mm]

BONDS is brittle or softening (run the two in two processes, one core each). A run stops at its first chip:
a detached body, or the force's fall below 5 % of its peak (demcut/cutting.py LOST_CONTACT_SHARE); a smaller max
depth bounds the cost of a run that has neither (the F-max is then the largest force up to that depth). Prints
the table and merges its layers into benchmarks/results/dem_softening_BONDS.json.
"""
import dataclasses
import json
import sys
import time
from pathlib import Path

from compare.case import load_study
from compare.report import parse_seeds
from compare.fidelity import format_table4, indentation_against_table4
from compare.runner import cached_calibration, write_json

HERE = Path(__file__).resolve().parent


def main():
    bonds = sys.argv[1]
    study = load_study(HERE.parent / "cases" / "chuanyandong")
    study = dataclasses.replace(study, setups={**study.setups, "model": {**study.setups.get("model", {}), "dem_bonds": bonds}})
    layers = list(study.layers) if len(sys.argv) < 3 or sys.argv[2] == "all" else sys.argv[2].split(",")
    seeds = parse_seeds(sys.argv[3] if len(sys.argv) > 3 else "0-2")
    if len(sys.argv) > 4:
        levels = study.setups["fidelity"]
        coarse = {**levels["coarse"], "indentation": {**levels["coarse"].get("indentation", {}),
                                                      "max_depth_mm": float(sys.argv[4])}}
        study = dataclasses.replace(study, setups={**study.setups, "fidelity": {**levels, "coarse": coarse}})
    t0 = time.monotonic()
    out_dir = Path("/tmp") / f"rockcut-dem-softening-{bonds}"
    check = indentation_against_table4(study, "dem", "coarse", out_dir, layers=layers, seeds=seeds, log=lambda *a: None)
    for layer in layers:
        cal = cached_calibration(study, layer, "dem", "coarse", 0)
        check[layer]["calibration_rel_error"] = cal[0]["rel_error"] if cal else None
        check[layer]["bond_fracture_energy_j_m2"] = cal[0]["material"].get("fracture_energy") if cal else None
    print(format_table4(check, f"dem, {bonds} bonds"))
    for layer in layers:
        c = check[layer]
        print(f"  {layer}: runs {', '.join(f'{f:.2f}' for f in c['runs_kn'])} kN; calibration "
              + ", ".join(f"{k} {v:+.1%}" for k, v in (c["calibration_rel_error"] or {}).items()))
    # one file per bond model, layers merged in (a run of some layers keeps the others' earlier numbers)
    (HERE / "results").mkdir(exist_ok=True)
    path = HERE / "results" / f"dem_softening_{bonds}.json"
    old = json.loads(path.read_text())["check"] if path.exists() else {}
    write_json(path, {"bonds": bonds, "check": {**old, **{k: {**v, "wall_s": time.monotonic() - t0} for k, v in check.items()}}})


if __name__ == "__main__":
    main()
