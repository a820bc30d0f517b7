"""femcut through its public contract (docs/solver-api.md): calibration, runs, Ctrl-C and resume."""
import dataclasses
import json

import numpy as np
import pytest

import femcut
from femcut import IndentationSetup, LinearCutSetup, Material, Pick

LAB_B = dict(density=2750.0, young=3.10e9, poisson=0.22, ucs=21.35e6, bts=4.13e6, cohesion=4.70e6,
             friction_angle_deg=42.52)


def rock_b():
    lab = dict(LAB_B)
    lab.pop("ucs")
    return Material.from_lab(**lab)


def test_material_round_trips_through_json():
    m = rock_b()
    assert Material(**json.loads(json.dumps(dataclasses.asdict(m)))) == m


def test_smoke_calibration_reaches_layer_b_within_10_percent():
    """Smoke fidelity must fit UCS, BTS and E of layer b within 10 % (the coarse target). Its cost is a
    benchmark's business (benchmarks/run_cost.py), not a test's: a wall-time bound fails on a busy machine."""
    cal = femcut.calibrate(**LAB_B, resolution=2e-3, fidelity="smoke")
    for key, target in (("ucs", LAB_B["ucs"]), ("bts", LAB_B["bts"]), ("young", LAB_B["young"])):
        assert abs(cal.achieved[key] / target - 1) < 0.10, (key, cal.achieved)
    assert Material(**dataclasses.asdict(cal.material)) == cal.material


SMOKE_CUT = LinearCutSetup(resolution=2e-3, travel=2.5e-3)


def test_linear_cut_smoke_result_follows_the_contract(tmp_path):
    res = femcut.run_linear_cut(rock_b(), Pick(), SMOKE_CUT, out_dir=tmp_path)
    n = len(res.displacement)
    assert n > 50 and not res.interrupted
    for arr in (res.force_cutting, res.force_normal, res.force_side, res.cut_volume, res.cracks_tensile,
                res.cracks_shear):
        assert len(arr) == n
    assert np.all(np.diff(res.cut_volume) >= 0)  # the raw accounted volume (no running maximum): it must not drop
    assert res.displacement[-1] >= SMOKE_CUT.travel
    # the pick must have met the rock: resisting cutting force and upward normal force on average
    assert res.force_cutting.max() > 50.0 and res.force_normal.mean() > 0
    assert len(list(tmp_path.glob("*.vtu"))) >= 4 and (tmp_path / "history.csv").exists()
    json.dumps(res.info)


def test_ctrl_c_writes_a_checkpoint_and_resume_finishes_the_same_run(tmp_path):
    calls = []

    def interrupt_on_third(step, total, disp, force, elapsed):
        calls.append(disp)
        if len(calls) == 3:
            raise KeyboardInterrupt

    setup = IndentationSetup(resolution=2e-3, max_depth=0.6e-3, stop_after_drop=False)
    part = femcut.run_indentation(rock_b(), Pick(), setup, out_dir=tmp_path, progress=interrupt_on_third)
    assert part.interrupted and (tmp_path / "checkpoint.npz").exists()
    full = femcut.run_indentation(rock_b(), Pick(), setup, out_dir=tmp_path, resume=True)
    assert not full.interrupted and full.displacement[-1] >= setup.max_depth
    k = len(part.displacement)
    np.testing.assert_array_equal(full.displacement[:k], part.displacement)
    np.testing.assert_array_equal(full.force_cutting[:k], part.force_cutting)
    # resumed = uninterrupted (deterministic kernels, full state in the checkpoint)
    ref = femcut.run_indentation(rock_b(), Pick(), setup)
    np.testing.assert_allclose(full.force_cutting, ref.force_cutting, rtol=1e-9, atol=1e-6)


def test_a_killed_run_resumes_from_its_periodic_checkpoint(tmp_path, monkeypatch):
    """A process that dies without Ctrl-C writes no checkpoint at the end: it resumes from the last periodic
    one (here after every chunk; the exception in the 3rd progress call is not a KeyboardInterrupt)."""
    from femcut import cutting

    class Killed(Exception):
        pass
    calls = []

    def kill_on_third(step, total, disp, force, elapsed):
        calls.append(disp)
        if len(calls) == 3:
            raise Killed

    monkeypatch.setattr(cutting, "CHECKPOINT_EVERY_S", 0.0)
    setup = IndentationSetup(resolution=2e-3, max_depth=0.6e-3, stop_after_drop=False)
    with pytest.raises(Killed):
        femcut.run_indentation(rock_b(), Pick(), setup, out_dir=tmp_path, progress=kill_on_third)
    assert (tmp_path / "checkpoint.npz").exists()
    full = femcut.run_indentation(rock_b(), Pick(), setup, out_dir=tmp_path, resume=True)
    assert not full.interrupted and full.displacement[-1] >= setup.max_depth
    assert not (tmp_path / "checkpoint.npz").exists()
    ref = femcut.run_indentation(rock_b(), Pick(), setup)
    np.testing.assert_allclose(full.force_cutting, ref.force_cutting, rtol=1e-9, atol=1e-6)
