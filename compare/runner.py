"""Driving a solver through the contract of docs/solver-api.md: calibrate a layer, run a test, write
calibration.json / result.json / history.csv. The solvers speak SI; this module converts at the edges.
"""
from __future__ import annotations

import csv
import dataclasses
import importlib
import json
import math
import os
import sys
import tempfile
import time
import zipfile
from pathlib import Path

import numpy as np

from . import units
from .conditions import mechanisms_record, solver_mechanisms
from .errors import RockcutError
from .inputs import (FIDELITY_FIELDS, INDENTATION_FIELDS, LAYER_FIELDS, LINEAR_CUT_FIELDS, MICRO_FIELDS, PICK_FIELDS,
                     TOUGHNESS_PER_BTS)
from .metrics import summarize_indentation, summarize_linear_cut
from .progress import progress_for
from .verification import elastic_cone_check
from .provenance import code_fingerprint, input_hash, provenance, utc_now

METHODS = {"dem": "demcut", "fem": "femcut"}
TESTS = ("indentation", "linear_cut")
CALIBRATION_TOLERANCE = 0.10        # the issues' target at coarse fidelity: within 10 %


def solver_module(method):
    if method not in METHODS:
        raise RockcutError(f"--method {method!r}: expected one of {', '.join(METHODS)}")
    name = METHODS[method]
    check_thread_setting()
    try:
        return importlib.import_module(name)
    except ImportError as exc:
        raise RockcutError(f"--method {method}: the solver package '{name}' cannot be imported ({exc})") from None


def check_thread_setting():
    """NUMBA_NUM_THREADS must be a whole number of threads that this machine has (numba fails at import else)."""
    text = os.environ.get("NUMBA_NUM_THREADS")
    if text is None:
        return
    cores = os.cpu_count() or 1
    try:
        n = int(text)
    except ValueError:
        n = None
    if n is None or not 1 <= n <= cores:
        raise RockcutError(f"NUMBA_NUM_THREADS={text!r}: expected an integer in [1, {cores}] (this machine's cores)")


def _from_declarations(spec, values, prefix):
    """{destination name: value in SI} for the fields of `spec` that go to `prefix`.NAME."""
    return {rule.to.split(".", 1)[1]: values[key] * rule.si for key, rule in spec.items()
            if rule.to.startswith(prefix + ".") and values.get(key) is not None}


def lab_targets(layer, shared_toughness_mpa_m05=None):
    """The layer's lab properties in SI, under the names calibrate() takes (from their declarations), with its
    fracture energy G = K_Ic^2 (1 - nu^2) / E from the layer's own toughness or, absent, the shared one (a study's
    [model] fem_toughness_mpa_m05, for femcut) or, absent too, the estimate from its BTS."""
    t = _from_declarations(LAYER_FIELDS, layer.properties, "calibrate")
    given = layer.properties.get("fracture_toughness_mpa_m05")
    if given is None:
        given = shared_toughness_mpa_m05
    kic = given * LAYER_FIELDS["fracture_toughness_mpa_m05"].si if given is not None else TOUGHNESS_PER_BTS * t["bts"]
    t["fracture_energy"] = kic * kic * (1.0 - t["poisson"] ** 2) / t["young"]
    return t


def micro_properties_si(layer):
    """Table 5-style micro-properties (if the study gives them for this layer) in SI."""
    m = layer.micro_properties
    return _from_declarations(MICRO_FIELDS, m, "start") if m else None


def cache_root():
    """The caller's cache: calibrations, runs and packings live under it ($ROCKCUT_CACHE, else ~/.cache/rockcut)."""
    return Path(os.environ.get("ROCKCUT_CACHE") or os.path.join(os.path.expanduser("~"), ".cache", "rockcut"))


def _cache_dir():
    return cache_root() / "calibrations"


