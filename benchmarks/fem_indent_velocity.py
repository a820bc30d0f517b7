"""Velocity study of the femcut indentation: F-max to the first chip against the pick speed, per layer.

The damage law has no rate in it, so a speed could change the answer only through inertia. Each run is a
`rockcut run ... --test indentation --velocity V` through compare's runner (the layer's coarse calibration
from the one cache), kept in runs/fem_indent_velocity/ so that a second call reuses the finished runs.

    .venv/bin/python benchmarks/fem_indent_velocity.py [layers, default b,a,aD] [speeds, default 0.25,0.5,1]
        [fidelity, default coarse]

A speed is in m/s, or a multiple of the layer's bar-wave speed c = sqrt(E / rho) (Table 3) with a trailing "c"
(e.g. 4.7e-4c). "V:ALPHA" runs at V with femcut's local damping ALPHA instead of the set-up's (0.05),
"V:ALPHA:MU" also with the pick-rock friction MU instead of setups.toml's (0.2), and "V:ALPHA:MU:S" also with
the density times S (IndentationSetup.mass_scaling: c / sqrt(S), so with a rate-free law the run at V is the
one at V sqrt(S) with real density, if the speed acts through inertia alone): such a run calls femcut
directly with compare's set-up and calibration, and is not kept.

Prints one line a run, then per layer (the runs at the set-up's damping, friction and density that chipped):
the range of F-max, whether it rises with v, and a straight line through F-max against v (its value at v = 0
is an extrapolation, not a run). Writes benchmarks/results/fem_indent_velocity_<fidelity>_<layers>.json.
"""
import dataclasses
import json
import math
import sys
import time
from pathlib import Path

import numpy as np

import femcut
from compare import units
from compare.case import load_study
from compare.metrics import summarize_indentation
from compare.runner import build_inputs, calibration, run_test, wave_speed

HERE = Path(__file__).resolve().parent


def _through_compare(study, layer, fidelity, v):
    out = Path("runs/fem_indent_velocity") / f"{layer}_{fidelity}_v{v:.4g}"
    return run_test(study, layer, "fem", "indentation", fidelity, out, velocity=v,
                    resume=(out / "checkpoint.npz").is_file(), log=lambda *a: None)


def _direct(study, layer, fidelity, v, damping, friction, mass_scaling):
    _, material = calibration(study, layer, "fem", fidelity, log=lambda *a: None)
    pick, setup, cfg = build_inputs(study, femcut, "indentation", fidelity, v, method="fem", layer=study.layer(layer))
    if friction is not None:
        pick = dataclasses.replace(pick, friction=friction)
    t0 = time.perf_counter()
    res = femcut.run_indentation(material, pick, dataclasses.replace(setup, damping=damping,
                                                                     mass_scaling=mass_scaling))
    s = summarize_indentation(res, cfg["drop_fraction"], cfg["min_chip_volume_mm3"] * units.MM3)
    s.update(steps=res.steps, wall_s=time.perf_counter() - t0, info=res.info,
             cracks_tensile=int(res.cracks_tensile[-1]), cracks_shear=int(res.cracks_shear[-1]))
    return s


def main():
    layers = (sys.argv[1] if len(sys.argv) > 1 else "b,a,aD").split(",")
    items = (sys.argv[2] if len(sys.argv) > 2 else "0.25,0.5,1").split(",")
    fidelity = sys.argv[3] if len(sys.argv) > 3 else "coarse"
    study = load_study(HERE.parent / "cases" / "chuanyandong")
    default_damping = femcut.IndentationSetup().damping
    rows = []
    for layer in layers:
        c = wave_speed(study.layer(layer))
        for item in items:
            text, alpha, mu, scale = (item.split(":") + [None, None, None])[:4]
            v = float(text[:-1]) * c if text.endswith("c") else float(text)
            damping = float(alpha) if alpha is not None else None
            friction = float(mu) if mu is not None else None
            mass_scaling = float(scale) if scale is not None else 1.0
            if damping is None:
                s = _through_compare(study, layer, fidelity, v)
            else:
                s = _direct(study, layer, fidelity, v, damping, friction, mass_scaling)
            energy = s["info"]["energy"]
            v_over_c = v * math.sqrt(mass_scaling) / c      # c of the scaled density
            row = {"layer": layer, "velocity_m_s": v, "v_over_c": v_over_c,
                   "damping": default_damping if damping is None else damping,
                   "friction": study.setups["pick"]["friction"] if friction is None else friction,
                   "mass_scaling": mass_scaling,
                   "fmax_kn": s["fmax_kn"], "depth_at_fmax_mm": s["depth_at_fmax_mm"], "chipped": s["chipped"],
                   "chip_volume_cm3": s.get("chip_volume_cm3"), "steps": s["steps"], "stepping_s": s["wall_s"],
                   "cracks_tensile": s["cracks_tensile"], "cracks_shear": s["cracks_shear"],
                   "kinetic_over_work": energy["kinetic"] / max(energy["work_pick"], 1e-30),
                   "damping_over_work": energy["damping"] / max(energy["work_pick"], 1e-30)}
            rows.append(row)
            print(f"{layer} v {v:.3g} m/s (v/c {v_over_c:.2e}), damping {row['damping']:g}, friction "
                  f"{row['friction']:g}, mass scaling {mass_scaling:g}: F-max "
                  f"{row['fmax_kn']:.3f} kN at {row['depth_at_fmax_mm']:.2f} mm, chip "
                  f"{'yes' if row['chipped'] else 'no'} ({row['chip_volume_cm3'] or 0:.2f} cm3), {row['steps']} "
                  f"steps, {row['stepping_s']:.0f} s", flush=True)
    summary = {}
    for layer in layers:
        runs = sorted((r for r in rows if r["layer"] == layer and r["chipped"] and r["damping"] == default_damping
                       and r["friction"] == study.setups["pick"]["friction"] and r["mass_scaling"] == 1.0),
                      key=lambda r: r["velocity_m_s"])
        if len(runs) < 2:
            continue
        v = np.array([r["velocity_m_s"] for r in runs])
        f = np.array([r["fmax_kn"] for r in runs])
        slope, f0 = np.polyfit(v, f, 1)
        summary[layer] = {"fmax_at_rest_kn": f0, "kn_per_m_s": slope,
                          "residual_kn": float(np.abs(f - (f0 + slope * v)).max()),
                          "monotonic": bool(np.all(np.diff(f) > 0)), "spread": float(f.max() / f.min() - 1)}
        print(f"{layer}: F-max {f.min():.3f}-{f.max():.3f} kN over {v.min():g}-{v.max():g} m/s ("
              f"{'rising' if summary[layer]['monotonic'] else 'not monotonic'}); straight line {f0:.3f} kN + "
              f"{slope:.3f} kN per m/s, largest residual {summary[layer]['residual_kn']:.3f} kN")
    res = HERE / "results" / f"fem_indent_velocity_{fidelity}_{'_'.join(layers)}.json"
    res.parent.mkdir(exist_ok=True)
    res.write_text(json.dumps({"fidelity": fidelity, "runs": rows, "fit": summary}, indent=1))


if __name__ == "__main__":
    main()
