"""Field validation shared by the mechanism dataclasses: a ValueError that names the field, the value
and the allowed range."""
import math


def in_range(cls, name, value, low, high, *, low_open=False, high_open=False, unit=""):
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{cls}.{name} = {value!r}: expected a number in "
                         f"{'(' if low_open else '['}{low:g}, {high:g}{')' if high_open else ']'} {unit}".rstrip())
    bad = not math.isfinite(v) or v < low or v > high or (low_open and v == low) or (high_open and v == high)
    if bad:
        raise ValueError(f"{cls}.{name} = {value!r} is outside the allowed range "
                         f"{'(' if low_open else '['}{low:g}, {high:g}{')' if high_open else ']'} {unit}".rstrip())