def calibration_inputs(study, layer, solver, fidelity):
    """(lab targets in SI, the set-up whose resolution calibrates, the start material or None)."""
    lay = study.layer(layer)
    targets = lab_targets(lay, study.model.get("fem_toughness_mpa_m05") if solver.__name__ == "femcut" else None)
    if solver.__name__ == "demcut" and study.model.get("dem_bonds", "brittle") in ("brittle", "flat_joint"):
        targets.pop("fracture_energy")      # brittle bonds: the reference study's parallel bond, or flat joints
    micro = micro_properties_si(lay)
    start = None
    if micro is not None and hasattr(solver, "material_from_micro_properties"):
        start = solver.material_from_micro_properties(micro, targets)
    if solver.__name__ == "demcut" and study.model.get("dem_bond_friction", "start") == "fitted":
        targets["fit_friction_angle"] = True  # the bonds' friction angle fitted to the layer's, with a triaxial
    contacts = _dem_contacts(study) if solver.__name__ == "demcut" else {}
    if solver.__name__ == "demcut" and study.model.get("dem_bonds") == "flat_joint":
        # the calibration starts from demcut's own flat-joint start (micro-properties are a parallel bond's)
        start = solver.start_material(targets["density"], targets["young"], targets["ucs"], targets["bts"],
                                      bond_law="flat_joint")
        contacts = {**contacts, "slit_fraction": float(study.model.get("dem_slit_fraction") or 0.0)}
    if contacts:
        # the calibration fits the bonds' strengths around the contacts the study asks for
        if start is None:
            start = solver.start_material(targets["density"], targets["young"], targets["ucs"], targets["bts"])
        start = dataclasses.replace(start, **contacts)
    strip = _fem_strip(study) if solver.__name__ == "femcut" else None
    if strip is not None:
        targets["bts_strip_half_angle_deg"] = strip
    fem_law = _fem_material(study, targets) if solver.__name__ == "femcut" else {}
    if fem_law:
        # these laws change the strengths they are fitted to (layer b at coarse, fitted with crushed rock eroding:
        # UCS 21.3 -> 27.9 MPa, BTS 4.04 -> 3.47 MPa with crushed rock keeping its pressure), so the calibration
        # runs with them
        start = solver.Material.from_lab(**{k: targets[k] for k in ("density", "young", "poisson", "bts", "cohesion",
                                                                    "friction_angle_deg")}, **fem_law)
    return targets, study.test_setup("linear_cut", fidelity), start


def _dem_contacts(study):
    """{demcut Material field: value} of the grain contacts the study's [model] sets (none: the start's)."""
    model = study.model
    names = {"dem_rolling_resistance": "rolling_resistance", "dem_grain_friction": "friction"}
    return {field: float(model[key]) for key, field in names.items() if model.get(key) is not None}


def _fem_strip(study):
    """femcut's Brazilian strip half-angle in deg from the study's [model], or None (femcut's own)."""
    value = study.model.get("fem_brazilian_strip_deg")
    return None if value is None else float(value)


def hoek_brown_m(ucs, bts):
    """Hoek-Brown's m of intact rock whose envelope s1 = s3 + ucs sqrt(m s3 / ucs + 1) passes through the uniaxial
    tensile strength bts: m = ucs/bts - bts/ucs (Hoek's estimate m ~ ucs/bts, made exact)."""
    return ucs / bts - bts / ucs


def _fem_material(study, targets=None):
    """{femcut Material field: value} of the laws the study's [model] switches on (none: the default law).
    The Hoek-Brown m is the layer's (from the lab targets' UCS and BTS), so it is set only when the targets are
    given: the calibration's start carries it, and the calibrated material keeps it."""
    model, out = study.model, {}
    envelope = model.get("fem_shear_envelope", "drucker_prager")
    if targets is not None and envelope == "hoek_brown":
        out["hoek_brown_m"] = hoek_brown_m(targets["ucs"], targets["bts"])
    if envelope == "mohr_coulomb":
        out["mohr_coulomb_onset"] = True
    if model.get("fem_crushed_rock", "erodes") == "keeps_pressure":
        out["crushed_keeps_pressure"] = True
    if model.get("fem_strength_cov"):
        out["strength_cov"] = float(model["fem_strength_cov"])
    return out


def _calibration_key(study, layer, method, fidelity, seed, solver):
    """(cache file name, input hash): the hash covers every input that changes a calibration."""
    targets, setup, start = calibration_inputs(study, layer, solver, fidelity)
    digest = input_hash(method=method, targets=targets, resolution_mm=setup["resolution_mm"], start=start,
                        fidelity=fidelity, fidelity_settings=study.setups["fidelity"][fidelity], seed=seed,
                        mechanisms={}, conditions={}, solver_code=code_fingerprint(solver))
    return f"{study.folder.resolve().name}-{layer}-{method}-{fidelity}-s{seed}-{digest}.json", digest


def _read_umask():
    mask = os.umask(0)
    os.umask(mask)
    return mask


_UMASK = _read_umask()      # read once, at import: os.umask sets as it reads, and a worker has many threads


