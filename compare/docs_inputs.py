"""`docs/inputs.md`, written from the declarations in compare/inputs.py (a test keeps the two in step)."""
from __future__ import annotations

from .inputs import MECHANISMS, declared_inputs
from .schema import Choice, Number, Vector

HEADER = """# Every input, declared once

Written by `python -m compare.docs_inputs > docs/inputs.md` from `compare/inputs.py`, the one place where
each input is declared; a test fails when the two differ. "Goes to" says where a value is used:
`setup.NAME` / `pick.NAME` is the solver's dataclass field (times the SI factor), `calibrate.NAME` a
calibration target, `start.NAME` the start of a DEM calibration, `condition` a test condition (recorded;
read by the mechanism that models it), `compare` compare's own use (metrics, classes, reconciliation),
`description` text that changes nothing, `refused-unless-0` a value no solver models yet (any other value
is refused naming the method). A key that is not listed is refused. The `[model]` switches can also be given
for one command as `--model KEY=VALUE` (calibrate, run, lab, compare, diagnose, report): the same rules check
them, and the study's files are left as they are.

"""


def _allowed(rule):
    if isinstance(rule, Number):
        return rule.allowed().replace("a finite number in ", "")
    if isinstance(rule, Choice):
        return " / ".join(rule.options)
    if isinstance(rule, Vector):
        return f"{rule.length} x {rule.item.allowed().replace('a finite number in ', '')}"
    return "text"


def markdown():
    lines = [HEADER]
    where = None
    for place, key, rule in declared_inputs():
        if place != where:
            where = place
            lines.append(f"\n## {place}\n\n| key | allowed | required | meaning | goes to | SI factor |\n"
                         "|---|---|---|---|---|---|")
        req = "yes" if getattr(rule, "required", True) else "no"
        si = "" if rule.si == 1.0 else f"{rule.si:g}"
        lines.append(f"| `{key}` | {_allowed(rule)} | {req} | {rule.meaning} | {rule.to} | {si} |")
    lines.append("\n## Mechanisms\n\n| mechanism | reads | needs | theta | meaning |\n|---|---|---|---|---|")
    for m in MECHANISMS.values():
        t = "-" if m.theta is None else f"{m.theta.name} ({m.theta.default:g} {m.theta.unit})"
        lines.append(f"| `{m.name}` | {', '.join(m.reads)} | {', '.join(m.needs) or '-'} | {t} | {m.meaning} |")
    return "\n".join(lines) + "\n"


if __name__ == "__main__":
    print(markdown(), end="")
