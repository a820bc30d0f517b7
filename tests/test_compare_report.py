"""rockcut report: its pieces (.pvd, uncertainty, causes, renders) and a whole report on the stand-in solver."""
import base64
import json
import math
import re
import sys
import xml.etree.ElementTree as ET

import numpy as np
import pytest

import fake_solver
from compare import batch, runner
from compare.errors import RockcutError


@pytest.fixture
def fake(monkeypatch, tmp_path):
    monkeypatch.setitem(sys.modules, "fake_solver", fake_solver)
    monkeypatch.setitem(runner.METHODS, "dem", "fake_solver")
    monkeypatch.setitem(runner.METHODS, "fem", "fake_solver")
    monkeypatch.setenv("ROCKCUT_CACHE", str(tmp_path / "cache"))
    fake_solver.INTERRUPT_AT["step"] = None
    return fake_solver


@pytest.fixture
def client():
    from distributed import Client
    c = Client(processes=False, n_workers=1, threads_per_worker=1, dashboard_address=":0")
    yield c
    c.close()


def test_layers_seeds_and_methods_are_parsed_and_checked(study):
    from compare.report import parse_layers, parse_methods, parse_seeds
    assert parse_layers(None, study) == ["b"]
    assert parse_layers("all", study) == ["bU", "b", "bD", "a", "aD"]
    assert parse_layers("a, b,a", study) == ["a", "b"]
    assert parse_seeds("0-4") == [0, 1, 2, 3, 4] and parse_seeds("3,1") == [1, 3] and parse_seeds(None) == [0]
    assert parse_methods("fem") == ["fem"]
    for bad in ("4-1", "x", "-1", ""):
        with pytest.raises(RockcutError, match="--seeds"):
            parse_seeds(bad)
    with pytest.raises(RockcutError):
        parse_layers("zz", study)
    with pytest.raises(RockcutError, match="--methods"):
        parse_methods("fem,xyz")


def test_pvd_collects_the_snapshots_with_the_travel_as_time(tmp_path):
    from compare.report_vtk import read_pvd, snapshots, write_pvd
    for name in ("femcut_00_01.51mm.vtu", "femcut_01_03.04mm.vtu", "femcut_02_final.vtu", "other.vtu"):
        (tmp_path / name).write_text("<VTKFile/>")
    entries = snapshots(tmp_path, total_travel_mm=6.0)
    assert [(t, p) for t, p, _ in entries] == [(1.51, "rock"), (3.04, "rock"), (6.0, "rock")]
    pvd = write_pvd(tmp_path / "run.pvd", entries)
    root = ET.parse(pvd).getroot()
    assert root.get("type") == "Collection"
    assert [float(d.get("timestep")) for d in root.iter("DataSet")] == [1.51, 3.04, 6.0]
    assert [t for t, _, _ in read_pvd(pvd)] == [1.51, 3.04, 6.0]
    import pyvista
    assert list(pyvista.get_reader(str(pvd)).time_values) == [1.51, 3.04, 6.0]      # a time series to VTK's reader
    dem = tmp_path / "dem"
    dem.mkdir()
    for k in (1, 2):
        (dem / f"particles_cut_{k:02d}.vtu").write_text("x")
        (dem / f"cracks_cut_{k:02d}.vtu").write_text("x")
    got = snapshots(dem, total_travel_mm=20.0, dem_snapshots=4)
    assert [(t, p) for t, p, _ in got] == [(5.0, "particles"), (5.0, "cracks"), (10.0, "particles"), (10.0, "cracks")]
    assert write_pvd(tmp_path / "none.pvd", []) is None


