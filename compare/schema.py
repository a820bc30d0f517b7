"""Field-by-field validation of study files, done before any work starts.

A field is described once (type, allowed range, unit, meaning, and where it goes); `check` returns the value
or raises CaseError naming the file, the field, the value found and what is allowed. The declarations
themselves are in `compare/inputs.py`.

`to` says where a field goes: `setup.NAME` / `pick.NAME` (the solver's dataclass field NAME, the value times
`si`), `compare` (used by compare itself: metrics, classification, reconciliation), `condition` (a test
condition, recorded and read by a mechanism), `description` (kept as text, no effect).
"""
from __future__ import annotations

import difflib
import math
from dataclasses import dataclass

from .errors import CaseError, RockcutError


@dataclass(frozen=True)
class Number:
    """A real number in an interval; `low_open`/`high_open` say whether the bounds themselves are excluded."""
    low: float
    high: float
    low_open: bool = False
    high_open: bool = False
    unit: str = ""
    required: bool = True
    meaning: str = ""
    to: str = "compare"
    si: float = 1.0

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
    meaning: str = ""
    to: str = "compare"
    si: float = 1.0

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
    meaning: str = ""
    to: str = "compare"
    si: float = 1.0

    def check(self, file, field, value):
        if not isinstance(value, str) or value not in self.options:
            raise CaseError(file, field, value, f"expected one of {', '.join(self.options)}")
        return value


@dataclass(frozen=True)
class Text:
    required: bool = True
    meaning: str = ""
    to: str = "compare"
    si: float = 1.0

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
    meaning: str = ""
    to: str = "compare"
    si: float = 1.0

    def check(self, file, field, value):
        if not isinstance(value, (list, tuple)) or len(value) != self.length:
            raise CaseError(file, field, value, f"expected a list of {self.length} numbers, each {self.item.allowed()}")
        return tuple(self.item.check(file, f"{field}[{i}]", v) for i, v in enumerate(value))


@dataclass(frozen=True)
class TextList:
    """A list of non-empty texts (names)."""
    required: bool = True
    meaning: str = ""
    to: str = "compare"
    si: float = 1.0

    def check(self, file, field, value):
        if not isinstance(value, list) or not all(isinstance(v, str) and v.strip() for v in value):
            raise CaseError(file, field, value, "expected a list of names")
        return list(value)


def Description(meaning=""):
    """A free-text key kept as description only: it changes nothing."""
    return Text(required=False, meaning=meaning, to="description")


def check_table(file, where, table, spec, allow=()):
    """Check every field of `spec` in the mapping `table`; return the checked values.

    `where` prefixes field names (e.g. "layers.b.") so that a message points at the exact key. A key that
    `spec` does not declare is refused (a misspelt key must not pass silently), except those in `allow`
    (sub-tables that the caller checks itself).
    """
    if not isinstance(table, dict):
        raise CaseError(file, where.rstrip(".") or "<top>", table, "expected a table of fields")
    unknown = [k for k in table if k not in spec and k not in allow]
    if unknown:
        raise CaseError(file, where + unknown[0], table[unknown[0]], unknown_key_message(unknown[0], spec))
    out = dict(table)
    for name, rule in spec.items():
        if name not in table:
            if rule.required:
                raise CaseError(file, where + name, None, f"missing: expected {_describe(rule)}")
            continue
        out[name] = rule.check(file, where + name, table[name])
    return out


def unknown_key_message(key, spec):
    close = difflib.get_close_matches(key, list(spec), n=1, cutoff=0.75)
    hint = f" (did you mean '{close[0]}'?)" if close else ""
    return f"unknown key{hint}: expected one of {', '.join(spec)}"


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


def check_option_value(option, key, raw, rule, label=None):
    """A command-line value `raw` (text) of `option KEY=VALUE` checked by its declaration: a number where the
    rule wants one; refused with one line naming the option, the key, the text given and what is allowed."""
    value = raw
    if not isinstance(rule, Choice):
        try:
            value = float(raw)
        except ValueError:
            pass
    try:
        return rule.check(option, key, value)
    except CaseError as exc:
        raise RockcutError(f"{option} {key}={raw}: {label + ': ' if label else ''}{exc.allowed}") from None
