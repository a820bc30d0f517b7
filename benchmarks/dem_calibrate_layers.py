"""Calibrate demcut to the five Chuanyandong layers (Table 3) at a fidelity; writes
benchmarks/results/dem_calibration_<fidelity>.json and prints a table.

    NUMBA_NUM_THREADS=1 .venv/bin/python benchmarks/dem_calibrate_layers.py [coarse] [layers...]
"""
import json
import sys
import time
from dataclasses import asdict
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent))
import demcut                                    # noqa: E402
from demcut import calibrate, table5_material   # noqa: E402

# Table 3: rho g/cm3, UCS MPa, E GPa, nu, BTS MPa, c MPa, phi deg
TABLE3 = {"bU": (2.75, 45.37, 7.50, 0.21, 4.63, 7.25, 54.57), "b": (2.75, 21.35, 3.10, 0.22, 4.13, 4.70, 42.52),
          "bD": (2.74, 28.95, 3.60, 0.23, 4.74, 5.86, 45.94), "a": (2.74, 72.61, 8.50, 0.28, 11.21, 14.26, 47.10),
          "aD": (2.76, 144.68, 76.24, 0.13, 8.08, 16.28, 63.4)}
RESOLUTION = {"smoke": 2e-3, "coarse": 1e-3, "paper": 0.5e-3}


def main():
    fid = sys.argv[1] if len(sys.argv) > 1 else "coarse"
    layers = sys.argv[2:] or list(TABLE3)
    out_path = HERE / "results" / f"dem_calibration_{fid}.json"
    out_path.parent.mkdir(exist_ok=True)
    out = json.loads(out_path.read_text()) if out_path.exists() else {}
    for L in layers:
        rho, ucs, E, nu, bts, c, phi = TABLE3[L]
        t = time.time()
        cal = calibrate(density=rho * 1e3, young=E * 1e9, poisson=nu, ucs=ucs * 1e6, bts=bts * 1e6,
                        cohesion=c * 1e6, friction_angle_deg=phi, resolution=RESOLUTION[fid], fidelity=fid,
                        start=table5_material(rho * 1e3) if L == "b" else None)
        a = cal.achieved
        # re-read before writing: several layers may be calibrated by parallel processes
        out = json.loads(out_path.read_text()) if out_path.exists() else {}
        out[L] = {"material": asdict(cal.material), "achieved": a, "targets": cal.targets,
                  "iterations": cal.iterations, "notes": cal.notes, "wall_s": cal.wall_s,
                  "demcut_version": demcut.__version__}
        tmp = out_path.with_suffix(".tmp"); tmp.write_text(json.dumps(out, indent=1)); tmp.replace(out_path)
        print(f"{L}: UCS {a['ucs']/1e6:.2f}/{ucs} BTS {a['bts']/1e6:.2f}/{bts} E {a['young']/1e9:.2f}/{E} "
              f"ratio {a['ucs']/a['bts']:.2f}/{ucs/bts:.2f} iters {len(cal.iterations)} {time.time()-t:.0f}s "
              f"{cal.notes}", flush=True)


if __name__ == "__main__":
    main()
