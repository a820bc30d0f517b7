"""femcut's indentation F-max against the rock's fracture toughness, and a leave-one-layer-out test of one
shared toughness factor k = K_Ic / BTS fitted to Table 4.

The study gives no K_Ic: compare estimates it as 0.145 BTS (Whittaker et al. 1992), so femcut's fracture
energy, and with it its F-max, follows the tensile strength in every layer (issue 10's named cause). Here:
1. each layer at coarse, calibrated anew, with K_Ic = k BTS for k = 0.145 and 0.0725: F_0 and the local
   exponent p = ln(F(0.145) / F(0.0725)) / ln 2;
2. for each layer held out, the k that fits the other four layers' Table 4 means best (least squares in ln F
   with F = F_0 (k / 0.145)^p, one p per layer: ln(k / 0.145) = sum p (ln lab - ln F_0) / sum p^2);
3. the held-out layer run at that k: its error against its own Table 4 mean, and whether it is inside the CI.
Runs are kept under /tmp/rockcut-fem-toughness/ and not repeated (compare's finished-run rule), so the script
resumes where it stopped. Writes benchmarks/results/fem_toughness_lolo_<held-out layers>.json.

    NUMBA_NUM_THREADS=1 .venv/bin/python benchmarks/fem_toughness_lolo.py [measure LAYERS | predict LAYERS |
                                                                           predict-shared LAYERS]
                                                                          [--study DIR] [--seeds N]

`measure L1,L2` runs step 1 for those layers only; `predict L1,L2` runs steps 1-3 with only those layers held
out (step 1 for all five, from the kept runs where they exist). Two of them on two cores split the work.
`--study DIR` runs another study (for example the reference case with a slower pick); its runs are kept apart
(under /tmp/rockcut-fem-toughness/<DIR's name>/). `--seeds N` runs each held-out layer over seeds 0..N-1 and
judges their mean (the fit itself always uses seed 0).
`predict-shared` fits one K_Ic for every layer instead of one factor k (the toughness does not follow BTS):
ln K = sum p (ln lab - ln F_0 + p ln K_0) / sum p^2 over the other four, K_0 = 0.145 BTS of each. A layer
whose run made no chip by the depth limit has no power law and is in none of the sums (the fits then rest on
fewer layers, and the script says which).
"""
import argparse
import dataclasses
import json
import math
from pathlib import Path

from compare.case import load_study, without_model
from compare.fidelity import indentation_against_table4
from compare.inputs import TOUGHNESS_PER_BTS

HERE = Path(__file__).resolve().parent
OUT = Path("/tmp/rockcut-fem-toughness")


def with_factor(study, layer, k):
    lay = study.layer(layer)
    props = {**lay.properties, "fracture_toughness_mpa_m05": k * lay.bts_mpa}
    return dataclasses.replace(study, layers={**study.layers, layer: dataclasses.replace(lay, properties=props)})