def test_within_run_uncertainty_of_a_steady_cut():
    from compare.report_uncertainty import block_half_width, linear_cut
    d = np.linspace(0.0, 20.0, 2001)
    rng = np.random.default_rng(0)
    f = 0.8 + 0.1 * rng.standard_normal(d.size)
    assert 0.0 < block_half_width(d, f, 4.0) < 0.05
    hist = {"displacement_mm": d, "fc_kn": f, "fn_kn": f, "fs_kn": 0 * f, "volume_cm3": 0.021 * d,
            "cracks_tensile": 0 * d, "cracks_shear": 0 * d}
    res = {"fmean_kn": 0.8, "volume_cm3": 0.42, "se_kwh_m3": 10.6, "icr_m3_h": 15.1}
    u = linear_cut(res, hist, 4.0, 0.3)
    assert u["volume_cm3"] == pytest.approx(0.0, abs=1e-9)          # a straight line has no slope error
    assert u["se_kwh_m3"] == pytest.approx(10.6 * u["fmean_kn"] / 0.8)


def _layer_data(fem_volume, fem_chips, dem_fmax=1.5):
    cal = {"ucs_mpa": 21.0, "bts_mpa": 4.1, "e_gpa": 3.1, "targets": {"ucs_mpa": 21.35, "bts_mpa": 4.13, "e_gpa": 3.1}}
    lc = {"fmax_kn": 0.4, "fmean_kn": 0.28, "fnormal_mean_kn": 0.3, "fside_mean_kn": 0.01, "volume_cm3": fem_volume,
          "se_kwh_m3": 16.6, "icr_m3_h": 9.6, "travel_mm": 20.0}
    return {"lab": {"ucs_mpa": 21.35, "bts_mpa": 4.13, "e_gpa": 3.1},
            "measured": {"mean": 1.468, "ci95": [0.75, 2.19], "n": 5},
            "paper": {"fmax_kn": 1.5, "fmax_min_kn": 0.6, "fmax_max_kn": 2.2, "fmean_kn": 0.8, "fnormal_mean_kn": 0.8,
                      "fside_mean_kn": -0.03, "volume_cm3": 0.42, "se_kwh_m3": 10.0, "icr_m3_h": 16.0, "travel_mm": 20.0},
            "field": {"cutting_rate_m3_h": 17.5}, "tolerance": 0.10, "resolution_mm": 1.0, "tip_radius_mm": 0.5,
            "tip_angle_deg": 80.0, "depth_of_cut_mm": 2.0, "reference_travel_mm": 20.0, "fidelity": "coarse",
            "indentation_depth_mm": 8.0, "edge_distance_mm": 9.0, "joint_spacing_mm": 133.0, "joint_level": "Dense",
            "energy_transfer_ratio": 0.8, "cutting_power_kw": 200.0,
            "methods": {"fem": {"calibration": cal, "indentation": {"fmax_kn": 2.17, "chipped": True},
                                "linear_cut": lc, "linear_cut_unc": {}, "linear_cut_chips_cm3": fem_chips},
                        "dem": {"calibration": cal, "indentation": {"fmax_kn": dem_fmax, "chipped": True},
                                "linear_cut": dict(lc, volume_cm3=0.98, fmean_kn=0.094, se_kwh_m3=0.53, icr_m3_h=300.0),
                                "linear_cut_unc": {}, "linear_cut_chips_cm3": None}}}


