"""UCS/BTS reachable with flat-joint bonds (demcut/mechanisms/flat_joint.py) against the slit fraction and the
interaction range gamma, beside the parallel bond at the same strengths. UCS and BTS are homogeneous of degree 1
in the bond strengths, so the ratio does not depend on the strength level; the start is Table 5 (layer b) with
c_b / sigma_b = q.

    NUMBA_NUM_THREADS=1 .venv/bin/python benchmarks/dem_flat_joint.py [fidelity] [law,gamma,slit,q[,mu[,cov[,mu_r]]] ...]

law: pb (parallel bond, beta 1) or fj (flat joint); mu: the grains' friction (Table 5's 0.2 when not given); cov:
the bonds' strength scatter, the relative standard deviation of each bond's strengths (0 when not given); mu_r:
the grain contacts' rolling resistance (0 when not given). Default: pb and fj at slit 0, 0.3, 0.6 with gamma 1.2, q 2.
Prints one line per combination and writes benchmarks/results/dem_flat_joint_<fidelity>.json.
"""
import json
import sys
import time
from dataclasses import replace
from pathlib import Path

from demcut import table5_material
from demcut.virtual_tests import ucs_test, brazilian_test

HERE = Path(__file__).resolve().parent
RES = {"smoke": 2e-3, "coarse": 1e-3}
LAWS = {"pb": "parallel_bond", "fj": "flat_joint"}


def main():
    fid = sys.argv[1] if len(sys.argv) > 1 else "coarse"
    combos = [a.split(",") for a in sys.argv[2:]] or \
        [["pb", "1.2", "0", "2"], ["fj", "1.2", "0", "2"], ["fj", "1.2", "0.3", "2"], ["fj", "1.2", "0.6", "2"]]
    out_path = HERE / "results" / f"dem_flat_joint_{fid}.json"
    out_path.parent.mkdir(exist_ok=True)
    out = json.loads(out_path.read_text()) if out_path.exists() else {}
    base = table5_material(2750.0)
    for combo in combos:
        law, g, slit, q = combo[0], float(combo[1]), float(combo[2]), float(combo[3])
        mu = float(combo[4]) if len(combo) > 4 else base.friction
        cov = float(combo[5]) if len(combo) > 5 else 0.0
        mu_r = float(combo[6]) if len(combo) > 6 else 0.0
        t = time.time()
        m = replace(base, bond_range=g, bond_law=LAWS[law], slit_fraction=slit, bond_tensile_strength=7e6,
                    bond_cohesion=7e6 * q, friction=mu, strength_scatter=cov, rolling_resistance=mu_r)
        u = ucs_test(m, RES[fid], fid, ucs_guess=40e6, young_guess=4e9)
        b = brazilian_test(m, RES[fid], fid, bts_guess=5e6, young_guess=4e9)
        key = f"{law}_g{g}_s{slit}_q{q}_mu{mu}" + (f"_cov{cov}" if cov else "") + (f"_mur{mu_r}" if mu_r else "")
        out[key] = {"law": LAWS[law], "gamma": g, "slit_fraction": slit, "q": q, "friction": mu,
                    "strength_scatter": cov, "rolling_resistance": mu_r, "ucs": u.strength,
                    "bts": b.strength, "young": u.young, "ratio": u.strength / b.strength,
                    "ucs_cracks": [u.cracks_tensile, u.cracks_shear], "bts_cracks": [b.cracks_tensile, b.cracks_shear],
                    "wall_s": time.time() - t}
        out_path.write_text(json.dumps(out, indent=1))
        print(f"{LAWS[law]} gamma {g} slit {slit} q {q} mu {mu} cov {cov} mu_r {mu_r}: UCS {u.strength/1e6:.1f} MPa, BTS {b.strength/1e6:.2f} MPa, "
              f"E {u.young/1e9:.2f} GPa, UCS/BTS {u.strength/b.strength:.2f}; UCS cracks t/s {u.cracks_tensile}/"
              f"{u.cracks_shear}; {time.time()-t:.0f} s", flush=True)


if __name__ == "__main__":
    main()
