"""What Table 4 allows a model whose chips break in tension: the chipping number F-max / (BTS d^2) per layer.

Reads top to bottom: load the study; each layer's measured chipping number with its 95 % CI; the values of one
number that fit the most layers' CIs at once; then two one-parameter baselines, each fitted on four layers and
predicting the fifth, that a solver's F-max has to beat to say more than they do; last, whether the lab's
F-max grows with BTS at all, as tensile scaling has it (docs/table4.md).

    python cases/chuanyandong/chipping.py [STUDY]
"""
import sys
from pathlib import Path

from compare.case import load_study
from compare.chipping import lab_chipping, leave_one_out, tensile_scaling, uniform_windows
from compare.errors import RockcutError

study_folder = Path(sys.argv[1]) if len(sys.argv) > 1 else Path(__file__).resolve().parent
try:
    study = load_study(study_folder)
except RockcutError as exc:
    sys.exit(f"chipping.py: error: {exc}")
edge = study.setups["indentation"]["edge_distance_mm"]

print(f"{study.name}: indentation F-max / (BTS d^2), d = {edge:g} mm")
lab = lab_chipping(study, edge)
for name, (n, ci) in lab.items():
    band = f"{ci[0]:.2f}-{ci[1]:.2f}" if ci else "no CI"
    print(f"  {name:<4} N = {n:.2f}  (95 % CI {band})")

print("one number for the most layers:")
for names, (lo, hi) in uniform_windows(lab):
    print(f"  N {lo:.2f}-{hi:.2f}: {', '.join(names)}")

print("leave one layer out (fitted on the others), F-max kN:")
print(f"  {'layer':<6}{'measured':>9}{'N const':>9}{'error':>8}{'F const':>9}{'error':>8}")
for name, p in leave_one_out(study, edge).items():
    m = p["measured_kn"]
    print(f"  {name:<6}{m:9.2f}{p['constant_n_kn']:9.2f}{p['constant_n_kn'] / m - 1:+8.0%}"
          f"{p['constant_f_kn']:9.2f}{p['constant_f_kn'] / m - 1:+8.0%}")

print("F-max = a BTS^b, least squares in logs (tensile scaling is b = 1):")
for on in ("layers", "specimens"):
    t = tensile_scaling(study, on)
    if t:
        print(f"  over the {t['n']} {on}: b = {t['exponent']:.2f} (95 % CI {t['ci95'][0]:.2f} to {t['ci95'][1]:.2f}), "
              f"p(b = 1) = {t['p_exponent_1']:.2g}")