def test_causes_are_built_from_the_numbers_and_only_where_they_hold():
    from compare.report_causes import groove_volume_cm3, reconcile_rows
    assert groove_volume_cm3(2.0, 80.0, 20.0) == pytest.approx(0.0671, abs=1e-4)
    rows = {(r["section"], r["quantity"]): r for r in reconcile_rows(_layer_data(0.094, 0.0))}
    vol = rows[("linear cut", "volume_cm3")]
    assert vol["methods"]["fem"]["beyond_scatter"]
    assert any("femcut erodes crushed elements, so its volume is only the groove's: 0.094 cm3 against 0.067" in c
               for c in vol["causes"]["fem"])
    assert any("14.6x the groove" in c for c in vol["causes"]["dem"])              # 0.98 / 0.067
    se = rows[("linear cut", "se_kwh_m3")]
    assert any("SE is" in c and "0.35x" in c for c in se["causes"]["fem"])         # 0.28/0.8 = 0.35, 0.094/0.42 = 0.22
    ind = rows[("indentation", "fmax_kn")]
    assert not ind["methods"]["fem"]["beyond_scatter"] and "fem" not in ind["causes"]   # 2.17 is inside 0.75-2.19
    assert not rows[("calibration", "ucs_mpa")]["methods"]["fem"]["beyond_scatter"]
    # chips beside the groove: the groove sentence does not apply any more
    rows = {(r["section"], r["quantity"]): r for r in reconcile_rows(_layer_data(0.5, 0.4, dem_fmax=3.0))}
    assert not any("only the groove's" in c for c in rows[("linear cut", "volume_cm3")]["causes"]["fem"])
    assert any("in chips" in c for c in rows[("linear cut", "volume_cm3")]["causes"]["fem"])
    ind = rows[("indentation", "fmax_kn")]
    assert ind["methods"]["dem"]["beyond_scatter"]
    assert any("unjointed" in c and "133 mm" in c for c in ind["causes"]["dem"])


def test_a_layer_that_chips_below_its_tensile_strength_is_named(study):
    """Table 4's layer a chipped at 2.0 BTS d^2 where the other four layers needed 3.4-5.9: a model holding the
    others' number (4.6 here, a's F-max 4.14 kN over a calibrated BTS of 11.0 MPa) is named as doing so."""
    from compare.chipping import chipping_number, lab_chipping
    from compare.report_causes import reconcile_rows
    numbers = {k: n for k, (n, _) in lab_chipping(study, 9.0).items()}
    assert numbers["a"] == pytest.approx(1.856 * 1e3 / (11.21 * 81.0), rel=1e-3)
    assert sorted(numbers, key=numbers.get) == ["a", "aD", "b", "bD", "bU"]
    ld = _layer_data(0.094, 0.0, dem_fmax=4.14)
    a_cal = {"ucs_mpa": 73.5, "bts_mpa": 11.0, "e_gpa": 8.2, "targets": {"ucs_mpa": 72.61, "bts_mpa": 11.21, "e_gpa": 8.5}}
    ld.update(layer="a", lab={"ucs_mpa": 72.61, "bts_mpa": 11.21, "e_gpa": 8.5},
              measured={"mean": 1.856, "ci95": [1.12, 2.59], "n": 5}, lab_chipping_numbers=numbers)
    ld["methods"]["dem"]["calibration"] = ld["methods"]["fem"]["calibration"] = a_cal
    ld["methods"]["fem"]["indentation"]["fmax_kn"] = 2.0
    rows = {(r["section"], r["quantity"]): r for r in reconcile_rows(ld)}
    ind, chip = rows[("indentation", "fmax_kn")], rows[("indentation", "chipping_number")]
    said = " ".join(ind["causes"]["dem"])
    assert "chipped at 2.0 x BTS d^2" in said and "(3.4-5.9)" in said and "4.6 x its own BTS d^2, inside" in said
    assert chip["methods"]["dem"]["value"] == pytest.approx(chipping_number(4.14, 11.0, 9.0))
    assert chip["methods"]["dem"]["beyond_scatter"] and not chip["methods"]["fem"]["beyond_scatter"]
    assert "fem" not in ind["causes"]           # inside the CI: no cause is asked for
    # a model far above every layer's number is named for that, not for the layer's oddity
    ld["methods"]["dem"]["indentation"]["fmax_kn"] = 8.0
    said = " ".join({(r["section"], r["quantity"]): r for r in reconcile_rows(ld)}[("indentation", "fmax_kn")]
                    ["causes"]["dem"])
    assert "chipped at 2.0" in said and ", inside" not in said
    # on a layer inside the others' range, the model's own number outside it is what is said
    ld.update(layer="b", lab={"ucs_mpa": 21.35, "bts_mpa": 4.13, "e_gpa": 3.1},
              measured={"mean": 1.468, "ci95": [0.75, 2.19], "n": 5})
    ld["methods"]["dem"]["calibration"] = {"ucs_mpa": 21.0, "bts_mpa": 4.1, "e_gpa": 3.1,
                                           "targets": {"ucs_mpa": 21.35, "bts_mpa": 4.13, "e_gpa": 3.1}}
    ld["methods"]["dem"]["indentation"]["fmax_kn"] = 0.5
    said = " ".join({(r["section"], r["quantity"]): r for r in reconcile_rows(ld)}[("indentation", "fmax_kn")]
                    ["causes"]["dem"])
    assert "1.5 x its own BTS d^2 (d the 9 mm edge distance), outside the 2.0-5.9" in said and "less force" in said
    # bU's specimens needed more per unit BTS than any other layer's
    ld.update(layer="bU", lab={"ucs_mpa": 45.37, "bts_mpa": 4.63, "e_gpa": 7.5},
              measured={"mean": 2.224, "ci95": [1.64, 2.81], "n": 5})
    ld["methods"]["dem"]["calibration"] = dict(ld["methods"]["dem"]["calibration"], bts_mpa=4.63)
    ld["methods"]["dem"]["indentation"]["fmax_kn"] = 1.0
    said = " ".join({(r["section"], r["quantity"]): r for r in reconcile_rows(ld)}[("indentation", "fmax_kn")]
                    ["causes"]["dem"])
    assert "chipped at 5.9 x BTS d^2" in said and "more than the study's other layers (2.0-4.8)" in said


