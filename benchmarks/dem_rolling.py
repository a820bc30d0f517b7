"""demcut's grain contacts (setups.toml [model] dem_grain_friction, dem_rolling_resistance) against the lab: for each
contact model, layer b (or the layers given) is calibrated to its UCS, BTS and E at coarse fidelity through
compare, then its virtual triaxial (0, 5, 10 MPa) gives the friction angle and the residual strength, and its
indentation gives F-max against Table 4.

    NUMBA_NUM_THREADS=1 .venv/bin/python benchmarks/dem_rolling.py VARIANTS [layers, default b] [seeds, default 0]
                                                                   [--no-indentation] [--no-triaxial]

A variant is FRICTION:ROLLING[:fitted], e.g. 0.2:0 (Table 5's contact, the default model), 0.5:0.1 or 0.5:0.3;
with ":fitted" the bonds' friction angle is fitted to the layer's (setups.toml [model] dem_bond_friction).
The triaxial's residual is the last axial stress over the peak (the run goes on to 70 % of the peak or its
strain limit), and `post_peak_mpa` the mean axial stress over its last tenth of strain: what the broken rock
still carries, which the crushed zone under the tip is made of.
Writes benchmarks/results/dem_rolling_<variants>_<layers>[_seeds<seeds>].json.
"""
import dataclasses
import json
import sys
import time
from pathlib import Path

import numpy as np

import demcut
from compare import units
from compare.case import load_study
from compare.fidelity import format_table4, indentation_against_table4
from compare.lab import triaxial_fit
from compare.report import parse_seeds
from compare.runner import calibration

HERE = Path(__file__).resolve().parent
CONFINING_MPA = (0.0, 5.0, 10.0)


def with_contacts(study, friction, rolling, bond_friction):
    model = {**study.setups.get("model", {}), "dem_grain_friction": friction, "dem_rolling_resistance": rolling,
             "dem_bond_friction": bond_friction}
    return dataclasses.replace(study, setups={**study.setups, "model": model})


def variant(text):
    parts = text.split(":")
    return float(parts[0]), float(parts[1]), parts[2] if len(parts) > 2 else "start"


def triaxial(material, resolution):
    rows = []
    for p in CONFINING_MPA:
        t0 = time.perf_counter()
        r = demcut.virtual_test(material, "triaxial" if p else "ucs", confining_stress=p * units.MPA,
                                resolution=resolution, fidelity="coarse")
        s = np.asarray(r.stress)
        e = np.asarray(r.strain)
        tail = e >= e[-1] - 0.1 * (e[-1] - e[int(np.argmax(s))])
        rows.append({"confining_mpa": p, "peak_mpa": r.peak / 1e6, "last_over_peak": float(s[-1] / r.peak),
                     "post_peak_mpa": float(s[tail].mean() / 1e6), "young_gpa": r.young / 1e9,
                     "wall_s": time.perf_counter() - t0})
    fit = triaxial_fit([r["confining_mpa"] for r in rows], [r["peak_mpa"] for r in rows])
    return {"runs": rows, "phi_deg": fit.friction_angle_deg, "cohesion_mpa": fit.cohesion, "k": fit.k,
            "r2": fit.r_squared}


def main():
    args = [a for a in sys.argv[1:] if not a.startswith("--")]
    indent = "--no-indentation" not in sys.argv
    with_triaxial = "--no-triaxial" not in sys.argv
    variants = [variant(v) for v in args[0].split(",")]
    study0 = load_study(HERE.parent / "cases" / "chuanyandong")
    layers = args[1].split(",") if len(args) > 1 else ["b"]
    seeds = parse_seeds(args[2]) if len(args) > 2 else [0]
    resolution = study0.setups["fidelity"]["coarse"]["resolution_mm"] * units.MM
    out = {"variants": args[0], "layers": layers, "seeds": list(seeds), "rows": []}
    for friction, rolling, bond_friction in variants:
        study = with_contacts(study0, friction, rolling, bond_friction)
        for layer in layers:
            t0 = time.perf_counter()
            cal, material = calibration(study, layer, "dem", "coarse", log=lambda *a: None)
            lay = study.layer(layer).properties
            row = {"layer": layer, "friction": friction, "rolling_resistance": rolling, "bond_friction": bond_friction,
                   "bond_friction_angle_deg": material.bond_friction_angle_deg,
                   "calibration": {k: cal[k] for k in ("ucs_mpa", "bts_mpa", "e_gpa", "rel_error")},
                   "calibration_s": time.perf_counter() - t0,
                   "lab": {"phi_deg": lay["friction_angle_deg"], "cohesion_mpa": lay["cohesion_mpa"]}}
            if with_triaxial:
                row["triaxial"] = triaxial(material, resolution)
            tx = row.get("triaxial", {"runs": [], "phi_deg": float("nan"), "cohesion_mpa": float("nan")})
            peaks = ", ".join(f"{r['peak_mpa']:.2f}" for r in tx["runs"])
            post = ", ".join(f"{r['post_peak_mpa']:.2f}" for r in tx["runs"])
            print(f"{layer} friction {friction} rolling {rolling} bonds' phi {material.bond_friction_angle_deg:.1f}: calibration "
                  + ", ".join(f"{k} {v:+.1%}" for k, v in cal["rel_error"].items())
                  + f"; triaxial peaks {peaks} MPa, phi {tx['phi_deg']:.1f} deg (lab {lay['friction_angle_deg']}), "
                  f"c {tx['cohesion_mpa']:.2f} MPa (lab {lay['cohesion_mpa']}); post-peak {post} MPa", flush=True)
            if indent:
                t1 = time.perf_counter()
                tag = f"f{friction}-r{rolling}-{bond_friction}"
                check = indentation_against_table4(study, "dem", "coarse", Path("/tmp") / f"rockcut-dem-rolling-{tag}",
                                                   layers=[layer], seeds=seeds, log=lambda *a: None)
                row["indentation"] = check[layer]
                row["indentation_s"] = time.perf_counter() - t1
                print(format_table4(check, f"dem, friction {friction}, rolling {rolling}, bonds' phi {bond_friction}"),
                      flush=True)
            out["rows"].append(row)
            (HERE / "results").mkdir(exist_ok=True)
            tail = "" if list(seeds) == [0] else "_seeds" + "-".join(str(s) for s in seeds)
            name = f"dem_rolling_{args[0].replace(',', '_').replace(':', '-')}_{'_'.join(layers)}{tail}.json"
            (HERE / "results" / name).write_text(json.dumps(out, indent=1))


if __name__ == "__main__":
    main()