def _atomic_write(path, write, option):
    """Write through a temporary file beside the target, then rename: a half-written file never replaces a
    good one. A symlink's target is written (the link stays); a path that is not a regular file is refused.
    A failure names the option whose path failed and leaves no temporary file behind."""
    path = Path(path)
    target = path.resolve() if path.is_symlink() else path
    if target.exists() and not target.is_file():
        raise RockcutError(f"{option} {path}: not a regular file (give the path of a file to write)")
    tmp = None
    try:
        # a name of its own for each writer: two threads of one Dask worker can write the same cache entry at once
        fd, tmp = tempfile.mkstemp(prefix=f".{target.name}.", suffix=".tmp", dir=target.parent)
        with os.fdopen(fd, "w", newline="") as fh:
            write(fh)
        os.chmod(tmp, 0o666 & ~_UMASK)      # mkstemp makes it private; a result is not
        os.replace(tmp, target)
    except OSError as exc:
        if tmp is not None:
            try:
                os.unlink(tmp)
            except OSError:
                pass
        raise RockcutError(f"{option} {path}: cannot write: {exc.strerror or exc}") from None
    except BaseException:      # Ctrl-C or a bug in the writer: the target is untouched, and no temporary is left
        if tmp is not None and os.path.exists(tmp):
            os.unlink(tmp)
        raise


def write_json(path, data, option="--out"):
    def write(fh):
        json.dump(_jsonable(data), fh, indent=2)
        fh.write("\n")
    _atomic_write(path, write, option)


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
    targets, setup, start = calibration_inputs(study, layer, solver, fidelity)
    name, key = _calibration_key(study, layer, method, fidelity, seed, solver)
    started = utc_now()
    if out_dir is not None:
        Path(out_dir).mkdir(parents=True, exist_ok=True)
    printer = progress_for(f"calibrate {method} {layer} {fidelity}")
    t0 = time.monotonic()
    cache = _cache_dir()
    cache.mkdir(parents=True, exist_ok=True)
    # finished trials are journalled beside the cache entry: an interrupted calibration resumes from them
    cal = solver.calibrate(**targets, resolution=setup["resolution_mm"] * units.MM, fidelity=fidelity,
                           seed=seed, progress=printer, start=start, journal=str(cache / (name + ".trials")))
    printer.done()
    achieved = {"ucs_mpa": cal.achieved["ucs"] / units.MPA, "bts_mpa": cal.achieved["bts"] / units.MPA,
                "e_gpa": cal.achieved["young"] / units.GPA}
    target = {"ucs_mpa": lay.ucs_mpa, "bts_mpa": lay.bts_mpa, "e_gpa": lay.e_gpa}
    if "friction_angle_deg" in cal.achieved:      # a fourth target (demcut, [model] dem_bond_friction = "fitted")
        achieved["friction_angle_deg"] = cal.achieved["friction_angle_deg"]
        target["friction_angle_deg"] = lay.friction_angle_deg
    rel = {k: achieved[k] / target[k] - 1.0 for k in target}
    # a solver may say why its fit does not stand for the rock although it meets the targets
    problems = [str(p) for p in getattr(cal, "problems", ())]
    data = {
        "method": method, "layer": layer, "fidelity": fidelity, "seed": seed, "study": str(study.folder),
        "model": dict(study.model), "resolution_mm": setup["resolution_mm"],
        "targets": target, **achieved, "rel_error": rel,
        "within_tolerance": all(abs(v) <= CALIBRATION_TOLERANCE for v in rel.values()) and not problems,
        "tolerance": CALIBRATION_TOLERANCE,
        "problems": problems,
        "ucs_bts_ratio": {"target": lay.ucs_bts_ratio, "achieved": achieved["ucs_mpa"] / achieved["bts_mpa"]},
        "material": dataclasses.asdict(cal.material),
        "iterations": list(getattr(cal, "iterations", [])),
        "notes": getattr(cal, "notes", ""),
        "wall_s": time.monotonic() - t0,
        "input_hash": key,
        "provenance": provenance(solver, key, started),
    }
    if out_dir is not None:
        write_json(Path(out_dir) / "calibration.json", data)
    write_json(cache / name, data)
    log(f"calibrated {method} to layer {layer} at {fidelity} fidelity in {data['wall_s']:.1f} s:")
    for k in target:
        log(f"  {k:<8} target {target[k]:8.2f}  achieved {achieved[k]:8.2f}  ({rel[k]:+.1%})")
    if data["notes"]:
        log(f"  note: {data['notes']}")
    warning = calibration_warning(data)
    if warning:
        print(f"warning: {warning}", file=sys.stderr)
    return data, cal.material


def cached_calibration(study, layer, method, fidelity, seed, out_dir=None):
    """A calibration already made for these settings (out_dir first, then the cache), or None."""
    solver = solver_module(method)
    name, key = _calibration_key(study, layer, method, fidelity, seed, solver)
    candidates = []
    if out_dir is not None:
        candidates.append(Path(out_dir) / "calibration.json")
    candidates.append(_cache_dir() / name)
    for path in candidates:
        if path.is_file():
            try:
                data = json.loads(path.read_text())
            except (OSError, json.JSONDecodeError):
                continue
            if data.get("input_hash") == key:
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


