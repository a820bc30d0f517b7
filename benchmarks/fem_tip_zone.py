"""What a finer zone under the tip buys femcut at coarse: the tensor grid's 1 mm cells with a nested zone of
`tip_resolution` (IndentationSetup.tip_resolution; selective mass scaling keeps the 1 mm time step).

    .venv/bin/python benchmarks/fem_tip_zone.py elastic [variants; default none,0.25]
    .venv/bin/python benchmarks/fem_tip_zone.py halfspace [variants]   (elastic, 120 mm cube, pick at its centre)
    .venv/bin/python benchmarks/fem_tip_zone.py fmax [variants] [layers, default b]
    .venv/bin/python benchmarks/fem_tip_zone.py wear [variants] [tip radii in mm, default 0.5,1,2]

A variant is the tip zone's element size in mm, or "none" (no zone), with a trailing "c" for the study's
[model] fem_crushed_rock = "keeps_pressure" (crushed rock keeps its pressure and stays instead of eroding; the
layer is calibrated with that law): e.g. none,0.25,0.25c.

elastic: `--elastic` indentation of layer b to 3.2 mm against Sneddon's cone (compare.verification: exponent 2
+- 0.3 and the force within 25 % are issue 10's bounds). halfspace: the same on a 120 mm cube with the pick 60 mm
from every face, to show what the study's specimen (60 mm, 9 mm from the near face) changes. fmax: the indentation F-max to the first chip (compare's
chip rule). wear: F-max of b for worn tips (femcut.Wear).
Writes benchmarks/results/fem_tip_zone_<mode>_<variants>[_<layers or radii>].json.
"""
import dataclasses
import json
import sys
import time
from pathlib import Path

import femcut
from compare import units
from compare.case import load_study
from compare.metrics import summarize_indentation
from compare.runner import build_inputs, calibration, run_material
from compare.verification import elastic_cone_check

HERE = Path(__file__).resolve().parent


def variants_of(arg):
    """[(tip zone size in mm or None, crushed_keeps_pressure)]"""
    out = []
    for v in arg.split(","):
        crushed = v.endswith("c")
        v = v[:-1] if crushed else v
        out.append((None if v == "none" else float(v), crushed))
    return out


def main():
    mode = sys.argv[1] if len(sys.argv) > 1 else "elastic"
    variants = variants_of(sys.argv[2] if len(sys.argv) > 2 else "none,0.25")
    study = load_study(HERE.parent / "cases" / "chuanyandong")
    out = {"mode": mode, "variants": sys.argv[2] if len(sys.argv) > 2 else "none,0.25", "runs": []}
    if mode in ("elastic", "halfspace"):
        jobs = [("b", None, v) for v in variants]
    elif mode == "fmax":
        jobs = [(lay, None, v) for lay in (sys.argv[3] if len(sys.argv) > 3 else "b").split(",") for v in variants]
    else:
        jobs = [("b", float(r), v) for v in variants for r in (sys.argv[3] if len(sys.argv) > 3 else "0.5,1,2").split(",")]
    for layer, rt, (ts, crushed) in jobs:
        # crushed: the study's [model] fem_crushed_rock = "keeps_pressure", calibrated with that law
        model = dataclasses.replace(study, setups={**study.setups, "model": {**study.setups.get("model", {}),
                                                                              "fem_crushed_rock": "keeps_pressure"}})
        chosen = model if crushed else study
        cal, material = calibration(chosen, layer, "fem", "coarse", log=lambda *a: None)
        material = run_material(chosen, "fem", material)
        pick, base, cfg = build_inputs(chosen, femcut, "indentation", "coarse", layer=chosen.layer(layer))
        setup = dataclasses.replace(base, tip_resolution=None if ts is None else ts * units.MM)
        mechs = ()
        if mode in ("elastic", "halfspace"):
            setup = dataclasses.replace(setup, max_depth=3.2e-3)
        if mode == "halfspace":
            setup = dataclasses.replace(setup, specimen_size=(0.12, 0.12, 0.12), edge_distance=0.06, model_region=None)
        if rt is not None:
            mechs = (femcut.Wear(tip_radius=rt * units.MM),)
        t0 = time.perf_counter()
        elastic = mode in ("elastic", "halfspace")
        res = femcut.run_indentation(material, pick, setup, mechanisms=mechs, elastic=elastic)
        row = {"layer": layer, "tip_resolution_mm": ts, "crushed_keeps_pressure": crushed, "tip_radius_mm": rt,
               "calibration": {k: cal[k] for k in ("ucs_mpa", "bts_mpa", "e_gpa", "rel_error")},
               "n_elements": int(res.n_bodies),
               "steps": int(res.steps), "wall_s": time.perf_counter() - t0}
        if elastic:
            lay = study.layer(layer)
            row["check"] = elastic_cone_check(res.displacement, res.force_cutting, young=material.young,
                                              poisson=lay.poisson, tip_angle_deg=pick.tip_angle_deg,
                                              tip_radius=pick.tip_radius)
            text = f"exponent {row['check']['exponent']:.3f}, F / Sneddon {row['check']['ratio']:.3f}"
        else:
            m = summarize_indentation(res, cfg["drop_fraction"], cfg["min_chip_volume_mm3"] * units.MM3)
            row.update(fmax_kn=m["fmax_kn"], chipped=m["chipped"], depth_at_fmax_mm=m["depth_at_fmax_mm"],
                       depth_run_mm=float(res.displacement[-1]) * 1e3)
            text = (f"F-max {m['fmax_kn']:.3f} kN at {m['depth_at_fmax_mm']:.2f} mm "
                    f"({'chip' if m['chipped'] else 'NO chip'}, run to {row['depth_run_mm']:.2f} mm)")
        out["runs"].append(row)
        print(f"{layer} tip zone {ts} mm" + (", crushed keeps pressure" if crushed else "")
              + (f", tip radius {rt} mm" if rt is not None else "")
              + f": {text}; {row['n_elements']} elements, {row['steps']} steps, {row['wall_s']:.0f} s", flush=True)
    (HERE / "results").mkdir(exist_ok=True)
    tag = out["variants"].replace(",", "_") + ("_" + sys.argv[3].replace(",", "_") if len(sys.argv) > 3 else "")
    (HERE / "results" / f"fem_tip_zone_{mode}_{tag}.json").write_text(json.dumps(out, indent=1))


if __name__ == "__main__":
    main()