def test_one_chipping_number_fits_four_layers_of_table_4_at_most(study):
    """The CIs of Table 4 over BTS d^2: bU 4.36-7.50, b 2.23-6.55, bD 2.08-7.54, a 1.23-2.86, aD 2.16-4.66. One
    number fits four of them in two ways, and no number fits all five."""
    from compare.chipping import lab_chipping, uniform_windows
    lab = lab_chipping(study, 9.0)
    assert lab["a"][1] == pytest.approx((1.23, 2.86), abs=0.005)
    windows = uniform_windows(lab)
    assert [(names, [round(x, 2) for x in w]) for names, w in windows] == [
        (["bU", "b", "bD", "aD"], [4.36, 4.66]), (["b", "bD", "a", "aD"], [2.23, 2.86])]
    # a layer measured once has no CI, and takes no part
    one = {"x": (3.0, None), "y": (2.0, (1.0, 2.5)), "z": (4.0, (3.0, 5.0))}
    assert uniform_windows(one) == [(["y"], (1.0, 2.5)), (["z"], (3.0, 5.0))]
    assert uniform_windows({}) == []


def test_render_never_raises_and_draws_a_femcut_snapshot(tmp_path):
    import meshio
    from compare.report_render import render_run
    out = render_run("fem", [], tmp_path, "x")
    assert out["error"] and out["damage"] is None
    pts = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1], [1, 1, 1]], float) * 1e-3
    cells = np.array([[0, 1, 2, 3], [1, 2, 3, 4]])
    path = tmp_path / "femcut_00_01.00mm.vtu"
    meshio.Mesh(pts, [("tetra", cells)], point_data={"displacement": np.zeros((5, 3))},
                cell_data={"damage_tensile": [np.array([0.95, 0.0])], "damage_shear": [np.array([0.0, 0.0])],
                           "eroded": [np.array([0, 1], np.int8)], "erosion_cause": [np.array([0, 2], np.int8)],
                           "fragment_id": [np.array([-1, -1])]}).write(str(path))
    out = render_run("fem", [(1.0, "rock", path)], tmp_path, "fem")
    assert out["error"] is None or isinstance(out["error"], str)
    if out["error"] is None:                                # rendering works on this machine: both pictures
        assert (tmp_path / "fem_damage.png").read_bytes()[:4] == b"\x89PNG"
        assert (tmp_path / "fem_fragments.png").is_file()