def _keep_calibration_beside(out_dir, cal_data):
    """The output folder's calibration.json is the calibration its run used."""
    path = Path(out_dir) / "calibration.json"
    try:
        same = json.loads(path.read_text()).get("input_hash") == cal_data.get("input_hash")
    except (OSError, ValueError):
        same = False
    if not same:
        write_json(path, cal_data)


def _tuples(d):
    return {k: tuple(v) if isinstance(v, list) else v for k, v in d.items()}


def _solver_kwargs(method, solver, cls, where, spec, values):
    """The solver dataclass's keyword arguments for the declared fields of one set-up section, in SI.

    A declared field the solver's dataclass cannot take is refused here, naming the field and the method."""
    names = {f.name for f in dataclasses.fields(cls)}
    out = {}
    for key, rule in spec.items():
        to = rule.to
        if ":" in to:                       # "fem:setup.x": a field of one method's set-up only
            only, to = to.split(":", 1)
            if only != method:
                continue
        if key not in values or not to.startswith(("setup.", "pick.")):
            continue
        field = to.split(".", 1)[1]
        if field not in names:
            raise RockcutError(f"setups.toml {where}.{key}: method {method} ({solver.__name__}) cannot take it "
                               f"(its {cls.__name__} has no field {field})")
        v = values[key]
        out[field] = tuple(x * rule.si for x in v) if isinstance(v, tuple) else v * rule.si
    return out


def refusals(study, method, solver, test, fidelity):
    """Declared inputs that no solver can model yet: refused before any work, unless at the modelled value."""
    cfg = study.test_setup(test, fidelity)
    spec = INDENTATION_FIELDS if test == "indentation" else LINEAR_CUT_FIELDS
    for key, rule in spec.items():
        if rule.to == "refused-unless-0" and cfg.get(key, 0.0) != 0.0:
            raise RockcutError(f"setups.toml {test}.{key} = {cfg[key]:g}: method {method} ({solver.__name__}) cannot "
                               f"model it: the pick moves along the top face's normal (allowed: 0)")


def wave_speed(layer):
    """The layer's bar-wave speed sqrt(E / rho) in m/s, from its Table 3 modulus and density."""
    return math.sqrt(layer.e_gpa * units.GPA / (layer.density_g_cm3 * units.G_CM3))


def fem_mass_scaling(study, layer, velocity):
    """femcut's density factor for a run of `layer` at `velocity` m/s under the study's `fem_min_speed_ratio`:
    (ratio c / v)^2 where that exceeds 1, else 1 (also when the study does not set it)."""
    ratio = study.model.get("fem_min_speed_ratio")
    if ratio is None:
        return 1.0
    return max(1.0, (float(ratio) * wave_speed(layer) / velocity) ** 2)


def build_inputs(study, solver, test, fidelity, velocity=None, seed=0, method=None, layer=None):
    """The solver's Pick and set-up for `test`, built from the declarations in compare/inputs.py. `layer` (a
    Layer) is needed only where a setting depends on the rock (fem_min_speed_ratio)."""
    method = method or solver.__name__
    pick = solver.Pick(**_solver_kwargs(method, solver, solver.Pick, "pick", PICK_FIELDS, study.setups["pick"]))
    cfg = study.test_setup(test, fidelity)
    cls = solver.IndentationSetup if test == "indentation" else solver.LinearCutSetup
    spec = INDENTATION_FIELDS if test == "indentation" else LINEAR_CUT_FIELDS
    kwargs = _solver_kwargs(method, solver, cls, test, {**spec, **FIDELITY_FIELDS}, cfg)
    if velocity is not None:
        kwargs["velocity"] = velocity
    fragments = study.model.get("fem_fragments")
    if method == "fem" and fragments is not None:
        kwargs["fragments_through"] = fragments
    debris = study.model.get("fem_debris_friction")
    if method == "fem" and debris is not None:
        kwargs["debris_friction"] = float(debris)
    for key, field in (("dem_local_damping", "local_damping"), ("dem_contact_damping", "contact_damping")):
        value = study.model.get(key)
        if method == "dem" and value is not None:
            kwargs[field] = float(value)
    if method == "fem" and study.model.get("fem_min_speed_ratio") is not None:
        if layer is None:
            raise ValueError("build_inputs: [model] fem_min_speed_ratio scales by the layer's wave speed; pass layer=")
        kwargs["mass_scaling"] = fem_mass_scaling(study, layer, kwargs.get("velocity", cfg["velocity_m_s"]))
    setup = cls(**kwargs, seed=seed)
    return pick, setup, cfg


