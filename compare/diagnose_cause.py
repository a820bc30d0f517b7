"""The cause: from a screen to a named column and, if the physics agrees, the mechanism that reads it.

The strongest column is a cause when its multiplicity-adjusted p-value is below alpha and it is not confounded
with another testable column (then the data cannot tell them apart: reported, not guessed). It is named as a
mechanism's only when that mechanism reads it through its fixed feature and the effect has the mechanism's
physical sign (confinement raises the force, water lowers it, denser joints lower it, a blunter tip raises it, a
faster rate raises it); a significant effect of the other sign is reported with no mechanism.
"""
from __future__ import annotations

from .diagnose_columns import SIGN_WORDS


def select(scr, columns, alpha):
    """(entry of the cause or None, mechanism or None, why) for one screen."""
    if not scr["significant"]:
        return None, None, "no column is significant after the multiplicity adjustment"
    top = next(e for e in scr["entries"] if e["covariate"] == scr["top"])
    if top.get("confounded_with"):
        return None, None, f"{top['covariate']} is confounded with {', '.join(top['confounded_with'])}"
    col = next(c for c in columns if c.name == top["covariate"])
    if col.mechanism is None:
        return top, None, f"no mechanism reads {col.name}"
    if top.get("sign", 0) != col.sign:
        return top, None, (f"the effect of {col.feature} has the wrong sign for {col.mechanism} "
                           f"({SIGN_WORDS[col.mechanism]})")
    return top, col.mechanism, "significant, with the mechanism's sign"
