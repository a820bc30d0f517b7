"""What a run leaves on disk: VTU snapshots (meshio) and the history CSV."""
from __future__ import annotations

import csv
from pathlib import Path

import meshio
import numpy as np

HISTORY_COLUMNS = ("displacement_mm", "fc_kn", "fn_kn", "fs_kn", "volume_cm3", "cracks_tensile", "cracks_shear")


def write_vtu(path: Path, sim) -> None:
    """Every element with its state; filter on `eroded` == 0 to see the live rock."""
    d = sim.disc
    cells = [("tetra", d.conn)]
    eroded = (sim.alive != 1).astype(np.int8)
    meshio.Mesh(
        points=d.points, cells=cells, point_data={"displacement": sim.u.copy()},
        cell_data={"damage_tensile": [sim.dmt.copy()], "damage_shear": [sim.dmc.copy()], "eroded": [eroded],
                   "erosion_cause": [sim.cause.astype(np.int8)], "fragment_id": [sim.fragment_id.copy()]},
    ).write(str(path))


def write_history_csv(path: Path, result) -> None:
    with open(path, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(HISTORY_COLUMNS)
        for row in zip(result.displacement * 1e3, result.force_cutting / 1e3, result.force_normal / 1e3,
                       result.force_side / 1e3, result.cut_volume * 1e6, result.cracks_tensile,
                       result.cracks_shear):
            w.writerow([f"{row[0]:.6g}", f"{row[1]:.6g}", f"{row[2]:.6g}", f"{row[3]:.6g}", f"{row[4]:.6g}",
                        int(row[5]), int(row[6])])
