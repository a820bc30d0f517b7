"""The `rockcut` command line.

    rockcut study STUDY [--json FILE]
    rockcut calibrate STUDY --layer L --method {dem,fem} --fidelity {smoke,coarse,paper} --out DIR
    rockcut compare STUDY --layer L --fidelity F --out DIR [--methods dem,fem]
    rockcut run STUDY --layer L --method {dem,fem} --test {indentation,linear_cut} --fidelity F --out DIR
                [--velocity M_S] [--seed N] [--elastic] [--resume]
    rockcut lab STUDY --layer L --method {dem,fem} --test {ucs,bts,triaxial} --fidelity F --out DIR
    rockcut mechanisms [--json FILE]
    rockcut report STUDY [--layers all|L,...] [--fidelity F] [--methods dem,fem] [--seeds 0-4] [--out DIR]
                [--scheduler ADDRESS] [--workers N] [--no-render]
run and compare also take --layers all|L,... and --seeds 0-4 (one batch through Dask, one summary table);
run, calibrate and lab also take [--with COLUMN=VALUE]... [--mechanism NAME[=THETA]]...
calibrate, run, lab, compare, diagnose and report also take [--model KEY=VALUE]... (setups.toml's [model] switches)

Errors reach the user as one line and a non-zero exit status, never a traceback.
"""
from __future__ import annotations

import argparse
import signal
import sys

from .errors import RockcutError


class _Parser(argparse.ArgumentParser):
    def error(self, message):
        self.exit(2, f"{self.prog}: error: {message} (see {self.prog} --help)\n")


def _study_cmd(args):
    from .lab_tests import reduction_report
    from .runner import write_json
    from .provenance import provenance, utc_now
    from .study import format_reduction, format_table, paper_arithmetic, study_report
    started = utc_now()
    study = _load_study(args)
    rows = study_report(study)
    reduction = reduction_report(study)
    print(f"{study.name}: {len(rows)} layers, {len(study.specimens)} indentation specimens")
    print(format_table(rows, paper_arithmetic(study)))
    if reduction:
        print(format_reduction(reduction))
        for r in rows:
            r["lab_tests_reduction"] = reduction.get(r["layer"])
    if args.json:
        write_json(args.json, {"layers": rows, "provenance": provenance(None, None, started)}, "--json")
        print(f"wrote {args.json}")
    return 0


def _load_study(args):
    """The study folder, with the [model] switches of --model KEY=VALUE (if the command takes it) applied."""
    from .case import load_study, parse_model, with_model
    overrides = parse_model(getattr(args, "model", None))
    _check_model_methods(overrides, _methods_of(args))
    return with_model(load_study(args.study), overrides)


def _methods_of(args):
    if getattr(args, "method", None):
        return [args.method]
    return [m.strip() for m in (getattr(args, "methods", None) or "dem,fem").split(",")]


def _check_model_methods(overrides, methods):
    """A switch given on the command line must reach a method the command runs (a study file may hold both
    solvers' switches, but an option that changes nothing is a mistake)."""
    for key in overrides:
        method = key.split("_", 1)[0]         # every [model] key is dem_... or fem_... (inputs.MODEL_FIELDS)
        if method not in methods:
            raise RockcutError(f"--model {key}: a switch of method {method}, and this command runs "
                               f"{', '.join(methods)} only")


def _conditions_and_mechanisms(args, study, solver=None):
    from .conditions import check_needs, check_supported, parse_conditions, parse_mechanisms
    conditions = parse_conditions(args.with_)
    mechanisms = parse_mechanisms(args.mechanism)
    if solver is not None:
        check_supported(args.method, solver, mechanisms)
        check_needs(mechanisms, conditions)
    return conditions, mechanisms


