"""Field-by-field validation of study files, done before any work starts.

A field is described once (type, allowed range, unit); `check` returns the value converted or raises
CaseError naming the file, the field, the value found and what is allowed.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

from .errors import CaseError


@dataclass(frozen=True)
class Number:
    """A real number in an interval; `low_open`/`high_open` say whether the bounds themselves are excluded."""
    low: float
    high: float
    low_open: bool = False
    high_open: bool = False
    unit: str = ""
    required: bool = True

    def allowed(self):
        lo = "(" if self.low_open else "["
        hi = ")" if self.high_open else "]"
        unit = f" {self.unit}" if self.unit else ""
        return f"a finite number in {lo}{self.low:g}, {self.high:g}{hi}{unit}"

    def check(self, file, field, value):
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise CaseError(file, field, value, f"expected {self.allowed()}")
        x = float(value)
        if not math.isfinite(x):
            raise CaseError(file, field, value, f"expected {self.allowed()}")
        below = x < self.low or (self.low_open and x == self.low)
        above = x > self.high or (self.high_open and x == self.high)
        if below or above:
            raise CaseError(file, field, value, f"out of range: expected {self.allowed()}")
        return x


@dataclass(frozen=True)
class Integer:
    low: int
    high: int
    required: bool = True

    def check(self, file, field, value):
        if isinstance(value, bool) or not isinstance(value, int) and not (
                isinstance(value, float) and math.isfinite(value) and value == int(value)):
            raise CaseError(file, field, value, f"expected an integer in [{self.low}, {self.high}]")
        x = int(value)
        if not self.low <= x <= self.high:
            raise CaseError(file, field, value, f"out of range: expected an integer in [{self.low}, {self.high}]")
        return x


@dataclass(frozen=True)
class Choice:
    options: tuple
    required: bool = True

    def check(self, file, field, value):
        if not isinstance(value, str) or value not in self.options:
            raise CaseError(file, field, value, f"expected one of {', '.join(self.options)}")
        return value


@dataclass(frozen=True)
class Text:
    required: bool = True

    def check(self, file, field, value):
        if not isinstance(value, str) or not value.strip():
            raise CaseError(file, field, value, "expected a non-empty text")
        return value


@dataclass(frozen=True)
class Vector:
    """A fixed-length list of numbers, each in the same range."""
    length: int
    item: Number
    required: bool = True

    def check(self, file, field, value):
        if not isinstance(value, (list, tuple)) or len(value) != self.length:
            raise CaseError(file, field, value, f"expected a list of {self.length} numbers, each {self.item.allowed()}")
        return tuple(self.item.check(file, f"{field}[{i}]", v) for i, v in enumerate(value))


def check_table(file, where, table, spec):
    """Check every field of `spec` in the mapping `table`; return the checked values.

    `where` prefixes field names (e.g. "layers.b.") so that a message points at the exact key.
    Unknown keys are kept as they are: studies may carry extra description.
    """
    if not isinstance(table, dict):
        raise CaseError(file, where.rstrip(".") or "<top>", table, "expected a table of fields")
    out = dict(table)
    for name, rule in spec.items():
        if name not in table:
            if rule.required:
                raise CaseError(file, where + name, None, f"missing: expected {_describe(rule)}")
            continue
        out[name] = rule.check(file, where + name, table[name])
    return out


def _describe(rule):
    if isinstance(rule, Number):
        return rule.allowed()
    if isinstance(rule, Integer):
        return f"an integer in [{rule.low}, {rule.high}]"
    if isinstance(rule, Choice):
        return f"one of {', '.join(rule.options)}"
    if isinstance(rule, Vector):
        return f"a list of {rule.length} numbers, each {rule.item.allowed()}"
    return "a non-empty text"
