"""VTK snapshots (meshio): particles as vertices with radius, velocity, fragment id and broken-bond
count; cracks as points with their type (1 tensile, 2 shear) and step."""
from pathlib import Path

import numpy as np


def write_snapshot(out_dir, tag, sim, frag_label):
    import meshio
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    n = sim.n
    b, ctype, cpos, cstep = sim.cracks()
    nbroken = np.zeros(n, np.int64)
    np.add.at(nbroken, sim.ii[b], 1)
    np.add.at(nbroken, sim.jj[b], 1)
    cells = [("vertex", np.arange(n).reshape(-1, 1))]
    meshio.write(out / f"particles_{tag}.vtu", meshio.Mesh(
        sim.pos, cells, point_data={"radius": sim.rad, "velocity": sim.vel,
                                    "fragment_id": frag_label.astype(np.int64),
                                    "broken_bonds": nbroken}))
    if len(b):
        meshio.write(out / f"cracks_{tag}.vtu", meshio.Mesh(
            cpos, [("vertex", np.arange(len(b)).reshape(-1, 1))],
            point_data={"type": ctype.astype(np.int64), "step": cstep.astype(np.int64)}))


def write_history_csv(path, res):
    cols = ["displacement_mm", "fc_kn", "fn_kn", "fs_kn", "volume_cm3", "cracks_tensile", "cracks_shear"]
    data = np.column_stack([res.displacement * 1e3, res.force_cutting / 1e3, res.force_normal / 1e3,
                            res.force_side / 1e3, res.cut_volume * 1e6, res.cracks_tensile,
                            res.cracks_shear])
    np.savetxt(path, data, delimiter=",", header=",".join(cols), comments="",
               fmt=["%.6g"] * 5 + ["%d", "%d"])