def _init_cmd(args):
    import shutil
    from pathlib import Path
    target = Path(args.dir)
    if target.exists() and any(target.iterdir()):
        raise RockcutError(f"init {target}: the folder exists and is not empty (nothing was written)")
    source = Path(__file__).resolve().parent / "templates"
    target.mkdir(parents=True, exist_ok=True)
    for name in ("layers.toml", "setups.toml", "indentation.csv", "lab_tests.csv"):
        shutil.copyfile(source / name, target / name)
    print(f"wrote a study template in {target}: layers.toml (one example layer, commented), setups.toml, "
          f"indentation.csv (measured specimens), lab_tests.csv (raw lab tests, optional)")
    print(f"next: edit them, then rockcut study {target}")
    return 0


def _calibrate_cmd(args):
    from .runner import calibrate_layer, solver_module
    study = _load_study(args)
    study.layer(args.layer)
    study.test_setup("linear_cut", args.fidelity)
    solver = solver_module(args.method)
    conditions, mechanisms = _conditions_and_mechanisms(args, study, solver)
    if conditions or mechanisms:
        print("note: a calibration fits the base model (dry, unconfined, intact, at the lab's loading rate) to "
              "the layer's Table 3 values; the conditions and mechanisms given apply to the runs made with it")
    calibrate_layer(study, args.layer, args.method, args.fidelity, args.out, args.seed)
    return 0


def _batch_args(args, study):
    """(layers, seeds) of a --layers / --seeds batch, or None for a single run with --layer."""
    from .report import parse_layers, parse_seeds
    if args.layers is None and args.seeds is None:
        if args.layer is None:
            raise RockcutError("give --layer L (one run) or --layers all|L,... (a batch)")
        return None
    if args.layer is not None and args.layers is not None:
        raise RockcutError("give --layer or --layers, not both")
    layers = parse_layers(args.layers, study) if args.layers is not None else [study.layer(args.layer).name]
    seeds = parse_seeds(args.seeds) if args.seeds is not None else [args.seed]
    return layers, seeds


def _run_cmd(args):
    from .runner import run_test
    study = _load_study(args)
    batch = _batch_args(args, study)
    if batch is not None:
        from .report_batches import run_and_summarize
        from .runner import check_run_args, solver_module
        if args.with_ or args.mechanism or args.elastic or args.resume:
            raise RockcutError("--layers/--seeds batches take no --with, --mechanism, --elastic or --resume (yet)")
        check_run_args(args.method, args.test, args.velocity, args.seed)
        solver_module(args.method)
        study.test_setup(args.test, args.fidelity)
        rows, stats = run_and_summarize(study, batch[0], [args.method], [args.test], args.fidelity, batch[1], args.out,
                                        args.scheduler, args.workers, args.velocity, label="run")
        return 1 if stats["failed"] else (_interrupted_status() if stats["interrupted"] else 0)
    conditions, mechanisms = _conditions_and_mechanisms(args, study)
    summary = run_test(study, args.layer, args.method, args.test, args.fidelity, args.out, args.velocity, args.seed,
                       args.elastic, args.resume, conditions=conditions, mechanisms=mechanisms,
                       overwrite=args.overwrite)
    return _interrupted_status() if summary["interrupted"] else 0


def _lab_cmd(args):
    from .runner import run_lab
    study = _load_study(args)
    conditions, mechanisms = _conditions_and_mechanisms(args, study)
    run_lab(study, args.layer, args.method, args.test, args.fidelity, args.out, args.seed,
            conditions=conditions, mechanisms=mechanisms, overwrite=args.overwrite)
    return 0


