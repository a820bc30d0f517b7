"""Test conditions as physics (docs/mechanisms.md): one frozen dataclass per mechanism, SI fields,
each module holding its mechanism's physics. All are off unless passed to a run as
`mechanisms=(...)` (a tuple, at most one of each kind)."""
from __future__ import annotations

from dataclasses import asdict

from .confinement import Confinement
from .moisture import Moisture
from .joints import Joints
from .wear import Wear
from .rate import Rate

MECHANISMS = {"confinement": Confinement, "moisture": Moisture, "joints": Joints, "wear": Wear, "rate": Rate}
_NAME = {cls: name for name, cls in MECHANISMS.items()}


def resolve(mechanisms):
    """{name: mechanism} from the run's `mechanisms` tuple; TypeError for a foreign object, ValueError
    for two of one kind."""
    if mechanisms is None:
        return {}
    if isinstance(mechanisms, tuple(MECHANISMS.values())):
        mechanisms = (mechanisms,)
    out = {}
    for m in mechanisms:
        name = _NAME.get(type(m))
        if name is None:
            raise TypeError(f"mechanisms: {m!r} is not one of demcut's mechanisms ({', '.join(MECHANISMS)})")
        if name in out:
            raise ValueError(f"mechanisms: two '{name}' mechanisms given ({out[name]!r} and {m!r}); at most one of each kind")
        out[name] = m
    return out


def describe(mechs):
    """JSON-able description of the mechanisms that are on (what a checkpoint binds to)."""
    return {name: asdict(m) for name, m in sorted(mechs.items())}


def apply_material(material, mechs):
    """The material with the strength mechanisms (moisture, rate) applied."""
    for name in ("moisture", "rate"):
        if name in mechs:
            material = mechs[name].apply_material(material)
    return material


def apply_pick(pick, mechs):
    return mechs["wear"].apply_pick(pick) if "wear" in mechs else pick


__all__ = ["MECHANISMS", "Confinement", "Moisture", "Joints", "Wear", "Rate", "resolve", "describe",
           "apply_material", "apply_pick"]
