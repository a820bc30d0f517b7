"""Driving a solver through the contract of docs/solver-api.md: calibrate a layer, run a test, write
calibration.json / result.json / history.csv. The solvers speak SI; this module converts at the edges.
"""
from __future__ import annotations

import csv
import dataclasses
import hashlib
import importlib
import json
import math
import os
import time
from pathlib import Path

import numpy as np

from . import units
from .errors import RockcutError
from .metrics import summarize_indentation, summarize_linear_cut
from .progress import ProgressPrinter

METHODS = {"dem": "demcut", "fem": "femcut"}
TESTS = ("indentation", "linear_cut")
CALIBRATION_TOLERANCE = 0.10        # the issues' target at coarse fidelity: within 10 %


def solver_module(method):
    if method not in METHODS:
        raise RockcutError(f"--method {method!r}: expected one of {', '.join(METHODS)}")
    name = METHODS[method]
    try:
        return importlib.import_module(name)
    except ImportError as exc:
        raise RockcutError(f"--method {method}: the solver package '{name}' cannot be imported ({exc})") from None


def lab_targets(layer):
    """The layer's lab properties in SI, under the names calibrate() takes."""
    return {
        "density": layer.density_g_cm3 * units.G_CM3,
        "young": layer.e_gpa * units.GPA,
        "poisson": layer.poisson,
        "ucs": layer.ucs_mpa * units.MPA,
        "bts": layer.bts_mpa * units.MPA,
        "cohesion": layer.cohesion_mpa * units.MPA,
        "friction_angle_deg": layer.friction_angle_deg,
    }


def micro_properties_si(layer):
    """Table 5-style micro-properties (if the study gives them for this layer) in SI."""
    m = layer.micro_properties
    if not m:
        return None
    return {
        "particle_size": m["block_size_mm"] * units.MM,
        "density": m["block_density_kg_m3"],
        "friction_coefficient": m["friction_coefficient"],
        "effective_modulus": m["effective_modulus_gpa"] * units.GPA,
        "stiffness_ratio": m["stiffness_ratio_kn_ks"],
        "bond_friction_angle_deg": m["bond_friction_angle_deg"],
        "bond_cohesion": m["bond_cohesion_mpa"] * units.MPA,
        "bond_tensile_strength": m["bond_tensile_strength_mpa"] * units.MPA,
    }


def _cache_dir():
    root = os.environ.get("ROCKCUT_CACHE") or os.path.join(os.path.expanduser("~"), ".cache", "rockcut")
    return Path(root) / "calibrations"


def _calibration_key(study, layer, method, fidelity, seed, solver):
    props = json.dumps(lab_targets(study.layer(layer)), sort_keys=True)
    version = getattr(solver, "__version__", "0")
    digest = hashlib.sha1(f"{props}|{version}".encode()).hexdigest()[:10]
    return f"{study.folder.resolve().name}-{layer}-{method}-{fidelity}-s{seed}-{digest}.json"


def write_json(path, data):
    """Write atomically: a half-written file never replaces a good one."""
    path = Path(path)
    tmp = path.with_suffix(path.suffix + ".tmp")
    with open(tmp, "w") as fh:
        json.dump(_jsonable(data), fh, indent=2)
        fh.write("\n")
    os.replace(tmp, path)


