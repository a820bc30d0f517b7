"""One contract (docs/solver-api.md, docs/mechanisms.md), three solvers: demcut, femcut and the stand-in.

Every field that compare's declarations (compare/inputs.py) send to a solver must exist in that solver's
dataclass, every mechanism compare declares must be a frozen dataclass with the declared SI fields, and the
run and lab entry points must take the contract's keywords. Nothing here runs a simulation.
"""
import dataclasses
import importlib
import inspect
import json

import pytest

from compare.inputs import (FIDELITY_FIELDS, INDENTATION_FIELDS, LINEAR_CUT_FIELDS, MECHANISMS, PICK_FIELDS,
                            CONDITION_DEFAULTS)

SOLVERS = ["fake_solver", "demcut", "femcut"]
EXPORTS = ("Material", "Pick", "IndentationSetup", "LinearCutSetup", "calibrate", "run_indentation",
           "run_linear_cut", "virtual_test", "MECHANISMS", "__version__")


@pytest.fixture(params=SOLVERS)
def solver(request):
    return importlib.import_module(request.param)


def _fields(cls):
    return {f.name: f for f in dataclasses.fields(cls)}


def _destinations(spec, prefix):
    return {rule.to.split(".", 1)[1] for rule in spec.values() if rule.to.startswith(prefix)}


def test_exports(solver):
    for name in EXPORTS:
        assert hasattr(solver, name), name


def test_declared_fields_exist_in_the_solvers_dataclasses(solver):
    assert _destinations(PICK_FIELDS, "pick.") <= set(_fields(solver.Pick))
    setup_fields = _destinations(FIDELITY_FIELDS, "setup.")
    assert _destinations(INDENTATION_FIELDS, "setup.") | setup_fields <= set(_fields(solver.IndentationSetup))
    assert _destinations(LINEAR_CUT_FIELDS, "setup.") | setup_fields <= set(_fields(solver.LinearCutSetup))
    # a field declared for one method only ("fem:setup.x") must be in that method's dataclass
    method = {"femcut": "fem", "demcut": "dem"}.get(solver.__name__)
    if method is not None:
        assert _destinations(INDENTATION_FIELDS, f"{method}:setup.") <= set(_fields(solver.IndentationSetup))
        assert _destinations(LINEAR_CUT_FIELDS, f"{method}:setup.") <= set(_fields(solver.LinearCutSetup))
    # the chip rule's field, in both pick tests (docs/solver-api.md), whether or not a study sets it
    assert {"min_chip_volume"} <= set(_fields(solver.IndentationSetup)) & set(_fields(solver.LinearCutSetup))
    for cls in (solver.Pick, solver.IndentationSetup, solver.LinearCutSetup):
        assert cls.__dataclass_params__.frozen, cls
        obj = cls()
        back = {k: tuple(v) if isinstance(v, list) else v for k, v in json.loads(json.dumps(dataclasses.asdict(obj))).items()}
        assert cls(**back) == obj


def test_mechanisms_have_the_declared_si_fields(solver):
    assert set(solver.MECHANISMS) == set(MECHANISMS)
    layer = type("Layer", (), {"softening_coefficient": 0.77})()
    conditions = {**CONDITION_DEFAULTS, "joint_spacing_mm": 40.0, "tip_radius_mm": 1.0, "loading_rate_mm_s": 1.0,
                  "confining_stress_mpa": 5.0, "water_state": "saturated"}
    for name, mech in MECHANISMS.items():
        cls = solver.MECHANISMS[name]
        assert dataclasses.is_dataclass(cls) and cls.__dataclass_params__.frozen, name
        fields = _fields(cls)
        given = mech.solver_fields(conditions, layer, None, 0, 0.5e-3)
        assert set(given) <= set(fields), (name, set(given) - set(fields))
        required = {k for k, f in fields.items()
                    if f.default is dataclasses.MISSING and f.default_factory is dataclasses.MISSING}
        assert required <= set(given), (name, required - set(given))
        if mech.theta is not None:
            # the solver's own default of theta is the declared physical default
            assert fields[mech.theta.field].default == pytest.approx(mech.theta.default * mech.theta.si), name
        cls(**given)                        # compare's hand-over is accepted as it is


def test_entry_points_take_the_contracts_keywords(solver):
    for fn in (solver.run_indentation, solver.run_linear_cut):
        params = inspect.signature(fn).parameters
        for kw in ("mechanisms", "out_dir", "progress", "resume", "elastic"):
            assert kw in params and params[kw].kind == inspect.Parameter.KEYWORD_ONLY, (fn.__name__, kw)
    params = inspect.signature(solver.virtual_test).parameters
    for kw in ("confining_stress", "mechanisms", "resolution", "fidelity", "seed", "progress"):
        assert kw in params and params[kw].kind == inspect.Parameter.KEYWORD_ONLY, kw
    params = inspect.signature(solver.calibrate).parameters
    for kw in ("density", "young", "poisson", "ucs", "bts", "cohesion", "friction_angle_deg", "resolution",
               "fidelity", "seed", "progress", "start", "journal"):
        assert kw in params, kw
