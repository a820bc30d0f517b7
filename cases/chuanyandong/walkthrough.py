"""Walkthrough: how hard is layer b of the Chuanyandong phosphate mine to cut with a conical pick?

Reads top to bottom: load the study, calibrate and run both tests with each method (one batch through Dask,
cached by input hash), reconcile each run with the lab and the paper, classify by Table 6, plot.

    python cases/chuanyandong/walkthrough.py [--layers b|all|b,a] [--fidelity smoke|coarse|paper]
                                             [--methods fem,dem] [--seed N] [--out DIR]
                                             [--scheduler ADDRESS] [--workers N]

`smoke` proves the pipeline in minutes; physics needs `coarse` (the default) or `paper`. The whole report,
with renders and the reconciliation's causes, is `rockcut report cases/chuanyandong`.
"""
import argparse
import math
import sys
from pathlib import Path

from compare import figures, units
from compare.batch import Job, cache_dir, run_batch
from compare.case import load_study
from compare.classify import classify
from compare.batch import connect
from compare.errors import RockcutError
from compare.report import parse_layers, parse_methods
from compare.stats import describe

HERE = Path(__file__).resolve().parent


class OneLineParser(argparse.ArgumentParser):
    def error(self, message):                      # a bad argument is one line, not usage plus a line
        self.exit(2, f"walkthrough: error: {message}\n")