def _jsonable(x):
    if isinstance(x, dict):
        return {str(k): _jsonable(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_jsonable(v) for v in x]
    if isinstance(x, np.ndarray):
        return _jsonable(x.tolist())
    if isinstance(x, (np.floating, float)):
        v = float(x)
        return v if math.isfinite(v) else None
    if isinstance(x, (np.integer,)):
        return int(x)
    if dataclasses.is_dataclass(x) and not isinstance(x, type):
        return _jsonable(dataclasses.asdict(x))
    return x


def calibrate_layer(study, layer, method, fidelity, out_dir=None, seed=0, log=print):
    """Calibrate `method` to `layer` at `fidelity`; write calibration.json (out_dir and the cache)."""
    solver = solver_module(method)
    lay = study.layer(layer)
    setup = study.test_setup("linear_cut", fidelity)
    targets = lab_targets(lay)
    start = None
    micro = micro_properties_si(lay)
    if micro is not None and hasattr(solver, "material_from_micro_properties"):
        start = solver.material_from_micro_properties(micro, targets)
    if out_dir is not None:
        Path(out_dir).mkdir(parents=True, exist_ok=True)
    printer = ProgressPrinter(f"calibrate {method} {layer} {fidelity}")
    t0 = time.monotonic()
    cal = solver.calibrate(**targets, resolution=setup["resolution_mm"] * units.MM, fidelity=fidelity,
                           seed=seed, progress=printer, start=start)
    printer.done()
    achieved = {"ucs_mpa": cal.achieved["ucs"] / units.MPA, "bts_mpa": cal.achieved["bts"] / units.MPA,
                "e_gpa": cal.achieved["young"] / units.GPA}
    target = {"ucs_mpa": lay.ucs_mpa, "bts_mpa": lay.bts_mpa, "e_gpa": lay.e_gpa}
    rel = {k: achieved[k] / target[k] - 1.0 for k in target}
    data = {
        "method": method, "layer": layer, "fidelity": fidelity, "seed": seed, "study": str(study.folder),
        "resolution_mm": setup["resolution_mm"],
        "targets": target, **achieved, "rel_error": rel,
        "within_tolerance": all(abs(v) <= CALIBRATION_TOLERANCE for v in rel.values()),
        "tolerance": CALIBRATION_TOLERANCE,
        "ucs_bts_ratio": {"target": lay.ucs_bts_ratio, "achieved": achieved["ucs_mpa"] / achieved["bts_mpa"]},
        "material": dataclasses.asdict(cal.material),
        "iterations": list(getattr(cal, "iterations", [])),
        "notes": getattr(cal, "notes", ""),
        "wall_s": time.monotonic() - t0,
    }
    if out_dir is not None:
        write_json(Path(out_dir) / "calibration.json", data)
    cache = _cache_dir()
    cache.mkdir(parents=True, exist_ok=True)
    write_json(cache / _calibration_key(study, layer, method, fidelity, seed, solver), data)
    log(f"calibrated {method} to layer {layer} at {fidelity} fidelity in {data['wall_s']:.1f} s:")
    for k in target:
        log(f"  {k:<8} target {target[k]:8.2f}  achieved {achieved[k]:8.2f}  ({rel[k]:+.1%})")
    if data["notes"]:
        log(f"  note: {data['notes']}")
    return data, cal.material


def cached_calibration(study, layer, method, fidelity, seed, out_dir=None):
    """A calibration already made for these settings (out_dir first, then the cache), or None."""
    solver = solver_module(method)
    candidates = []
    if out_dir is not None:
        candidates.append(Path(out_dir) / "calibration.json")
    candidates.append(_cache_dir() / _calibration_key(study, layer, method, fidelity, seed, solver))
    for path in candidates:
        if path.is_file():
            try:
                data = json.loads(path.read_text())
            except (OSError, json.JSONDecodeError):
                continue
            if (data.get("method"), data.get("layer"), data.get("fidelity"), data.get("seed")) == (method, layer, fidelity, seed):
                try:
                    return data, solver.Material(**_tuples(data["material"]))
                except TypeError:
                    continue      # written by an older solver version with other fields
    return None


def calibration(study, layer, method, fidelity, seed=0, out_dir=None, log=print):
    """(calibration data, Material): the cached calibration for these settings, or a new one."""
    cached = cached_calibration(study, layer, method, fidelity, seed, out_dir)
    if cached is not None:
        return cached
    log(f"no calibration cached for {method} / {layer} / {fidelity} / seed {seed}: calibrating first")
    return calibrate_layer(study, layer, method, fidelity, out_dir, seed, log)


def _tuples(d):
    return {k: tuple(v) if isinstance(v, list) else v for k, v in d.items()}


def build_inputs(study, solver, test, fidelity, velocity=None, seed=0):
    pick_cfg = study.setups["pick"]
    pick = solver.Pick(tip_angle_deg=pick_cfg["tip_angle_deg"], tip_radius=pick_cfg["tip_radius_mm"] * units.MM,
                       friction=pick_cfg["friction"])
    cfg = study.test_setup(test, fidelity)
    speed = velocity if velocity is not None else cfg["velocity_m_s"]
    res = cfg["resolution_mm"] * units.MM
    if test == "indentation":
        extras = {}
        if _has_field(solver.IndentationSetup, "min_chip_volume"):
            extras["min_chip_volume"] = cfg["min_chip_volume_mm3"] * units.MM3
        setup = solver.IndentationSetup(specimen_size=tuple(x * units.MM for x in cfg["specimen_mm"]),
                                        edge_distance=cfg["edge_distance_mm"] * units.MM,
                                        max_depth=cfg["max_depth_mm"] * units.MM, velocity=speed,
                                        resolution=res, seed=seed, **extras)
    else:
        setup = solver.LinearCutSetup(block_size=tuple(x * units.MM for x in cfg["block_mm"]),
                                      depth_of_cut=cfg["depth_of_cut_mm"] * units.MM, velocity=speed,
                                      travel=cfg["travel_mm"] * units.MM, resolution=res, seed=seed)
    return pick, setup, cfg


def _has_field(cls, name):
    return name in {f.name for f in dataclasses.fields(cls)}


def check_run_args(method, test, velocity, seed):
    if method not in METHODS:
        raise RockcutError(f"--method {method!r}: expected one of {', '.join(METHODS)}")
    if test not in TESTS:
        raise RockcutError(f"--test {test!r}: expected one of {', '.join(TESTS)}")
    if velocity is not None and not (isinstance(velocity, float) and math.isfinite(velocity) and 0.0 < velocity <= 100.0):
        raise RockcutError(f"--velocity {velocity!r}: expected a speed in (0, 100] m/s")
    if not (isinstance(seed, int) and 0 <= seed < 2 ** 31):
        raise RockcutError(f"--seed {seed!r}: expected an integer in [0, 2^31)")


def run_test(study, layer, method, test, fidelity, out_dir, velocity=None, seed=0, elastic=False, resume=False,
             log=print):
    check_run_args(method, test, velocity, seed)
    study.layer(layer)
    study.test_setup(test, fidelity)
    solver = solver_module(method)
    out_dir = Path(out_dir)
    if out_dir.exists() and not out_dir.is_dir():
        raise RockcutError(f"--out {out_dir}: exists and is not a folder")
    if resume and not (out_dir / "checkpoint.npz").is_file():
        raise RockcutError(f"--resume: no checkpoint.npz in {out_dir} to resume from")
    out_dir.mkdir(parents=True, exist_ok=True)
    cal_data, material = calibration(study, layer, method, fidelity, seed, out_dir, log)
    if not (out_dir / "calibration.json").is_file():
        write_json(out_dir / "calibration.json", cal_data)
    pick, setup, cfg = build_inputs(study, solver, test, fidelity, velocity, seed)
    runner = solver.run_indentation if test == "indentation" else solver.run_linear_cut
    printer = ProgressPrinter(f"{method} {test} {layer} {fidelity}")
    result = runner(material, pick, setup, out_dir=str(out_dir), progress=printer, resume=resume, elastic=elastic)
    printer.done()
    rh = study.setups["roadheader"]
    if test == "indentation":
        metrics = summarize_indentation(result, cfg["drop_fraction"], cfg["min_chip_volume_mm3"] * units.MM3)
    else:
        metrics = summarize_linear_cut(result, cfg["steady_from_mm"] * units.MM, cfg["drop_fraction"],
                                       rh["energy_transfer_ratio"], rh["cutting_power_kw"])
    summary = {
        "method": method, "test": test, "layer": layer, "fidelity": fidelity, "seed": seed,
        "velocity_m_s": setup.velocity, "elastic": elastic, **metrics,
        "cracks_tensile": int(result.cracks_tensile[-1]) if len(result.cracks_tensile) else 0,
        "cracks_shear": int(result.cracks_shear[-1]) if len(result.cracks_shear) else 0,
        "n_bodies": int(result.n_bodies), "steps": int(result.steps), "wall_s": float(result.wall_s),
        "interrupted": bool(result.interrupted),
        "calibration": {k: cal_data.get(k) for k in ("ucs_mpa", "bts_mpa", "e_gpa", "targets", "within_tolerance")},
        "info": getattr(result, "info", {}),
    }
    write_json(out_dir / "result.json", summary)
    write_history(out_dir / "history.csv", result)
    state = "interrupted (partial result; --resume continues)" if result.interrupted else "done"
    log(f"{method} {test} on layer {layer} ({fidelity}): {state}: {summary['steps']} steps, "
        f"{summary['n_bodies']} bodies, {summary['wall_s']:.1f} s wall")
    log(f"  fmax {summary['fmax_kn']:.3f} kN  fpeak {summary['fpeak_kn']:.3f} kN  fmean {summary['fmean_kn']:.3f} kN  "
        f"V {summary['volume_cm3']:.3f} cm3  SE {summary['se_kwh_m3']:.2f} kWh/m3  -> {out_dir}/result.json")
    return summary


def write_history(path, result):
    """history.csv: the contract's columns, and `chip_volume_cm3` last when the solver reports it."""
    cols = ["displacement_mm", "fc_kn", "fn_kn", "fs_kn", "volume_cm3", "cracks_tensile", "cracks_shear"]
    series = [np.asarray(result.displacement) / units.MM, np.asarray(result.force_cutting) / units.KN,
              np.asarray(result.force_normal) / units.KN, np.asarray(result.force_side) / units.KN,
              np.asarray(result.cut_volume) / units.CM3, np.asarray(result.cracks_tensile),
              np.asarray(result.cracks_shear)]
    chips = getattr(result, "chip_volume", None)
    if chips is not None:
        cols.append("chip_volume_cm3")
        series.append(np.asarray(chips) / units.CM3)
    data = np.column_stack(series) if len(result.displacement) else np.zeros((0, len(cols)))
    tmp = Path(str(path) + ".tmp")
    with open(tmp, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(cols)
        for row in data:
            cells = [f"{x:.6g}" for x in row]
            cells[5], cells[6] = int(row[5]), int(row[6])
            w.writerow(cells)
    os.replace(tmp, path)