def check_run_args(method, test, velocity, seed):
    if method not in METHODS:
        raise RockcutError(f"--method {method!r}: expected one of {', '.join(METHODS)}")
    if test not in TESTS:
        raise RockcutError(f"--test {test!r}: expected one of {', '.join(TESTS)}")
    if velocity is not None and not (isinstance(velocity, float) and math.isfinite(velocity) and 0.0 < velocity <= 100.0):
        raise RockcutError(f"--velocity {velocity!r}: expected a speed in (0, 100] m/s")
    if not (isinstance(seed, int) and 0 <= seed < 2 ** 31):
        raise RockcutError(f"--seed {seed!r}: expected an integer in [0, 2^31)")


RUN_FILES = ("result.json", "lab.json", "history.csv", "checkpoint.npz", "calibration.json")
SNAPSHOT_SUFFIXES = (".vtu", ".vtp", ".vtk", ".pvd")


def _read_json(path):
    try:
        return json.loads(Path(path).read_text())
    except (OSError, ValueError):
        return None


def _what(data):
    return (f"a {data.get('method', '?')} {data.get('test', '?')} run of layer {data.get('layer', '?')} "
            f"({data.get('fidelity', '?')}, seed {data.get('seed', '?')})")


def check_checkpoint(path):
    """A checkpoint that cannot be read (garbage, truncated) is refused in one line before any work."""
    if not zipfile.is_zipfile(path):
        raise RockcutError(f"--resume: {path} is not a checkpoint (corrupt or truncated): run again with --overwrite")
    try:
        with np.load(path, allow_pickle=False) as z:
            for name in z.files:
                z[name]
    except (OSError, ValueError, zipfile.BadZipFile, EOFError) as exc:
        raise RockcutError(f"--resume: {path} is corrupt or truncated ({type(exc).__name__}): run again with "
                           "--overwrite") from None


def guard_out_dir(out_dir, result_name, key, resume, overwrite, log=print):
    """Decide what a run may do with its output folder, before any work.

    Returns the finished result of this very run (same input hash) if there is one, else None. Refuses a
    folder holding another run (another method, layer, test or any other input) unless `overwrite`, which
    then clears that run's files; refuses a resume whose checkpoint belongs to other inputs or is corrupt.
    """
    out_dir = Path(out_dir)
    if out_dir.exists() and not out_dir.is_dir():
        raise RockcutError(f"--out {out_dir}: exists and is not a folder")
    held = next((d for d in (_read_json(out_dir / n) for n in ("result.json", "lab.json")) if d is not None), None)
    if resume:
        ckpt = out_dir / "checkpoint.npz"
        if not ckpt.is_file():
            raise RockcutError(f"--resume: no checkpoint.npz in {out_dir} to resume from")
        check_checkpoint(ckpt)
        if held is None or held.get("input_hash") != key:
            what = _what(held) if held else "a run whose inputs are not on record"
            raise RockcutError(f"--resume: the checkpoint in {out_dir} belongs to {what} with other inputs: resume "
                               "with the options it was started with, or start again with --overwrite")
        return None
    if not out_dir.is_dir():
        return None
    if held is not None and held.get("input_hash") == key and not overwrite:
        if held.get("interrupted"):
            raise RockcutError(f"--out {out_dir}: holds this run, interrupted: --resume continues it, --overwrite "
                               "starts it again")
        if (out_dir / result_name).is_file():
            log(f"{out_dir}/{result_name} is this run, finished (same inputs): nothing to do (--overwrite runs it again)")
            return held
    leftovers = [p for p in out_dir.iterdir() if p.name in RUN_FILES or p.suffix in SNAPSHOT_SUFFIXES]
    if held is not None and held.get("input_hash") != key or held is None and any(p.name != "calibration.json"
                                                                                   for p in leftovers):
        if not overwrite:
            what = _what(held) if held else f"files of another run ({leftovers[0].name})"
            raise RockcutError(f"--out {out_dir}: holds {what}, with other inputs: choose another folder, or give "
                               "--overwrite to replace it")
    if overwrite:
        for p in leftovers:
            p.unlink()
    return None


def _start(study, layer, method, fidelity, seed, out_dir, result_name, key, resume, overwrite, log):
    """The output folder's rules, then the calibration: (finished result or None, start time, calibration, material)."""
    finished = guard_out_dir(out_dir, result_name, key, resume, overwrite, log)
    if finished is not None:
        return finished, None, None, None
    started = utc_now()
    out_dir.mkdir(parents=True, exist_ok=True)
    cal_data, material = calibration(study, layer, method, fidelity, seed, out_dir, log)
    _keep_calibration_beside(out_dir, cal_data)
    return None, started, cal_data, run_material(study, method, material)


def run_material(study, method, material):
    """The material a run uses: the calibrated one, with the study's femcut laws (the calibration was made with
    them too: see calibration_inputs)."""
    law = _fem_material(study) if method == "fem" else {}
    return dataclasses.replace(material, **law) if law else material


