"""A run's VTK snapshots as one ParaView time series: a `.pvd` collection with the pick's travel as time.

The solvers write their snapshots under names that carry the travel (femcut) or the snapshot's number
(demcut); the solvers are not changed for this, the travel is read back from the names:
- femcut: `femcut_NN_TT.TTmm.vtu` (TT.TT = travel in mm when written), `femcut_NN_final.vtu` at the end;
- demcut: `particles_<kind>_NN.vtu` and `cracks_<kind>_NN.vtu` (kind `cut` or `indent`), written at the first sample past
  travel x NN / N (N = the set-up's `vtk_snapshots`), so the travel given is that nominal one.
"""
from __future__ import annotations

import re
from pathlib import Path
from xml.sax.saxutils import quoteattr

_FEM = re.compile(r"^femcut_(\d+)_(?:(\d+(?:\.\d+)?)mm|final)\.vtu$")
_DEM = re.compile(r"^(particles|cracks)_([a-z_]+)_(\d+)\.vtu$")


def snapshots(folder, total_travel_mm=None, dem_snapshots=4):
    """[(travel_mm, part, path)] of the VTK snapshots in `folder`, in travel order.

    part is "rock" (femcut elements), "particles" or "cracks" (demcut). `total_travel_mm` (the run's
    travel or depth) places femcut's `final` snapshot and demcut's numbered ones; without it the
    snapshot's number stands for the travel.
    """
    out = []
    for path in sorted(Path(folder).glob("*.vtu")):
        m = _FEM.match(path.name)
        if m:
            if m.group(2) is not None:
                travel = float(m.group(2))
            else:
                travel = float(total_travel_mm) if total_travel_mm is not None else float(m.group(1))
            out.append((travel, "rock", path))
            continue
        m = _DEM.match(path.name)
        if m:
            k = int(m.group(3))
            travel = (float(total_travel_mm) * k / dem_snapshots if total_travel_mm is not None else float(k))
            out.append((travel, m.group(1), path))
    parts = {"rock": 0, "particles": 0, "cracks": 1}
    return sorted(out, key=lambda t: (t[0], parts[t[1]]))


def write_pvd(path, entries):
    """Write a ParaView collection: one DataSet per (travel_mm, part, file), `timestep` = travel in mm.

    Files are referenced relative to the .pvd's folder. Returns the path written, or None when there is
    nothing to collect.
    """
    path = Path(path)
    if not entries:
        return None
    parts = {"rock": 0, "particles": 0, "cracks": 1}
    lines = ['<?xml version="1.0"?>',
             '<!-- rockcut: timestep = pick travel in mm (indentation: depth below first contact) -->',
             '<VTKFile type="Collection" version="0.1" byte_order="LittleEndian">', "  <Collection>"]
    for travel, part, file in entries:
        rel = Path(file).resolve().relative_to(path.parent.resolve()) if Path(file).is_absolute() else Path(file)
        lines.append(f'    <DataSet timestep="{travel:.6g}" group="{part}" part="{parts[part]}" '
                     f'file={quoteattr(rel.as_posix())}/>')
    lines += ["  </Collection>", "</VTKFile>", ""]
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text("\n".join(lines))
    return path


def read_pvd(path):
    """[(travel_mm, part, file)] of a .pvd written by write_pvd (for tests and the renders)."""
    text = Path(path).read_text()
    rows = re.findall(r'<DataSet timestep="([^"]+)" group="([^"]+)" part="\d+" file="([^"]+)"', text)
    return [(float(t), g, Path(path).parent / f) for t, g, f in rows]
