"""Test conditions as physics: the five mechanisms of docs/mechanisms.md, one frozen dataclass each (SI).

Each module holds its mechanism's physics:
  - `confinement`: a pressure on the specimen's lateral faces as constant nodal forces, preloaded;
  - `moisture`: tensile strength and cohesion x K_R^(exponent * saturation);
  - `joints`: persistent planes, per-element joint normals and the traction cap the damage kernel applies;
  - `wear`: the worn tip (sphere tangent to the cone, cut by a flat) that the contact distance reads;
  - `rate`: tensile strength and cohesion x (1 + sensitivity log10(rate / reference rate)).
A run takes them as `mechanisms=(...)`, at most one of each kind; `collect` checks that.
"""
from __future__ import annotations

from .confinement import Confinement
from .joints import Joints
from .moisture import Moisture
from .rate import Rate
from .wear import Wear

MECHANISMS = {"confinement": Confinement, "moisture": Moisture, "joints": Joints, "wear": Wear, "rate": Rate}


def collect(mechanisms) -> dict:
    """{name: mechanism} of a tuple of mechanism objects; TypeError for an unknown object, ValueError for
    two of one kind."""
    if mechanisms is None:
        return {}
    if isinstance(mechanisms, (str, bytes)) or not hasattr(mechanisms, "__iter__"):
        raise TypeError(f"mechanisms must be a tuple of mechanism objects, got {type(mechanisms).__name__}")
    out = {}
    for m in mechanisms:
        name = next((k for k, cls in MECHANISMS.items() if type(m) is cls), None)
        if name is None:
            raise TypeError(f"{m!r} is not a femcut mechanism (one of {', '.join(c.__name__ for c in MECHANISMS.values())})")
        if name in out:
            raise ValueError(f"two {name} mechanisms given ({out[name]!r} and {m!r}); at most one of each kind")
        out[name] = m
    return out


def strength_material(material, mech: dict):
    """The material with the strength mechanisms (moisture, rate) applied."""
    for name in ("moisture", "rate"):
        if name in mech:
            material = mech[name].apply_material(material)
    return material


def key(mech: dict) -> tuple:
    """The mechanisms in a fixed order, for a checkpoint's inputs key."""
    return tuple(mech[k] for k in MECHANISMS if k in mech)


__all__ = ["MECHANISMS", "Confinement", "Joints", "Moisture", "Rate", "Wear", "collect", "key", "strength_material"]
