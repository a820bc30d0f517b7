"""Field checks shared by the mechanism dataclasses: a ValueError that names the field, its value and the
allowed range."""
from __future__ import annotations

import math


def check_range(cls_name: str, field: str, value, lo: float, hi: float, *, lo_open=False, hi_open=False):
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{cls_name}.{field} = {value!r} is not a number") from None
    ok = math.isfinite(v) and (v > lo if lo_open else v >= lo) and (v < hi if hi_open else v <= hi)
    if not ok:
        left = "(" if lo_open else "["
        right = ")" if hi_open else "]"
        raise ValueError(f"{cls_name}.{field} = {value!r} is outside the allowed range {left}{lo:g}, {hi:g}{right}")