def _mechanisms_cmd(args):
    from .conditions import mechanism_table
    from .provenance import provenance
    from .runner import METHODS, check_thread_setting, solver_module, write_json
    check_thread_setting()
    solvers = {}
    for method in METHODS:
        try:
            solvers[method] = solver_module(method)
        except RockcutError:
            solvers[method] = None
    rows = mechanism_table(solvers)
    print(f"{'mechanism':<12} {'parameter theta':<22} {'default':>8} {'unit':<10} {'range':<12} "
          f"{'reads':<50} methods")
    for r in rows:
        rng = "-" if r["range"] is None else f"[{r['range'][0]:g}, {r['range'][1]:g}]"
        default = "-" if r["default"] is None else f"{r['default']:g}"
        print(f"{r['mechanism']:<12} {r['parameter']:<22} {default:>8} {r['unit'] or '-':<10} {rng:<12} "
              f"{', '.join(r['reads']):<50} {', '.join(r['methods']) or 'none'}")
        print(f"{'':<12} {r['meaning']}")
    print("Every mechanism is off unless named with --mechanism NAME[=THETA]; a condition given with --with "
          "is recorded either way.")
    if args.json:
        write_json(args.json, {"mechanisms": rows, "provenance": provenance(None, None, None)}, "--json")
        print(f"wrote {args.json}")
    return 0


def _compare_cmd(args):
    from .reconcile import reconcile_layer
    from .runner import check_run_args, solver_module
    study = _load_study(args)
    batch = _batch_args(args, study)
    methods = tuple(dict.fromkeys(args.methods.split(",")))
    tests = tuple(dict.fromkeys(args.tests.split(",")))
    for m in methods:
        for t in tests:
            check_run_args(m, t, None, args.seed)
        solver_module(m)
    if batch is not None:
        from .report_batches import run_and_summarize
        study.test_setup("linear_cut", args.fidelity)
        rows, stats = run_and_summarize(study, batch[0], list(methods), list(tests), args.fidelity, batch[1], args.out,
                                        args.scheduler, args.workers, label="compare")
        return 1 if stats["failed"] else (_interrupted_status() if stats["interrupted"] else 0)
    study.layer(args.layer)
    report = reconcile_layer(study, args.layer, methods, tests, args.fidelity, args.out, args.seed,
                             overwrite=args.overwrite)
    return _interrupted_status() if report.get("interrupted") else 0


def _diagnose_cmd(args):
    from .case import parse_model
    from .diagnose import diagnose
    model = parse_model(args.model)
    _check_model_methods(model, [args.method])
    diagnose(args.study, args.measured, args.method, args.fidelity, args.out, scheduler=args.scheduler,
             workers=args.workers, alpha=args.alpha, seed=args.seed, repeats=args.repeats, overwrite=args.overwrite,
             model=model)
    return 0

def _report_cmd(args):
    from .report import build_report, parse_layers, parse_methods, parse_seeds
    from .runner import solver_module
    study = _load_study(args)
    layers = parse_layers(args.layers, study)
    methods = parse_methods(args.methods)
    seeds = parse_seeds(args.seeds)
    study.test_setup("linear_cut", args.fidelity)
    for m in methods:
        solver_module(m)
    report = build_report(study.folder, layers, args.fidelity, methods, args.out, seeds, args.scheduler, args.workers,
                          render=not args.no_render, model=dict(study.model_overrides))
    return 0 if not report["batch"].get("interrupted") else _interrupted_status()


def _workers(text):
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"invalid worker count {text!r}: expected an integer in [1, 256]") from None
    if not 1 <= value <= 256:
        raise argparse.ArgumentTypeError(f"invalid worker count {value}: expected an integer in [1, 256]")
    return value


def _seed(text):
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"invalid seed {text!r}: expected an integer in [0, 2^31)") from None
    if not 0 <= value < 2 ** 31:
        raise argparse.ArgumentTypeError(f"invalid seed {value}: expected an integer in [0, 2^31)")
    return value


def _velocity(text):
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"invalid velocity {text!r}: expected a speed in (0, 100] m/s") from None
    if not 0.0 < value <= 100.0:
        raise argparse.ArgumentTypeError(f"invalid velocity {value}: expected a speed in (0, 100] m/s")
    return value