def _run_inputs(study, layer, method, test, fidelity, velocity, seed, elastic, conditions, mechanisms):
    """Every input of a run, checked: (solver, pick, set-up, set-up table, mechanisms, input hash)."""
    check_run_args(method, test, velocity, seed)
    lay = study.layer(layer)
    study.test_setup(test, fidelity)
    solver = solver_module(method)
    refusals(study, method, solver, test, fidelity)
    pick, setup, cfg = build_inputs(study, solver, test, fidelity, velocity, seed, method, layer=lay)
    mechs = solver_mechanisms(method, solver, mechanisms, conditions, lay, seed, pick.tip_radius)
    key = input_hash(method=method, layer=layer, test=test, fidelity=fidelity, pick=pick, setup=setup,
                     mechanisms=mechs, elastic=elastic, calibration=_calibration_key(study, layer, method, fidelity,
                                                                                     seed, solver)[1],
                     solver_code=code_fingerprint(solver), model=study.model)
    return solver, pick, setup, cfg, mechs, key


def run_key(study, layer, method, test, fidelity, velocity=None, seed=0, elastic=False, conditions=None,
            mechanisms=None):
    """The input hash that run_test writes into result.json (and binds --resume to)."""
    return _run_inputs(study, layer, method, test, fidelity, velocity, seed, elastic, dict(conditions or {}),
                       dict(mechanisms or {}))[-1]


def run_test(study, layer, method, test, fidelity, out_dir, velocity=None, seed=0, elastic=False, resume=False,
             log=print, conditions=None, mechanisms=None, overwrite=False):
    """Run `test` on `layer` with `method`; write result.json and history.csv.

    `conditions` ({column: value}, user units) are recorded; `mechanisms` ({name: theta or None}) switch on
    the physics that reads them. Every input is checked before any work starts.
    """
    conditions, mechanisms = dict(conditions or {}), dict(mechanisms or {})
    solver, pick, setup, cfg, mechs, key = _run_inputs(study, layer, method, test, fidelity, velocity, seed, elastic,
                                                       conditions, mechanisms)
    lay = study.layer(layer)
    out_dir = Path(out_dir)
    finished, started, cal_data, material = _start(study, layer, method, fidelity, seed, out_dir, "result.json",
                                                   key, resume, overwrite, log)
    if finished is not None:
        return finished
    runner = solver.run_indentation if test == "indentation" else solver.run_linear_cut
    printer = progress_for(f"{method} {test} {layer} {fidelity}", upper_bound=test == "indentation")
    result = runner(material, pick, setup, mechanisms=mechs, out_dir=str(out_dir), progress=printer, resume=resume,
                    elastic=elastic)
    printer.done()
    rh = study.setups["roadheader"]
    if test == "indentation":
        metrics = summarize_indentation(result, cfg["drop_fraction"], cfg["min_chip_volume_mm3"] * units.MM3)
    else:
        metrics = summarize_linear_cut(result, cfg["steady_from_mm"] * units.MM, cfg["drop_fraction"],
                                       rh["energy_transfer_ratio"], rh["cutting_power_kw"])
    summary = {
        "method": method, "test": test, "layer": layer, "fidelity": fidelity, "seed": seed,
        "velocity_m_s": setup.velocity, "elastic": elastic,
        "conditions": conditions, "mechanisms": mechanisms_record(mechanisms), "model": dict(study.model),
        **metrics,
        "cracks_tensile": int(result.cracks_tensile[-1]) if len(result.cracks_tensile) else 0,
        "cracks_shear": int(result.cracks_shear[-1]) if len(result.cracks_shear) else 0,
        "n_bodies": int(result.n_bodies), "steps": int(result.steps), "wall_s": float(result.wall_s),
        "interrupted": bool(result.interrupted),
        "calibration": {k: cal_data.get(k) for k in ("ucs_mpa", "bts_mpa", "e_gpa", "targets", "within_tolerance",
                                                       "problems")},
        "info": getattr(result, "info", {}),
        "input_hash": key,
        "provenance": provenance(solver, key, started),
    }
    summary["energy_shares"] = energy_shares(summary["info"])
    if elastic and test == "indentation":
        summary["elastic_check"] = elastic_cone_check(
            result.displacement, result.force_cutting, young=cal_data["e_gpa"] * units.GPA, poisson=lay.poisson,
            tip_angle_deg=pick.tip_angle_deg, tip_radius=pick.tip_radius)
    summary["warnings"] = run_warnings(summary, cfg)
    if not result.interrupted and (out_dir / "checkpoint.npz").is_file():
        (out_dir / "checkpoint.npz").unlink()          # finished: nothing is left to resume
    write_json(out_dir / "result.json", summary)
    write_history(out_dir / "history.csv", result)
    for w in summary["warnings"]:
        print(f"warning: {w}", file=sys.stderr)
    state = "interrupted (partial result; --resume continues)" if result.interrupted else "done"
    log(f"{method} {test} on layer {layer} ({fidelity}): {state}: {summary['steps']} steps, "
        f"{summary['n_bodies']} bodies, {summary['wall_s']:.1f} s wall")
    log(f"  fmax {summary['fmax_kn']:.3f} kN  fpeak {summary['fpeak_kn']:.3f} kN  fmean {summary['fmean_kn']:.3f} kN  "
        f"V {summary['volume_cm3']:.3f} cm3  SE {summary['se_kwh_m3']:.2f} kWh/m3  -> {out_dir}/result.json")
    check = summary.get("elastic_check")
    if check:
        log(f"  elastic cone vs Sneddon over {check['range_mm'][0]:.2f}-{check['range_mm'][1]:.1f} mm (E "
            f"{check['young_gpa']:.2f} GPa of the calibration): exponent {check['exponent']:.2f} (2 +- 0.3), "
            f"F / Sneddon {check['ratio']:.2f} (1 +- 0.25): {'within' if check['within'] else 'OUTSIDE'}")
    if mechanisms:
        log("  mechanisms: " + ", ".join(f"{k}" + ("" if v is None else f"={v:g}")
                                         for k, v in mechanisms_record(mechanisms).items()))
    return summary