def test_a_whole_report_on_the_stand_in_solver(fake, client, tmp_path, monkeypatch, study):
    from compare.report import build_report
    original = fake.run_indentation

    def broken(material, pick, setup, **kw):
        if material.young < 3.2e9 and setup.seed == 1:       # one run of the batch fails
            raise RuntimeError("solver blew up")
        return original(material, pick, setup, **kw)
    monkeypatch.setattr(fake, "run_indentation", broken)
    from compare.batch import Job, run_batch
    run_batch([Job.make("run", study.folder, "b", "fem", "linear_cut", "smoke", velocity=v) for v in (0.5, 2.0)] +
              [Job.make("run", study.folder, "b", "fem", "indentation", "smoke", velocity=0.25)],
              client=client, progress=False)                 # velocity studies of b with fem, made beforehand
    out = tmp_path / "rep"
    report = build_report(study.folder, ["b", "a"], "smoke", ("dem", "fem"), out, seeds=(0, 1), client=client,
                          progress=False, render=True, log=lambda *a: None)
    page = (out / "report.html").read_text()
    data = json.loads((out / "report.json").read_text())
    assert "http://" not in page and "https://" not in page and "<script" not in page   # self-contained
    imgs = re.findall(r'src="data:image/png;base64,([^"]+)"', page)
    assert len(imgs) >= 8 and all(base64.b64decode(i)[:4] == b"\x89PNG" for i in imgs)
    # each plot is also a file, the same bytes as on the page
    files = {f.name: f.read_bytes() for f in (out / "figures").iterdir()}
    assert {"b_indentation.png", "b_cut_forces.png", "b_cut_volume.png", "b_velocity.png"} <= set(files)
    assert base64.b64encode(files["b_indentation.png"]).decode("ascii") in imgs
    assert [r["layer"] for r in data["table"]] == ["b", "a"]
    assert data["summary"] and "2 layers" in data["summary"]
    assert "can put at most 4 layers inside the lab's 95 % CIs, with N in 4.36-4.66 (bU, b, bD, aD) or 2.23-2.86" in \
        data["summary"] and data["chipping_windows"]["edge_distance_mm"] == 9.0
    failed = {f["run"] for f in data["failed"]}
    assert failed == {"dem indentation b smoke s1", "fem indentation b smoke s1"}
    assert "solver blew up" in page and "dem indentation b smoke s1" in page
    b = data["layers"]["b"]
    # the fake's calibration is 3 % high in UCS: within the 10 % tolerance, shown with its size
    assert b["methods"]["fem"]["calibration"]["ucs_mpa"] == pytest.approx(1.03 * 21.35)
    assert "+3.0%" in page
    # a layer's numbers are the mean over its seeds; the class uses the indentation F-max (Table 6)
    a = data["layers"]["a"]["methods"]["fem"]
    assert a["linear_cut"]["seeds"] == [0, 1]
    assert a["class"]["class"] is not None and a["class"]["levels"]["fmax_kn"] is not None
    assert sorted(p[0] for p in b["velocity"]["fem"]) == [0.5, 1.0, 2.0] and "dem" not in b["velocity"]
    assert "Velocity study" in page and "velocity" not in data["layers"]["a"] or not data["layers"]["a"]["velocity"]
    # the indentation's answer depends on the simulated speed: the report says so, with the cached runs' numbers
    assert sorted(p[0] for p in b["indentation_velocity"]["fem"]) == [0.25, 0.5]
    fem_warn = [w for w in b["methods"]["fem"]["warnings"] if "pick speed" in w or "simulated speed" in w]
    assert len(fem_warn) == 1 and "at 0.25 m/s (runs in the cache)" in fem_warn[0]
    assert any("one simulated pick speed (0.5 m/s)" in w for w in b["methods"]["dem"]["warnings"])
    assert "Indentation F-max against the simulated pick speed" in page
    # the stand-in writes no VTK: the report says so in place of the picture
    assert "no VTK snapshots" in page
    for row in b["reconciliation"]:
        for m, v in row["methods"].items():
            if v["beyond_scatter"]:
                assert row["causes"][m]
    # a second report takes every run from the cache (an interrupted one resumes the same way)
    again = build_report(study.folder, ["b", "a"], "smoke", ("dem", "fem"), tmp_path / "rep2", seeds=(0, 1),
                         client=client, progress=False, log=lambda *a: None)
    assert again["batch"]["cached"] == 14 and again["batch"]["runs"] == 0