def _versions():
    from importlib import metadata
    parts = []
    for dist in ("rockcut", "numba", "numpy", "scikit-fem"):
        try:
            parts.append(f"{dist} {metadata.version(dist)}")
        except metadata.PackageNotFoundError:
            parts.append(f"{dist} (not installed)")
    return ", ".join(parts)


def build_parser():
    p = _Parser(prog="rockcut", description=(
        "How hard is a rock to cut with a conical pick, and how fast will a roadheader cut it? "
        "rockcut reduces a study's lab data and runs the indentation and linear cutting tests with two "
        "independent models (bonded-particle DEM, continuum-damage FEM)."))
    p.add_argument("--version", action="version", version=_versions())
    sub = p.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    sub.required = True

    s = sub.add_parser("study", help="the study's lab data per layer: strength, measured F-bar-max with its 95 %% CI, "
                                     "empirical estimates, cuttability class",
                       description="Per layer: UCS, BTS, UCS/BTS, measured F-bar-max with its 95 %% CI, the empirical "
                                   "peak-force estimates, the cuttability class by the Table 6 rule and the strict rule, "
                                   "and the (c, phi) consistency check.")
    s.add_argument("study", metavar="STUDY", help="study folder, e.g. cases/chuanyandong")
    s.add_argument("--json", metavar="FILE", help="also write the table as JSON (a list of objects, one a layer)")
    s.set_defaults(func=_study_cmd)

    i = sub.add_parser("init", help="write a study folder template (one layer) to start from",
                       description="Write a study folder template: a commented layers.toml with one layer, "
                                   "setups.toml, an example measured CSV and an example lab_tests.csv, which "
                                   "rockcut study accepts as it is.")
    i.add_argument("dir", metavar="DIR", help="a new (or empty) folder")
    i.set_defaults(func=_init_cmd)

    def batch_args(q):
        q.add_argument("--scheduler", metavar="ADDRESS", help="an existing Dask scheduler (default: a local cluster, "
                                                              "one worker per core)")
        q.add_argument("--workers", type=_workers, metavar="N", help="workers of the local cluster (default: one per core)")

    def model_args(q):
        q.add_argument("--model", action="append", default=[], metavar="KEY=VALUE",
                       help="replace one of setups.toml's [model] switches for this command, e.g. "
                            "dem_bonds=flat_joint (repeatable; the study's files are not changed; see docs/inputs.md)")

    def solver_args(q, method=True, batch=False):
        q.add_argument("study", metavar="STUDY", help="study folder, e.g. cases/chuanyandong")
        model_args(q)
        q.add_argument("--layer", required=not batch, metavar="L", help="layer name, e.g. b")
        if batch:
            q.add_argument("--layers", metavar="all|L,...", help="a batch over these layers (through Dask, with one "
                                                                 "summary table; instead of --layer)")
            q.add_argument("--seeds", metavar="0-4", help="a batch over these seeds (a range 0-4 or a list 0,2,5): "
                                                          "mean and 95 %% CI over them")
            batch_args(q)
        if method:
            q.add_argument("--method", required=True, choices=("dem", "fem"),
                           help="dem: bonded particles; fem: damage + erosion")
        q.add_argument("--fidelity", default="smoke", choices=("smoke", "coarse", "paper"),
                       help="resolution level (default smoke: under a minute)")
        q.add_argument("--out", required=True, metavar="DIR", help="output folder")
        q.add_argument("--seed", type=_seed, default=0, help="random seed (packing, default 0)")
        q.add_argument("--overwrite", action="store_true",
                       help="replace a run of other inputs held in DIR (refused otherwise)")

    def condition_args(q):
        q.add_argument("--with", dest="with_", action="append", default=[], metavar="COLUMN=VALUE",
                       help="a test condition, e.g. confining_stress_mpa=5 or water_state=saturated (repeatable; "
                            "recorded, and read by the mechanism that models it)")
        q.add_argument("--mechanism", action="append", default=[], metavar="NAME[=THETA]",
                       help="switch on a mechanism, with its parameter (repeatable; see rockcut mechanisms)")

    c = sub.add_parser("calibrate", help="fit a solver's micro-parameters to a layer's UCS, BTS and E",
                       description="Fit the chosen solver's parameters to the layer's measured UCS, BTS and E "
                                   "with virtual UCS and Brazilian tests; writes DIR/calibration.json.")
    solver_args(c)
    condition_args(c)
    c.set_defaults(func=_calibrate_cmd)

    r = sub.add_parser("run", help="run a calibrated indentation or linear cutting test",
                       description="Run the indentation or linear cutting test with the chosen solver (calibrating "
                                   "first if no calibration is cached); writes DIR/result.json, DIR/history.csv and "
                                   "VTK files. Ctrl-C leaves a usable partial result; --resume continues it. With "
                                   "--layers or --seeds: a batch through Dask, runs cached by input hash, each run's "
                                   "files under DIR/<layer>/, and one summary table.")
    solver_args(r, batch=True)
    r.add_argument("--test", required=True, choices=("indentation", "linear_cut"))
    r.add_argument("--velocity", type=_velocity, default=None, metavar="M_S",
                   help="pick speed in m/s (default: the study's set-up)")
    r.add_argument("--elastic", action="store_true", help="nothing breaks (verification)")
    r.add_argument("--resume", action="store_true", help="continue from DIR/checkpoint.npz")
    condition_args(r)
    r.set_defaults(func=_run_cmd)

    lab = sub.add_parser("lab", help="a virtual lab test (UCS, Brazilian, triaxial) on the calibrated material",
                         description="Run a virtual uniaxial, Brazilian or triaxial test with the chosen solver on "
                                     "the layer's calibrated material (calibrating first if none is cached), under "
                                     "the conditions and mechanisms given; writes DIR/lab.json.")
    solver_args(lab)
    lab.add_argument("--test", required=True, choices=("ucs", "bts", "triaxial"),
                     help="triaxial takes its confining stress from --with confining_stress_mpa=VALUE")
    condition_args(lab)
    lab.set_defaults(func=_lab_cmd)

    mech = sub.add_parser("mechanisms", help="list the mechanisms: parameter, default, unit, range, conditions "
                                             "read, methods that support them",
                          description="List every mechanism (the physics that makes a test condition matter): its "
                                      "one parameter with default, unit and range, the condition columns it reads, "
                                      "and the methods that model it.")
    mech.add_argument("--json", metavar="FILE", help="also write the table as JSON")
    mech.set_defaults(func=_mechanisms_cmd)

    k = sub.add_parser("compare", help="both methods, both tests, against the lab and each other",
                       description="Run the indentation and linear cutting tests with both methods on one layer and "
                                   "report each against the measured data (Table 3, Table 4, the paper's simulated cut, "
                                   "the field rate) and against the other method; writes DIR/reconcile.json.")
    solver_args(k, method=False, batch=True)
    k.add_argument("--methods", default="dem,fem", help="comma-separated methods (default dem,fem)")
    k.add_argument("--tests", default="indentation,linear_cut", help="comma-separated tests (default both)")
    k.set_defaults(func=_compare_cmd)

    dg = sub.add_parser("diagnose", help="from measured data to the cause of the misfit, the extended model and "
                                         "its out-of-sample gain",
                        description="Predict every measured row with the calibrated base model, screen every "
                                    "candidate column of the measured file for the residual's cause, extend the "
                                    "model with the mechanism that reads it, fit its parameter and measure the "
                                    "gain out of sample; writes DIR/diagnosis.json and DIR/diagnosis.html "
                                    "(docs/diagnosis.md).")
    dg.add_argument("study", metavar="STUDY", help="study folder, e.g. cases/chuanyandong")
    model_args(dg)
    dg.add_argument("measured", metavar="MEASURED.csv", help="measured rows (the layout of indentation.csv); "
                                                             "unknown columns are kept as candidate covariates")
    dg.add_argument("--method", required=True, choices=("dem", "fem"))
    dg.add_argument("--fidelity", default="smoke", choices=("smoke", "coarse", "paper"))
    dg.add_argument("--out", required=True, metavar="DIR", help="output folder")
    dg.add_argument("--scheduler", metavar="ADDRESS", help="an existing Dask scheduler (default: a local cluster)")
    dg.add_argument("--workers", type=int, default=None, metavar="N", help="local cluster workers (default: cores)")
    dg.add_argument("--alpha", type=float, default=0.05, help="significance level of the screen (default 0.05)")
    dg.add_argument("--seed", type=_seed, default=0, help="first seed of the runs and of the permutations")
    dg.add_argument("--overwrite", action="store_true", help="replace another analysis held in DIR")
    dg.add_argument("--repeats", type=int, default=None, metavar="K",
                    help="seeds per baseline run (default 3 for dem, 1 for fem)")
    dg.set_defaults(func=_diagnose_cmd)

    rep = sub.add_parser("report", help="the study report: one self-contained HTML page and report.json",
                         description="Run (through Dask, cached by input hash; an interrupted report resumes) both "
                                     "tests with each method on each layer, and write DIR/report.html (self-contained: "
                                     "figures and 3D renders embedded) and DIR/report.json (every number on the page), "
                                     "with each run's VTK snapshots as a ParaView time series under DIR/vtk/.")
    rep.add_argument("study", metavar="STUDY", help="study folder, e.g. cases/chuanyandong")
    model_args(rep)
    rep.add_argument("--layers", metavar="all|L,...", help="layers (default: the study's default layer)")
    rep.add_argument("--fidelity", default="coarse", choices=("smoke", "coarse", "paper"),
                     help="resolution level (default coarse)")
    rep.add_argument("--methods", default="dem,fem", help="comma-separated methods (default dem,fem)")
    rep.add_argument("--seeds", metavar="0-4", help="seeds (default 0): numbers are the mean, uncertainty the 95 %% CI "
                                                    "over them")
    rep.add_argument("--out", default="report", metavar="DIR", help="output folder (default ./report)")
    rep.add_argument("--no-render", action="store_true", help="leave out the 3D renders")
    batch_args(rep)
    rep.set_defaults(func=_report_cmd)
    return p


