"""A run's expected cost in seconds, so that a batch starts its longest runs first.

A batch on a few workers ends when its longest chain ends (a calibration, then the runs that use it). Taken
in the order the report lists them, a stiff layer's runs start last and the batch waits for them on one core
while the others idle. compare/batch.py therefore hands the workers, whenever one is free, the longest job
that is ready (longest processing time first).

Both solvers step explicitly with a stable step proportional to the resolution over the rock's wave speed
c = sqrt(E / rho), on a model whose size goes as the resolution to the -3. A job's time is then scaled from
one measured on the default case (layer b at coarse, 1 mm, from a fresh install on 2 idle cores,
2026-12-18) by the pick's travel over its speed, by c, and by the resolution to the -4.
An indentation is costed to its depth limit: it stops at its first chip, but when is not known before.
Nothing but the order of the jobs depends on these numbers.
"""
from __future__ import annotations

import math

from .runner import fem_mass_scaling, wave_speed

# seconds per mm of pick travel, layer b at coarse (E 3.10 GPa, 2.75 g/cm3, 1 mm): demcut's linear cut took
# 421 s for 20 mm and its indentation 79 s for 0.89 mm; femcut's 48 s for 20 mm and 77 s for 4.8 mm
SECONDS_PER_MM = {("dem", "linear_cut"): 21.0, ("dem", "indentation"): 89.0,
                  ("fem", "linear_cut"): 2.4, ("fem", "indentation"): 16.0}
# a calibration, and (a third of it) one virtual lab test, at the same reference
CALIBRATION_S = {"dem": 49.0, "fem": 54.0}
REFERENCE = {"wave_speed_m_s": math.sqrt(3.10e9 / 2750.0), "resolution_mm": 1.0,
             "velocity_m_s": {"linear_cut": 1.0, "indentation": 0.5}}


def run_cost(job, study):
    """The expected seconds of `job` (a compare.batch.Job) on one core."""
    test = job.test if job.test in ("indentation", "linear_cut") else "linear_cut"
    cfg = study.test_setup(test, job.fidelity)
    scale = (wave_speed(study.layer(job.layer)) / REFERENCE["wave_speed_m_s"]
             * (REFERENCE["resolution_mm"] / cfg["resolution_mm"]) ** 4)
    if job.kind == "calibrate":
        return CALIBRATION_S.get(job.method, 60.0) * scale
    if job.kind == "lab":
        return CALIBRATION_S.get(job.method, 60.0) / 3.0 * scale
    travel_mm = cfg["max_depth_mm"] if test == "indentation" else cfg["travel_mm"]
    velocity = job.velocity or cfg["velocity_m_s"]
    rate = SECONDS_PER_MM.get((job.method, test), SECONDS_PER_MM[("dem", test)])
    if job.method == "fem":             # a scaled density lengthens the step by the square root of its factor
        scale /= math.sqrt(fem_mass_scaling(study, study.layer(job.layer), velocity))
    return rate * travel_mm * REFERENCE["velocity_m_s"][test] / velocity * scale
