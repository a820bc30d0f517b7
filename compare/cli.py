"""The `rockcut` command line.

    rockcut study STUDY [--json FILE]
    rockcut calibrate STUDY --layer L --method {dem,fem} --fidelity {smoke,coarse,paper} --out DIR
    rockcut compare STUDY --layer L --fidelity F --out DIR [--methods dem,fem]
    rockcut run STUDY --layer L --method {dem,fem} --test {indentation,linear_cut} --fidelity F --out DIR
                [--velocity M_S] [--seed N] [--elastic] [--resume]

Errors reach the user as one line and a non-zero exit status, never a traceback.
"""
from __future__ import annotations

import argparse
import json
import signal
import sys

from .errors import RockcutError


class _Parser(argparse.ArgumentParser):
    def error(self, message):
        self.exit(2, f"{self.prog}: error: {message} (see {self.prog} --help)\n")


def _study_cmd(args):
    from .case import load_study
    from .runner import write_json
    from .study import format_table, paper_arithmetic, study_report
    study = load_study(args.study)
    rows = study_report(study)
    print(f"{study.name}: {len(rows)} layers, {len(study.specimens)} indentation specimens")
    print(format_table(rows, paper_arithmetic(study)))
    if args.json:
        write_json(args.json, rows)
        print(f"wrote {args.json}")
    return 0


def _calibrate_cmd(args):
    from .case import load_study
    from .runner import calibrate_layer, solver_module
    study = load_study(args.study)
    study.layer(args.layer)
    study.test_setup("linear_cut", args.fidelity)
    solver_module(args.method)
    calibrate_layer(study, args.layer, args.method, args.fidelity, args.out, args.seed)
    return 0


def _run_cmd(args):
    from .case import load_study
    from .runner import run_test
    study = load_study(args.study)
    run_test(study, args.layer, args.method, args.test, args.fidelity, args.out, args.velocity, args.seed,
             args.elastic, args.resume)
    return 0


def _compare_cmd(args):
    from .case import load_study
    from .reconcile import reconcile_layer
    from .runner import check_run_args, solver_module
    study = load_study(args.study)
    study.layer(args.layer)
    methods = tuple(dict.fromkeys(args.methods.split(",")))
    tests = tuple(dict.fromkeys(args.tests.split(",")))
    for m in methods:
        for t in tests:
            check_run_args(m, t, None, args.seed)
        solver_module(m)
    reconcile_layer(study, args.layer, methods, tests, args.fidelity, args.out, args.seed)
    return 0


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


def build_parser():
    p = _Parser(prog="rockcut", description=(
        "How hard is a rock to cut with a conical pick, and how fast will a roadheader cut it? "
        "rockcut reduces a study's lab data and runs the indentation and linear cutting tests with two "
        "independent models (bonded-particle DEM, continuum-damage FEM)."))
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

    def solver_args(q, method=True):
        q.add_argument("study", metavar="STUDY", help="study folder, e.g. cases/chuanyandong")
        q.add_argument("--layer", required=True, metavar="L", help="layer name, e.g. b")
        if method:
            q.add_argument("--method", required=True, choices=("dem", "fem"),
                           help="dem: bonded particles; fem: damage + erosion")
        q.add_argument("--fidelity", default="smoke", choices=("smoke", "coarse", "paper"),
                       help="resolution level (default smoke: under a minute)")
        q.add_argument("--out", required=True, metavar="DIR", help="output folder")
        q.add_argument("--seed", type=_seed, default=0, help="random seed (packing, default 0)")

    c = sub.add_parser("calibrate", help="fit a solver's micro-parameters to a layer's UCS, BTS and E",
                       description="Fit the chosen solver's parameters to the layer's measured UCS, BTS and E "
                                   "with virtual UCS and Brazilian tests; writes DIR/calibration.json.")
    solver_args(c)
    c.set_defaults(func=_calibrate_cmd)

    r = sub.add_parser("run", help="run a calibrated indentation or linear cutting test",
                       description="Run the indentation or linear cutting test with the chosen solver (calibrating "
                                   "first if no calibration is cached); writes DIR/result.json, DIR/history.csv and "
                                   "VTK files. Ctrl-C leaves a usable partial result; --resume continues it.")
    solver_args(r)
    r.add_argument("--test", required=True, choices=("indentation", "linear_cut"))
    r.add_argument("--velocity", type=_velocity, default=None, metavar="M_S",
                   help="pick speed in m/s (default: the study's set-up)")
    r.add_argument("--elastic", action="store_true", help="nothing breaks (verification)")
    r.add_argument("--resume", action="store_true", help="continue from DIR/checkpoint.npz")
    r.set_defaults(func=_run_cmd)

    k = sub.add_parser("compare", help="both methods, both tests, against the lab and each other",
                       description="Run the indentation and linear cutting tests with both methods on one layer and "
                                   "report each against the measured data (Table 3, Table 4, the paper's simulated cut, "
                                   "the field rate) and against the other method; writes DIR/reconcile.json.")
    solver_args(k, method=False)
    k.add_argument("--methods", default="dem,fem", help="comma-separated methods (default dem,fem)")
    k.add_argument("--tests", default="indentation,linear_cut", help="comma-separated tests (default both)")
    k.set_defaults(func=_compare_cmd)
    return p


def _interrupt_on_signals():
    """Make SIGTERM (and a SIGINT that a background shell set to 'ignore') stop a run the way Ctrl-C does,
    so the solver writes its checkpoint and a partial result instead of dying mid-step."""
    def handler(signum, frame):
        raise KeyboardInterrupt
    try:
        signal.signal(signal.SIGTERM, handler)
        signal.signal(signal.SIGINT, handler)
    except ValueError:
        pass                  # not the main thread (e.g. called from a test harness)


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
        print("rockcut: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:
        return 0              # output piped into head and cut short: not an error of ours
    except OSError as exc:
        print(f"rockcut: error: {exc}", file=sys.stderr)
        return 1


if __name__ == "__main__":
    sys.exit(main())