def main(argv=None):
    p = OneLineParser(description=__doc__.splitlines()[0])
    p.add_argument("--layers", default=None)
    p.add_argument("--fidelity", default="coarse", choices=("smoke", "coarse", "paper"))
    p.add_argument("--methods", default="fem,dem")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--out", default="runs/walkthrough")
    p.add_argument("--scheduler", default=None)
    p.add_argument("--workers", type=int, default=None)
    args = p.parse_args(argv)
    if args.seed < 0:
        p.error(f"--seed {args.seed}: expected an integer >= 0")

    # 1. Load: the study's layers (Table 3), its indentation specimens (Table 4) and the tests' set-ups.
    #    Every argument is checked here, before any work starts.
    study = load_study(HERE)
    layers = parse_layers(args.layers, study)
    methods = parse_methods(args.methods)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    print(f"{study.name}: layers {', '.join(layers)} at {args.fidelity} fidelity with {', '.join(methods)}")

    # 2. Calibrate and run: one job per layer, method and test. The batch calibrates each method to the
    #    layer's UCS, BTS and E first, then runs the tests on the calibrated material; results are cached.
    jobs = [Job.make("run", HERE, layer, m, test, args.fidelity, seed=args.seed)
            for layer in layers for m in methods for test in ("indentation", "linear_cut")]
    client = None if args.scheduler else connect(None, args.workers)
    try:
        entries, stats = run_batch(jobs, scheduler=args.scheduler, client=client, label="walkthrough")
    finally:
        if client is not None:                      # the local cluster this script started
            cluster = client.cluster
            client.close()
            cluster.close()
    runs = {(e["job"].layer, e["job"].method, e["job"].test): e for e in entries}
    for e in entries:
        if e["error"]:
            print(f"  failed: {e['job'].label}: {e['error']}")

    # 3. Reconcile: each method against the lab (UCS, BTS, E; indentation F-max with its 95 % CI), the paper's
    #    simulated cut of b and the field rate; then the class by Table 6's rule (UCS and indentation F-max).
    rh = study.setups["roadheader"]
    found = {}
    for layer in layers:
        lay = study.layer(layer)
        lab = describe([s.fmax_kn for s in study.specimens_of(layer)])
        print(f"\nlayer {layer}: UCS {lay.ucs_mpa} MPa, BTS {lay.bts_mpa} MPa, E {lay.e_gpa} GPa; lab F-max "
              f"{lab.mean:.2f} kN (95 % CI {lab.ci95[0]:.2f}-{lab.ci95[1]:.2f}), published class {lay.published_class}")
        found[layer] = {"lab_fmax_kn": lab.mean, "lab_ci95_kn": lab.ci95, "methods": {}}
        for m in methods:
            ind = runs[(layer, m, "indentation")]["result"]
            cut = runs[(layer, m, "linear_cut")]["result"]
            if ind is None or cut is None:
                continue
            cal = ind["calibration"]
            print(f"  {m}: calibrated UCS {cal['ucs_mpa']:.2f} / BTS {cal['bts_mpa']:.2f} MPa / E {cal['e_gpa']:.2f} GPa")
            inside = lab.ci95[0] <= ind["fmax_kn"] <= lab.ci95[1]
            print(f"    indentation F-max {ind['fmax_kn']:.2f} kN ({ind['fmax_kn'] / lab.mean - 1:+.0%} against the lab, "
                  f"{'inside' if inside else 'outside'} its 95 % CI){'' if ind['chipped'] else ' - no chip separated'}")
            se = units.specific_energy_kwh_m3(cut["fmean_kn"] * units.KN, cut["travel_mm"] * units.MM,
                                              cut["volume_cm3"] * units.CM3)           # Eq. 5, recomputed here
            icr = units.icr_m3_h(se, rh["energy_transfer_ratio"], rh["cutting_power_kw"])   # Eq. 6
            print(f"    linear cut: F-bar-max {cut['fmax_kn']:.2f} kN, mean Fc {cut['fmean_kn']:.2f} kN, V "
                  f"{cut['volume_cm3']:.3f} cm3 over {cut['travel_mm']:.0f} mm, SE {se:.2f} kWh/m3, ICR {icr:.1f} m3/h")
            if lay.paper_simulation:
                ref = lay.paper_simulation
                print(f"    the paper's PFC3D cut: F-bar-max {ref['fmax_kn']} kN, mean Fc {ref['fmean_kn']} kN, "
                      f"V {ref['volume_cm3']} cm3 over {ref['travel_mm']:g} mm, SE {ref['se_kwh_m3']} kWh/m3; "
                      f"field {lay.field_rate['cutting_rate_m3_h']} m3/h")
            cls = classify(cal["ucs_mpa"], ind["fmax_kn"], se if math.isfinite(se) else None)
            print(f"    class by Table 6's rule: {cls['class']} (strict, with SE: {cls['class_strict']}; "
                  f"published: {lay.published_class})")
            found[layer]["methods"][m] = {"calibration": cal, "fmax_kn": ind["fmax_kn"], "fmean_kn": cut["fmean_kn"],
                                          "volume_cm3": cut["volume_cm3"], "travel_mm": cut["travel_mm"],
                                          "se_kwh_m3": se, "se_run_kwh_m3": cut["se_kwh_m3"], "icr_m3_h": icr,
                                          "class": cls["class"]}

        # 4. Plot: the indentation curves with the lab's F-max, and the cut's three force components.
        hist = {m: figures.read_history((cache_dir() / runs[(layer, m, t)]["key"] / "history.csv").read_text())
                for m in methods for t in ("indentation",) if runs[(layer, m, t)]["result"] is not None}
        (out / f"{layer}_indentation.png").write_bytes(
            figures.indentation(hist, [s.fmax_kn for s in study.specimens_of(layer)], lab.mean, lab.ci95))
        hist = {m: figures.read_history((cache_dir() / runs[(layer, m, t)]["key"] / "history.csv").read_text())
                for m in methods for t in ("linear_cut",) if runs[(layer, m, t)]["result"] is not None}
        (out / f"{layer}_cut_forces.png").write_bytes(figures.cut_forces(hist))
        print(f"  plots: {out}/{layer}_indentation.png, {out}/{layer}_cut_forces.png")
    return found


if __name__ == "__main__":
    try:
        main()
    except RockcutError as exc:
        sys.exit(f"walkthrough: error: {exc}")
