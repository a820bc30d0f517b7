"""A run's expected cost, to start the longest runs of a batch first.

A batch on a few workers ends when its longest chain ends (a calibration, then the runs that use it). Taken
in the order the report lists them, a stiff layer's runs start last and the batch waits for them on one core
while the others are idle. Dask starts ready tasks by priority, so each job gets its expected cost as its
priority (longest processing time first).

Both solvers step explicitly, so a run costs about (its model's size) x (its number of steps):
- size: the specimen's volume over the resolution cubed (graded packings and meshes make the same share of
  it in every layer, so the share drops out of the ordering);
- steps: the pick's distance over its speed, divided by a stable step that is proportional to the resolution
  over the rock's wave speed sqrt(E / rho).
An indentation is costed to its depth limit: it stops at its first chip, but that is not known before.
A femcut run is weighted at a tenth of a demcut run of the same size and steps: the default report's runs of
layer b took 505 s (demcut's linear cut) against 50 s (femcut's), 2026-12-18. Nothing but the order of the
runs depends on these numbers.
"""
from __future__ import annotations

import math

# seconds are not predicted, only the order: relative weights per method (see above)
METHOD_WEIGHT = {"dem": 1.0, "fem": 0.1}
# a calibration (or a virtual lab test) runs on a small specimen: about a tenth of a linear cut at the same settings
CALIBRATION_SHARE = 0.1


def run_cost(job, study):
    """A relative cost of `job` (a compare.batch.Job): larger runs longer."""
    lay = study.layer(job.layer)
    lab_like = job.kind in ("calibrate", "lab")
    test = "linear_cut" if lab_like else job.test
    cfg = study.test_setup(test, job.fidelity)
    res = cfg["resolution_mm"] * 1e-3
    if test == "indentation":
        box, distance = cfg["specimen_mm"], cfg["max_depth_mm"] * 1e-3
    else:
        box, distance = cfg["block_mm"], cfg["travel_mm"] * 1e-3
    velocity = job.velocity or cfg["velocity_m_s"]
    size = math.prod(b * 1e-3 for b in box) / res ** 3
    wave_speed = math.sqrt(lay.e_gpa * 1e9 / (lay.density_g_cm3 * 1e3))
    steps = distance / velocity * wave_speed / res
    cost = METHOD_WEIGHT.get(job.method, 1.0) * size * steps
    return cost * CALIBRATION_SHARE if lab_like else cost


def priority(cost, costs):
    """Dask's integer priority (higher starts first): the cost's rank among `costs`."""
    return sorted(costs).index(cost)