ENERGY_TOLERANCE = 0.02            # an energy balance off by more than this is printed


def calibration_warning(cal):
    if cal.get("within_tolerance", True):
        return None
    rel = cal.get("rel_error") or {}
    misses = ", ".join(f"{k.split('_')[0].upper()} {v:+.1%}" for k, v in rel.items()
                       if v is not None and abs(v) > cal.get("tolerance", CALIBRATION_TOLERANCE))
    if cal.get("problems"):
        return (f"the {cal.get('method')} calibration of layer {cal.get('layer')} is not a model of the rock: "
                + "; ".join(cal["problems"]))
    return (f"the {cal.get('method')} calibration of layer {cal.get('layer')} is outside its "
            f"{cal.get('tolerance', CALIBRATION_TOLERANCE):.0%} tolerance ({misses})")


def energy_shares(info):
    """Where the pick's work went, as shares of it: {damping, friction, kinetic} (None where a solver does not
    report the term). The damping share says how far a run is from quasi-static: local damping takes work that
    the rock would otherwise spend on cracking or throw as debris."""
    energy = (info or {}).get("energy") or {}
    work = energy.get("work_pick", energy.get("work"))
    if not work or not math.isfinite(work) or work <= 0:
        return {"damping": None, "friction": None, "kinetic": None}
    return {k: (float(energy[k]) / work if energy.get(k) is not None else None)
            for k in ("damping", "friction", "kinetic")}


def run_warnings(summary, cfg):
    """What a user must see, not only find in the JSON."""
    out = []
    if summary["test"] == "indentation" and not summary.get("chipped", True) and not summary["interrupted"]:
        out.append(f"no chip separated within the test's depth ({cfg['max_depth_mm']:g} mm): F-max "
                   f"{summary['fmax_kn']:.3f} kN is the curve's maximum, not a chipping force")
    cal = summary.get("calibration") or {}
    if cal.get("problems"):
        out.append("the calibration this run used is not a model of the rock: " + "; ".join(cal["problems"]))
    elif cal.get("within_tolerance") is False:
        out.append(f"the calibration this run used is outside its tolerance (UCS {cal.get('ucs_mpa', math.nan):.2f} "
                   f"against {cal.get('targets', {}).get('ucs_mpa', math.nan):.2f} MPa, BTS "
                   f"{cal.get('bts_mpa', math.nan):.2f} against {cal.get('targets', {}).get('bts_mpa', math.nan):.2f} MPa)")
    energy = (summary.get("info") or {}).get("energy") or {}
    err = energy.get("relative_error")
    if err is None and summary["elastic"] and energy.get("work_pick"):
        # femcut accounts every term but the damage dissipation, which is nil in an elastic run
        work = energy["work_pick"] + energy.get("work_supports", 0.0)
        held = sum(energy.get(k, 0.0) for k in ("kinetic", "stored", "penalty", "damping", "friction"))
        err = (work - held) / work if work > 0 else None
    if err is not None and math.isfinite(err) and abs(err) > ENERGY_TOLERANCE:
        out.append(f"the energy balance is off by {err:+.1%} (more than {ENERGY_TOLERANCE:.0%}): the run is not "
                   "trustworthy at this resolution or time step")
    if (summary.get("info") or {}).get("step_limit_reached"):
        out.append("the run hit its step limit before the test's end")
    return out


