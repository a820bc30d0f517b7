"""3D renders of a run's last VTK snapshot (pyvista, off-screen): damage / cracks, and fragments.

Rendering runs in a child process with a time limit, so that a missing OpenGL library, a crash in VTK
or a hung context cannot stop the report: the report then shows the reason in place of the picture.

femcut (`femcut_*.vtu`, tetrahedra):
- damage: the live rock's outline, and its cracked elements coloured by crack type: 1 tensile
  (damage_tensile >= 0.9), 2 shear (damage_shear >= 0.9), 3 both;
- fragments: the removed elements where they were, coloured by erosion_cause: 1 tensile damage,
  2 shear damage (crushed), 3 strain limit / inversion, 4 detached fragment (femcut's codes).
demcut (`particles_*.vtu`, `cracks_*.vtu`, points):
- cracks: broken bonds at their contact points, coloured by type: 1 tensile, 2 shear;
- fragments: particles not in the block (the largest bonded component), coloured by fragment_id.
"""
from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

RENDER_TIMEOUT_S = 180
CRACK_DAMAGE = 0.9          # femcut's crack_damage: the threshold of its crack counts
SIZE = (560, 420)


def render_run(method, entries, out_dir, stem, timeout=RENDER_TIMEOUT_S):
    """Render the last snapshot of `entries` ([(travel_mm, part, path)]) into out_dir/stem_{damage,fragments}.png.

    Returns {"damage": path or None, "fragments": path or None, "travel_mm": float or None, "error": str or None}.
    """
    out = {"damage": None, "fragments": None, "travel_mm": None, "error": None}
    if not entries:
        out["error"] = "no VTK snapshots for this run"
        return out
    last = max(t for t, _, _ in entries)
    files = {part: str(path) for t, part, path in entries if t == last}
    out["travel_mm"] = last
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    spec = {"method": method, "files": files, "damage": str(out_dir / f"{stem}_damage.png"),
            "fragments": str(out_dir / f"{stem}_fragments.png"), "travel_mm": last}
    try:
        proc = subprocess.run([sys.executable, "-m", "compare.report_render", json.dumps(spec)],
                              capture_output=True, text=True, timeout=timeout)
    except subprocess.TimeoutExpired:
        out["error"] = f"off-screen rendering did not finish within {timeout} s"
        return out
    if proc.returncode != 0:
        tail = [ln for ln in (proc.stderr or "").strip().splitlines() if ln.strip()]
        out["error"] = "off-screen rendering failed: " + (tail[-1] if tail else f"exit status {proc.returncode}")
        return out
    for k in ("damage", "fragments"):
        if Path(spec[k]).is_file():
            out[k] = spec[k]
    if out["damage"] is None and out["fragments"] is None:
        out["error"] = "off-screen rendering wrote no picture"
    return out


def _plotter(pv):
    p = pv.Plotter(off_screen=True, window_size=SIZE)
    p.set_background("white")
    return p


def _finish(p, path, title):
    p.add_text(title, font_size=9, color="black")
    p.view_vector((0.8, -1.2, 1.0), viewup=(0.0, 0.0, 1.0))     # from above, in front of and beside the cut
    p.reset_camera()
    p.camera.zoom(1.3)
    p.screenshot(path)
    p.close()


def _fem(pv, np, spec):
    grid = pv.read(spec["files"]["rock"])
    eroded = np.asarray(grid.cell_data["eroded"])
    dt = np.asarray(grid.cell_data["damage_tensile"])
    dc = np.asarray(grid.cell_data["damage_shear"])
    kind = ((dt >= CRACK_DAMAGE).astype(np.int8) + 2 * (dc >= CRACK_DAMAGE).astype(np.int8))
    grid.cell_data["crack_type"] = kind
    live = grid.extract_cells(np.nonzero(eroded == 0)[0])
    cracked = grid.extract_cells(np.nonzero((eroded == 0) & (kind > 0))[0])
    gone = grid.extract_cells(np.nonzero(eroded != 0)[0])
    t = spec["travel_mm"]
    p = _plotter(pv)
    p.add_mesh(live.outline(), color="grey")
    p.add_mesh(live.extract_surface(), color="lightgrey", opacity=0.15)
    if cracked.n_cells:
        p.add_mesh(cracked, scalars="crack_type", clim=(0.5, 3.5), cmap=["tab:blue", "tab:red", "tab:purple"],
                   n_colors=3, annotations={1: "tensile", 2: "shear", 3: "both"},
                   scalar_bar_args={"title": "crack_type", "color": "black", "n_labels": 0, "position_x": 0.2, "position_y": 0.12, "width": 0.6, "label_font_size": 11})
    _finish(p, spec["damage"], f"femcut: cracked elements at {t:.2f} mm ({cracked.n_cells} of {live.n_cells} live)")
    p = _plotter(pv)
    p.add_mesh(live.outline(), color="grey")
    if gone.n_cells:
        p.add_mesh(gone, scalars="erosion_cause", clim=(0.5, 4.5), n_colors=4,
                   cmap=["tab:blue", "tab:orange", "tab:green", "tab:red"],
                   annotations={1: "tensile", 2: "crushed", 3: "strain/inversion", 4: "fragment"},
                   scalar_bar_args={"title": "erosion_cause", "color": "black", "n_labels": 0, "position_x": 0.2, "position_y": 0.12, "width": 0.6, "label_font_size": 11})
    _finish(p, spec["fragments"], f"femcut: removed elements at {t:.2f} mm ({gone.n_cells})")


def _dem(pv, np, spec):
    t = spec["travel_mm"]
    parts = pv.read(spec["files"]["particles"]) if "particles" in spec["files"] else None
    p = _plotter(pv)
    if parts is not None:
        p.add_mesh(parts.outline(), color="grey")
    n_cracks = 0
    if "cracks" in spec["files"]:
        cracks = pv.read(spec["files"]["cracks"])
        n_cracks = cracks.n_points
        p.add_mesh(cracks, scalars="type", clim=(0.5, 2.5), n_colors=2, cmap=["tab:blue", "tab:orange"],
                   annotations={1: "tensile", 2: "shear"}, render_points_as_spheres=True, point_size=5,
                   scalar_bar_args={"title": "crack type", "color": "black", "n_labels": 0, "position_x": 0.2, "position_y": 0.12, "width": 0.6, "label_font_size": 11})
    _finish(p, spec["damage"], f"demcut: broken bonds at {t:.2f} mm ({n_cracks})")
    if parts is None:
        return
    frag = np.asarray(parts.point_data["fragment_id"])
    block = int(np.bincount(frag - frag.min()).argmax() + frag.min()) if frag.size else 0
    loose = np.nonzero(frag != block)[0]
    p = _plotter(pv)
    p.add_mesh(parts.outline(), color="grey")
    if loose.size:
        sub = parts.extract_points(loose, adjacent_cells=False)
        p.add_mesh(sub, scalars="fragment_id", cmap="tab20", render_points_as_spheres=True, point_size=7,
                   show_scalar_bar=False)
    _finish(p, spec["fragments"], f"demcut: particles off the block at {t:.2f} mm ({loose.size})")


def _main(argv):
    spec = json.loads(argv[0])
    import numpy as np
    import pyvista as pv
    import vtk
    vtk.vtkObject.GlobalWarningDisplayOff()
    pv.OFF_SCREEN = True
    (_fem if spec["method"] == "fem" else _dem)(pv, np, spec)
    return 0


if __name__ == "__main__":
    sys.exit(_main(sys.argv[1:]))
