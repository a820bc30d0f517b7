"""Test conditions and mechanisms, from the user's words to a solver's dataclasses.

A condition (`--with COLUMN=VALUE`, or a column of a measured row) is checked against its declaration in
`inputs.CONDITION_FIELDS`. A mechanism (`--mechanism NAME[=THETA]`) is checked against `inputs.MECHANISMS`
and against the solver, which must export it in its own `MECHANISMS`. Everything is refused with one line
before any work starts.
"""
from __future__ import annotations

import dataclasses

from .errors import RockcutError
from .inputs import CONDITION_FIELDS, MECHANISMS
from .schema import check_option_value


def parse_conditions(pairs):
    """`["confining_stress_mpa=5", ...]` -> {column: checked value}; unknown columns and bad values refused."""
    out = {}
    for text in pairs or ():
        if "=" not in text:
            raise RockcutError(f"--with {text!r}: expected COLUMN=VALUE, e.g. confining_stress_mpa=5")
        key, raw = (t.strip() for t in text.split("=", 1))
        if key not in CONDITION_FIELDS:
            raise RockcutError(f"--with {key}: unknown condition column: expected one of {', '.join(CONDITION_FIELDS)}")
        out[key] = check_option_value("--with", key, raw, CONDITION_FIELDS[key])
    return out


def parse_mechanisms(texts):
    """`["moisture", "joints=25"]` -> {name: theta or None (the default)}, in the user's units."""
    out = {}
    for text in texts or ():
        name, _, raw = text.partition("=")
        name = name.strip()
        if name not in MECHANISMS:
            raise RockcutError(f"--mechanism {name!r}: unknown mechanism: expected one of {', '.join(MECHANISMS)}")
        if name in out:
            raise RockcutError(f"--mechanism {name}: given twice")
        mech = MECHANISMS[name]
        if not raw.strip():
            out[name] = None
            continue
        if mech.theta is None:
            raise RockcutError(f"--mechanism {name}={raw}: {name} has no parameter (give it as --mechanism {name})")
        out[name] = check_option_value("--mechanism", name, raw, mech.theta.rule(), label=mech.theta.name)
    return out


def check_supported(method, solver, mechanisms):
    available = getattr(solver, "MECHANISMS", {})
    for name in mechanisms:
        if name not in available:
            raise RockcutError(f"--mechanism {name}: method {method} ({solver.__name__}) cannot model it "
                               f"(it has: {', '.join(available) or 'none'})")


def check_needs(mechanisms, conditions):
    for name in mechanisms:
        for column in MECHANISMS[name].needs:
            if conditions.get(column) is None:
                raise RockcutError(f"--mechanism {name} reads {column}: give it, e.g. --with {column}=VALUE")


def solver_mechanisms(method, solver, mechanisms, conditions, layer, seed, pick_tip_radius_m):
    """The solver's mechanism objects (SI) for {name: theta}; a tuple in the declaration's order."""
    check_supported(method, solver, mechanisms)
    check_needs(mechanisms, conditions)
    objs = []
    for name in MECHANISMS:
        if name not in mechanisms:
            continue
        cls = solver.MECHANISMS[name]
        kwargs = MECHANISMS[name].solver_fields(conditions, layer, mechanisms[name], seed, pick_tip_radius_m)
        try:
            objs.append(cls(**kwargs))
        except (TypeError, ValueError) as exc:
            raise RockcutError(f"--mechanism {name}: {solver.__name__} refused it: {exc}") from None
    return tuple(objs)


def mechanisms_record(mechanisms):
    """What result.json says: name -> theta in the user's unit (the default filled in); absent when off."""
    out = {}
    for name, theta in mechanisms.items():
        t = MECHANISMS[name].theta
        out[name] = None if t is None else (t.default if theta is None else theta)
    return out


def mechanism_table(solvers):
    """Rows for `rockcut mechanisms`: name, parameter, default, unit, range, conditions read, methods."""
    rows = []
    for m in MECHANISMS.values():
        methods = [meth for meth, mod in solvers.items() if mod is not None and m.name in getattr(mod, "MECHANISMS", {})]
        t = m.theta
        rows.append({"mechanism": m.name, "parameter": t.name if t else "-", "default": t.default if t else None,
                     "unit": t.unit if t else "", "range": [t.low, t.high] if t else None,
                     "reads": list(m.reads), "methods": methods, "meaning": m.meaning})
    return rows


def solver_field_names(cls):
    return [f.name for f in dataclasses.fields(cls)]