LAB_TESTS = ("ucs", "bts", "triaxial")


def run_lab(study, layer, method, test, fidelity, out_dir, seed=0, log=print, conditions=None, mechanisms=None,
            overwrite=False):
    """A virtual lab test (UCS, Brazilian or triaxial) on the calibrated material; writes lab.json."""
    conditions, mechanisms = dict(conditions or {}), dict(mechanisms or {})
    if test not in LAB_TESTS:
        raise RockcutError(f"--test {test!r}: expected one of {', '.join(LAB_TESTS)}")
    if not (isinstance(seed, int) and 0 <= seed < 2 ** 31):
        raise RockcutError(f"--seed {seed!r}: expected an integer in [0, 2^31)")
    lay = study.layer(layer)
    study.test_setup("linear_cut", fidelity)
    solver = solver_module(method)
    if not hasattr(solver, "virtual_test"):
        raise RockcutError(f"rockcut lab: method {method} ({solver.__name__}) has no virtual_test")
    if "confinement" in mechanisms:
        raise RockcutError("--mechanism confinement: a lab test takes its confining stress as the triaxial test's "
                           "(use --test triaxial --with confining_stress_mpa=VALUE)")
    sigma3_mpa = conditions.get("confining_stress_mpa") or 0.0
    if test != "triaxial" and sigma3_mpa:
        raise RockcutError(f"--with confining_stress_mpa={sigma3_mpa:g}: the {test} test is unconfined "
                           "(use --test triaxial)")
    pick_radius = study.setups["pick"]["tip_radius_mm"] * units.MM
    mechs = solver_mechanisms(method, solver, mechanisms, conditions, lay, seed, pick_radius)
    out_dir = Path(out_dir)
    resolution = study.test_setup("linear_cut", fidelity)["resolution_mm"] * units.MM
    key = input_hash(method=method, layer=layer, test=test, confining_stress_mpa=sigma3_mpa, mechanisms=mechs,
                     resolution=resolution, fidelity=fidelity, seed=seed, solver_code=code_fingerprint(solver),
                     calibration=_calibration_key(study, layer, method, fidelity, seed, solver)[1],
                     model=study.model)
    finished, started, cal_data, material = _start(study, layer, method, fidelity, seed, out_dir, "lab.json",
                                                   key, False, overwrite, log)
    if finished is not None:
        return finished
    printer = progress_for(f"{method} {test} {layer} {fidelity}", lab=True)
    strip = _fem_strip(study) if method == "fem" else None
    extra = {} if strip is None else {"bts_strip_half_angle_deg": strip}  # the strip the layer was calibrated with
    res = solver.virtual_test(material, test, confining_stress=sigma3_mpa * units.MPA, mechanisms=mechs,
                              resolution=resolution, fidelity=fidelity, seed=seed, progress=printer, **extra)
    printer.done()
    young = float(res.young)
    data = {"method": method, "layer": layer, "test": test, "fidelity": fidelity, "seed": seed,
            "peak_mpa": float(res.peak) / units.MPA,
            "e_gpa": young / units.GPA if math.isfinite(young) else None,
            "confining_stress_mpa": float(res.confining_stress) / units.MPA,
            "conditions": conditions, "mechanisms": mechanisms_record(mechanisms), "model": dict(study.model),
            "lab": {"ucs_mpa": lay.ucs_mpa, "bts_mpa": lay.bts_mpa, "e_gpa": lay.e_gpa,
                    "softening_coefficient": lay.softening_coefficient},
            "calibration": {k: cal_data.get(k) for k in ("ucs_mpa", "bts_mpa", "e_gpa", "within_tolerance")},
            "curve": {"strain": np.asarray(res.strain), "stress_mpa": np.asarray(res.stress) / units.MPA},
            "info": getattr(res, "info", {}), "input_hash": key, "provenance": provenance(solver, key, started)}
    if test == "ucs":
        data["ucs_mpa"] = data["peak_mpa"]
    elif test == "bts":
        data["bts_mpa"] = data["peak_mpa"]
    write_json(out_dir / "lab.json", data)
    extra = f" at sigma3 {data['confining_stress_mpa']:g} MPa" if test == "triaxial" else ""
    e_text = f", E {data['e_gpa']:.2f} GPa" if data["e_gpa"] is not None else ""
    log(f"{method} {test} on layer {layer} ({fidelity}){extra}: peak {data['peak_mpa']:.2f} MPa{e_text} "
        f"-> {out_dir}/lab.json")
    return data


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

    def write(fh):
        w = csv.writer(fh)
        w.writerow(cols)
        for row in data:
            cells = [f"{x:.6g}" for x in row]
            cells[5], cells[6] = int(row[5]), int(row[6])
            w.writerow(cells)
    _atomic_write(path, write, "--out")
