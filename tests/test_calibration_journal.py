"""An interrupted calibration resumes from its journal of finished trials, in both solvers, and ends where an
uninterrupted one ends. The virtual tests are replaced by closed-form stand-ins that answer like a rock whose
strengths lag the parameters (so the search takes several trials) and count their calls."""
import importlib
from types import SimpleNamespace

import pytest

LAB_B = dict(density=2750.0, young=3.10e9, poisson=0.22, ucs=21.35e6, bts=4.13e6, cohesion=4.70e6,
             friction_angle_deg=42.52)


def _stand_ins(solver_name, calls, stop_at=None):
    def count(kind):
        calls[kind] = calls.get(kind, 0) + 1
        if stop_at is not None and calls["ucs"] == stop_at and kind == "ucs":
            raise KeyboardInterrupt

    if solver_name == "femcut":
        def ucs(mat, vt, seed=0):
            count("ucs")
            return SimpleNamespace(strength=4.0 * mat.cohesion ** 0.6 * 1e6 ** 0.4, young=0.9 * mat.young, steps=10)

        def bts(mat, vt, seed=0):
            count("bts")
            return SimpleNamespace(strength=0.8 * mat.tensile_strength ** 0.6 * 1e6 ** 0.4, steps=10)
    else:
        def ucs(mat, resolution, fidelity, **kw):
            count("ucs")
            return SimpleNamespace(strength=2.0 * mat.bond_cohesion ** 0.6 * 1e6 ** 0.4, young=0.5 * mat.contact_modulus,
                                   n_particles=100, wall_s=0.0)

        def bts(mat, resolution, fidelity, **kw):
            count("bts")
            return SimpleNamespace(strength=0.5 * mat.bond_tensile_strength ** 0.6 * 1e6 ** 0.4, n_particles=50, wall_s=0.0)
    return ucs, bts


@pytest.mark.parametrize("solver_name", ["femcut", "demcut"])
def test_interrupted_calibration_resumes_from_its_journal(solver_name, tmp_path, monkeypatch):
    solver = importlib.import_module(solver_name)
    module = importlib.import_module(f"{solver_name}.calibrate")
    kw = dict(LAB_B, resolution=1e-3, fidelity="coarse")   # stand-in tests: coarse costs nothing here
    calls = {}
    ucs, bts = _stand_ins(solver_name, calls)
    monkeypatch.setattr(module, "ucs_test", ucs)
    monkeypatch.setattr(module, "brazilian_test", bts)
    whole = solver.calibrate(**kw)
    n_trials = calls["ucs"]
    assert n_trials >= 3, "the stand-ins must make the search take several trials"

    journal = tmp_path / "cal.trials"
    calls.clear()
    ucs, bts = _stand_ins(solver_name, calls, stop_at=3)          # Ctrl-C in the third trial
    monkeypatch.setattr(module, "ucs_test", ucs)
    monkeypatch.setattr(module, "brazilian_test", bts)
    with pytest.raises(KeyboardInterrupt):
        solver.calibrate(**kw, journal=str(journal))
    assert journal.is_file()

    calls.clear()
    ucs, bts = _stand_ins(solver_name, calls)
    monkeypatch.setattr(module, "ucs_test", ucs)
    monkeypatch.setattr(module, "brazilian_test", bts)
    resumed = solver.calibrate(**kw, journal=str(journal))
    assert calls["ucs"] == n_trials - 2                             # the two finished trials were not run again
    assert resumed.material == whole.material and resumed.achieved == whole.achieved
    assert not journal.exists()                                     # a finished calibration leaves no journal

    other = dict(kw, bts=5.0e6)                                     # other inputs: the journal is not used
    calls.clear()
    solver.calibrate(**other, journal=str(journal))
    assert calls["ucs"] >= 1