_SIGNAL = {"received": None}


def _interrupt_on_signals():
    """Make SIGTERM (and a SIGINT that a background shell set to 'ignore') stop a run the way Ctrl-C does,
    so the solver writes its checkpoint and a partial result instead of dying mid-step. The exit status is
    then 128 + the signal's number (130 for SIGINT, 143 for SIGTERM), as a shell reports it."""
    def handler(signum, frame):
        _SIGNAL["received"] = signum
        raise KeyboardInterrupt
    try:
        signal.signal(signal.SIGTERM, handler)
        signal.signal(signal.SIGINT, handler)
    except ValueError:
        pass                  # not the main thread (e.g. called from a test harness)


def _interrupted_status():
    """A run that a signal stopped (the solver saved its partial result) exits as the signal asks."""
    signum = _SIGNAL["received"] or signal.SIGINT
    print(f"rockcut: interrupted by {signal.Signals(signum).name}: the partial result is written", file=sys.stderr)
    return 128 + int(signum)


def main(argv=None):
    parser = build_parser()
    args = parser.parse_args(argv)
    _interrupt_on_signals()
    try:
        return args.func(args)
    except RockcutError as exc:
        print(f"rockcut: error: {exc}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        return _interrupted_status()
    except BrokenPipeError:
        return 0              # output piped into head and cut short: not an error of ours
    except OSError as exc:
        print(f"rockcut: error: {exc}", file=sys.stderr)
        return 1


if __name__ == "__main__":
    sys.exit(main())