def fmax(study, layer, k, out, seeds=(0,)):
    check = indentation_against_table4(with_factor(study, layer, k), "fem", "coarse", out / layer / f"k{k:.5f}",
                                       layers=[layer], seeds=seeds, log=lambda *a: None)[layer]
    runs = " / ".join(f"{f:.3f}" for f in check["runs_kn"]) if len(seeds) > 1 else ""
    print(f"{layer}: k {k:.4f} (K_Ic {k * study.layer(layer).bts_mpa:.3f} MPa m^0.5): F-max {check['sim_kn']:.3f} kN "
          f"{'(seeds ' + runs + ') ' if runs else ''}"
          f"(lab {check['lab_kn']:.2f}, CI {check['lab_ci95_kn'][0]:.2f}-{check['lab_ci95_kn'][1]:.2f})", flush=True)
    return check


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("mode", nargs="?", default="predict", choices=["measure", "predict", "predict-shared"])
    parser.add_argument("layers", nargs="?", default=None)
    parser.add_argument("--study", type=Path, default=HERE.parent / "cases" / "chuanyandong")
    parser.add_argument("--seeds", type=int, default=1)
    args = parser.parse_args()
    reference = args.study.resolve() == (HERE.parent / "cases" / "chuanyandong").resolve()
    out = OUT if reference else OUT / args.study.resolve().name
    study = load_study(args.study)
    # every run here sets its layer's own K_Ic, so the study's shared one (the value this script fits) plays no
    # part; it is taken out so that the runs' inputs, and the kept runs, do not depend on it
    study = without_model(study, "fem_toughness_mpa_m05")
    mode = args.mode
    chosen = args.layers.split(",") if args.layers else list(study.layers)
    layers = chosen if mode == "measure" else list(study.layers)
    k0 = TOUGHNESS_PER_BTS
    rows = {}
    for layer in layers:
        full, half = fmax(study, layer, k0, out), fmax(study, layer, k0 / 2, out)
        # a run that made no chip by the depth limit gives the curve's maximum, not a chipping force: its layer
        # has no power law in K_Ic, and it is left out of the fits (and said so)
        both = all(full["chipped"]) and all(half["chipped"])
        rows[layer] = {"lab_kn": full["lab_kn"], "lab_ci95_kn": full["lab_ci95_kn"], "f0_kn": full["sim_kn"],
                       "f_half_kn": half["sim_kn"], "chipped": [all(full["chipped"]), all(half["chipped"])],
                       "p": math.log(full["sim_kn"] / half["sim_kn"]) / math.log(2.0) if both else None}
        if not both:
            print(f"{layer}: a run made no chip, so {layer} has no F-max power law in K_Ic and is left out of the fits")
    if mode == "measure":
        return
    fitted = [layer for layer in layers if rows[layer]["p"] is not None]
    for held in chosen:
        others = [layer for layer in fitted if layer != held]
        den = sum(rows[o]["p"] ** 2 for o in others)
        if mode == "predict-shared":
            k0_of = {o: k0 * study.layer(o).bts_mpa for o in layers}      # each layer's K_Ic at the estimate
            num = sum(rows[o]["p"] * (math.log(rows[o]["lab_kn"]) - math.log(rows[o]["f0_kn"])
                                      + rows[o]["p"] * math.log(k0_of[o])) for o in others)
            k_fit = math.exp(num / den) / study.layer(held).bts_mpa
        else:
            num = sum(rows[o]["p"] * (math.log(rows[o]["lab_kn"]) - math.log(rows[o]["f0_kn"])) for o in others)
            k_fit = k0 * math.exp(num / den)
        check = fmax(study, held, k_fit, out, seeds=tuple(range(args.seeds)))
        rows[held]["lolo"] = {"k_fit": k_fit, "fitted_on": others, "f_pred_kn": check["sim_kn"], "rel": check["rel"],
                              "inside": check["inside"], "runs_kn": check["runs_kn"],
                              "chipped": check["chipped"]}
    print("layer | F-max at k 0.145 / 0.0725 kN | p | k fitted on the others | predicted F-max | Table 4 | error")
    for layer in chosen:
        r = rows[layer]
        lo = r["lolo"]
        p_text = f"{r['p']:.2f}" if r["p"] is not None else "none (no chip)"
        print(f"{layer} | {r['f0_kn']:.3f} / {r['f_half_kn']:.3f} | {p_text} | {lo['k_fit']:.4f} "
              f"(K_Ic {lo['k_fit'] * study.layer(layer).bts_mpa:.3f}) | "
              f"{lo['f_pred_kn']:.3f} | {r['lab_kn']:.2f} ({r['lab_ci95_kn'][0]:.2f}-{r['lab_ci95_kn'][1]:.2f}) | "
              f"{lo['rel']:+.0%} {'inside' if lo['inside'] else 'OUTSIDE'}")
    (HERE / "results").mkdir(exist_ok=True)
    if mode == "predict-shared":
        # the value a study would use: the same fit over every layer
        k0_of = {o: k0 * study.layer(o).bts_mpa for o in layers}
        num = sum(rows[o]["p"] * (math.log(rows[o]["lab_kn"]) - math.log(rows[o]["f0_kn"])
                                  + rows[o]["p"] * math.log(k0_of[o])) for o in fitted)
        k_all = math.exp(num / sum(rows[o]["p"] ** 2 for o in fitted))
        rows["fitted_on_every_layer_kic"] = k_all
        print(f"K_Ic fitted on every layer with a power law ({', '.join(fitted)}): {k_all:.3f} MPa m^0.5")
    name = ("shared_" if mode == "predict-shared" else "") + ("" if reference else f"{args.study.resolve().name}_")
    name += f"seeds{args.seeds}_" if args.seeds > 1 else ""
    (HERE / "results" / f"fem_toughness_lolo_{name}{'_'.join(chosen)}.json").write_text(json.dumps(rows, indent=1))


if __name__ == "__main__":
    main()