def test_run_and_compare_batches_print_one_summary(fake, tmp_path, monkeypatch, capsys):
    from distributed import Client
    from compare.cli import main
    # an in-process cluster (the stand-in solver lives in this process); each batch closes its own
    monkeypatch.setattr(batch, "connect", lambda scheduler=None, workers=None: Client(processes=False, n_workers=1,
                                                                           threads_per_worker=1, dashboard_address=":0"))
    rc = main(["run", "cases/chuanyandong", "--layers", "b,a", "--seeds", "0-2", "--method", "dem", "--test",
               "linear_cut", "--fidelity", "smoke", "--out", str(tmp_path / "r")])
    text = capsys.readouterr().out
    assert rc == 0
    assert re.search(r"b\s+dem\s+3\s+", text) and re.search(r"a\s+dem\s+3\s+", text)
    assert (tmp_path / "r" / "a" / "dem_linear_cut_s2" / "result.json").is_file()
    summary = json.loads((tmp_path / "r" / "summary.json").read_text())
    row = next(r for r in summary["rows"] if r["layer"] == "b")
    assert row["metrics"]["fmean_kn"]["n"] == 3 and row["metrics"]["fmean_kn"]["ci95"][0] is not None
    rc = main(["compare", "cases/chuanyandong", "--layers", "b", "--seeds", "0-1", "--methods", "dem,fem",
               "--fidelity", "smoke", "--out", str(tmp_path / "c")])
    text = capsys.readouterr().out
    assert rc == 0 and "indentation: mean [95 % CI over seeds]" in text and "lab F-max" in text
    assert main(["run", "cases/chuanyandong", "--method", "dem", "--test", "linear_cut", "--out", str(tmp_path)]) == 1
    assert "give --layer" in capsys.readouterr().err
    rc = main(["report", "cases/chuanyandong", "--fidelity", "smoke", "--methods", "dem", "--out", str(tmp_path / "p"),
               "--no-render"])
    assert rc == 0 and (tmp_path / "p" / "report.html").is_file()
    assert "rendering switched off" in (tmp_path / "p" / "report.html").read_text()
    assert main(["report", "cases/chuanyandong", "--layers", "zz", "--out", str(tmp_path / "q")]) == 1
    assert "zz" in capsys.readouterr().err


def test_the_speed_warning_says_what_the_cached_runs_at_other_speeds_give():
    from compare.report import speed_warning
    alone = speed_warning(None, 0.5)
    assert "one simulated pick speed (0.5 m/s)" in alone and "--velocity V" in alone
    w = speed_warning([(0.5, 2.158, 4.1), (0.125, 1.895, 3.9), (1.0, 2.517, 4.4)], 0.5)
    assert "2.16 kN, 14 % above the 1.9 kN at 0.125 m/s" in w
    assert "below the 2.5 kN at 0.25 m/s" in speed_warning([(0.5, 2.0, 1.0), (0.25, 2.5, 1.0)], 0.5)
    assert speed_warning([(0.25, 2.5, 1.0), (1.0, 2.0, 1.0)], 0.5) is None   # the set-up's own run is not there
