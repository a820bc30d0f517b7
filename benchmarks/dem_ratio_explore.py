"""UCS/BTS reachable by the bonded-sphere model against interaction range gamma and moment
contribution beta (c_b / sigma_b = q held high so the cohesion does not limit the UCS).
UCS and BTS are homogeneous of degree 1 in the bond strengths, so the ratio does not depend on the
strength level; E is kept near 3 GPa (layer b).

    NUMBA_NUM_THREADS=1 .venv/bin/python benchmarks/dem_ratio_explore.py [fidelity] [gamma,beta,q ...]
"""
import json
import sys
import time
from dataclasses import replace
from pathlib import Path

HERE = Path(__file__).resolve().parent
from demcut import table5_material
from demcut.virtual_tests import ucs_test, brazilian_test

RES = {"smoke": 2e-3, "coarse": 1e-3}


def main():
    fid = sys.argv[1] if len(sys.argv) > 1 else "coarse"
    combos = [tuple(float(x) for x in a.split(",")) for a in sys.argv[2:]] or \
        [(1.2, 1.0, 12), (1.2, 0.4, 12), (1.5, 1.0, 12), (1.5, 0.4, 12), (1.8, 1.0, 12), (1.8, 0.4, 12)]
    out_path = HERE / "results" / f"dem_ratio_explore_{fid}.json"
    out_path.parent.mkdir(exist_ok=True)
    out = json.loads(out_path.read_text()) if out_path.exists() else {}
    base = table5_material(2750.0)
    for g, beta, q in combos:
        t = time.time()
        m = replace(base, bond_range=g, moment_contribution=beta, bond_tensile_strength=7e6,
                    bond_cohesion=7e6 * q)
        u = ucs_test(m, RES[fid], fid, ucs_guess=40e6, young_guess=4e9)
        b = brazilian_test(m, RES[fid], fid, bts_guess=5e6, young_guess=4e9)
        key = f"g{g}_b{beta}_q{q}"
        out[key] = {"gamma": g, "beta": beta, "q": q, "ucs": u.strength, "bts": b.strength, "young": u.young,
                    "ratio": u.strength / b.strength, "ucs_cracks": [u.cracks_tensile, u.cracks_shear],
                    "wall_s": time.time() - t}
        out_path.write_text(json.dumps(out, indent=1))
        print(f"gamma {g} beta {beta} q {q}: UCS {u.strength/1e6:.1f} BTS {b.strength/1e6:.2f} "
              f"E {u.young/1e9:.2f} ratio {u.strength/b.strength:.2f} cracks t/s {u.cracks_tensile}/"
              f"{u.cracks_shear} {time.time()-t:.0f}s", flush=True)


if __name__ == "__main__":
    main()
