"""compare: the user-facing layer of rockcut.

It reads a study (rock layers, measured data, test set-ups), reduces the lab data (Eq. 1-4), turns a
force-displacement history into the study's metrics (F-bar-max, mean forces, SE Eq. 5, ICR Eq. 6),
classifies cuttability (Table 6), and drives the two solvers (demcut, femcut) through one contract
(docs/solver-api.md). It is the only package that speaks the user's units (MPa, kN, mm, kWh/m3).
"""
from .errors import CaseError, RockcutError

__all__ = ["CaseError", "RockcutError"]
