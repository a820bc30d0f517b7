"""femcut's indentation F-max with seeded strength heterogeneity (setups.toml [model] fem_strength_cov) against
Table 4: for each coefficient of variation, each layer is calibrated at coarse fidelity with it (per seed: the
seed draws the specimens' element strengths too) and indented once per seed.

    NUMBA_NUM_THREADS=1 .venv/bin/python benchmarks/fem_heterogeneity.py COVS [layers, default all] [seeds, default 0-2]
                                                                        [--wear RADII]

COVS is a comma list, e.g. 0,0.2 (0: uniform rock, the default model). The F-max of a uniform mesh also moves
with round-off-sized input changes (about 10 %, femcut/README.md); the seeds of a heterogeneous rock give that
spread a physical meaning and a confidence interval.
With `--wear 0.5,1,2` each layer is indented with the wear mechanism at those tip radii (mm) instead: issue 9's
check that the F-max grows with the tip radius, on the mean over seeds.
Runs are kept under /tmp/rockcut-fem-heterogeneity/ and not repeated (compare's finished-run rule), so the script
resumes where it stopped. Writes benchmarks/results/fem_heterogeneity_<covs>_<layers>_seeds<seeds>.json.
"""
import dataclasses
import json
import sys
import time
from pathlib import Path

from compare.case import load_study
from compare.fidelity import format_table4, indentation_against_table4
from compare.report import parse_seeds
from compare.runner import run_test
from compare.stats import describe

HERE = Path(__file__).resolve().parent
OUT = Path("/tmp/rockcut-fem-heterogeneity")


def with_cov(study, cov):
    model = {**study.setups.get("model", {}), "fem_strength_cov": cov}
    return dataclasses.replace(study, setups={**study.setups, "model": model})


def worn(study, cov, layer, radii, seeds):
    """Rows of the worn-tip F-max over seeds, one per tip radius."""
    rows = []
    for radius in radii:
        fmax = [run_test(study, layer, "fem", "indentation", "coarse",
                         OUT / f"cov{cov}" / "wear" / layer / f"r{radius}" / f"s{seed}", seed=seed, log=lambda *a: None,
                         conditions={"tip_radius_mm": radius}, mechanisms={"wear": None})["fmax_kn"] for seed in seeds]
        d = describe(fmax)
        rows.append({"cov": cov, "layer": layer, "tip_radius_mm": radius, "runs_kn": fmax, "sim_kn": d.mean,
                     "sim_ci95_kn": list(d.ci95)})
        print(f"{layer}, strength CoV {cov}, tip radius {radius} mm: F-max {d.mean:.3f} kN (runs "
              + ", ".join(f"{f:.3f}" for f in fmax) + ")", flush=True)
    return rows


def main():
    args = [a for a in sys.argv[1:] if not a.startswith("--")]
    radii = None
    if "--wear" in sys.argv:
        radii = [float(r) for r in sys.argv[sys.argv.index("--wear") + 1].split(",")]
        args = [a for a in args if a != sys.argv[sys.argv.index("--wear") + 1]]
    study0 = load_study(HERE.parent / "cases" / "chuanyandong")
    covs = [float(c) for c in args[0].split(",")]
    layers = args[1].split(",") if len(args) > 1 else list(study0.layers)
    seeds = parse_seeds(args[2] if len(args) > 2 else "0-2")
    out = {"covs": covs, "layers": layers, "seeds": seeds, "tip_radii_mm": radii, "rows": []}
    name = (f"fem_heterogeneity_{'_'.join(str(c) for c in covs)}_{'_'.join(layers)}_seeds"
            f"{'-'.join(str(s) for s in seeds)}{'_wear' if radii else ''}.json")
    for cov in covs:
        study = with_cov(study0, cov)
        for layer in layers:
            if radii:
                out["rows"] += worn(study, cov, layer, radii, seeds)
                (HERE / "results").mkdir(exist_ok=True)
                (HERE / "results" / name).write_text(json.dumps(out, indent=1))
                continue
            t0 = time.perf_counter()
            check = indentation_against_table4(study, "fem", "coarse", OUT / f"cov{cov}", layers=[layer], seeds=seeds,
                                               log=lambda *a: None)
            out["rows"].append({"cov": cov, "layer": layer, **check[layer], "wall_s": time.perf_counter() - t0})
            runs = ", ".join(f"{f:.3f}" for f in check[layer]["runs_kn"])
            print(format_table4(check, f"fem, strength CoV {cov}") + f"  (runs {runs} kN)", flush=True)
            (HERE / "results").mkdir(exist_ok=True)
            (HERE / "results" / name).write_text(json.dumps(out, indent=1))


if __name__ == "__main__":
    main()
