"""From a pick's force-displacement history to the study's numbers (docs/physics.md, "Definitions").

- cycles: a cutting cycle ends when the force drops below (1 - drop_fraction) x the cycle's running
  peak (a chip has separated); the next starts when the force climbs again out of the trough;
- F-bar-max (`fmax`): mean of the peaks of the complete cycles; `fpeak`: the single largest value;
- steady means: displacement-weighted means over the steady stage (after the pick is engaged);
- SE (Eq. 5) and ICR (Eq. 6) from the mean cutting force, the travel and the cut volume.
Histories are SI arrays (m, N, m3); the summaries speak kN, cm3, kWh/m3, m3/h.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from . import units


@dataclass(frozen=True)
class Cycles:
    peaks: np.ndarray          # indices of the peaks of complete cycles (each followed by a drop)
    troughs: np.ndarray        # index of the lowest point after each complete peak
    last_open_peak: int        # index of the peak of a final cycle that never dropped, or -1

    @property
    def count(self):
        return int(self.peaks.size)


def detect_cycles(force, drop_fraction=0.3, rise_fraction=0.5, min_peak_fraction=0.1, min_drop_fraction=0.15,
                  persist=3):
    """Split a force history into cutting cycles.

    A peak counts once the force has fallen below (1 - drop_fraction) of it. After a drop, a new cycle
    starts only when the force has climbed by rise_fraction x drop_fraction x the last peak out of the
    trough: that hysteresis keeps noise on a falling or low branch from being read as new chips.
    Peaks below min_peak_fraction of the largest force are ignored (pick barely touching), and a drop
    must also exceed min_drop_fraction of the largest force, so that noise on the low start of a rise
    (30 % of a small number) is not read as a chip. A drop counts only if the force stays below the
    threshold for `persist` samples: a chip unloads the pick for a while, a noise spike does not.
    """
    f = np.asarray(force, dtype=float)
    if f.ndim != 1:
        raise ValueError("force history must be one-dimensional")
    if not 0.0 < drop_fraction < 1.0:
        raise ValueError(f"drop_fraction = {drop_fraction!r}: allowed (0, 1)")
    peaks, troughs = [], []
    if f.size == 0:
        return Cycles(np.array(peaks, int), np.array(troughs, int), -1)
    fmax = float(np.max(f))
    floor = min_peak_fraction * fmax if fmax > 0 else math.inf
    min_drop = min_drop_fraction * max(fmax, 0.0)
    rising, ipeak, itrough = True, 0, 0
    for i in range(f.size):
        if rising:
            if f[i] > f[ipeak]:
                ipeak = i
            elif f[ipeak] >= floor and np.all(f[i:i + persist] < min((1.0 - drop_fraction) * f[ipeak],
                                                                     f[ipeak] - min_drop)):
                peaks.append(ipeak)
                rising, itrough = False, i
        else:
            if f[i] < f[itrough]:
                itrough = i
            elif f[i] > f[itrough] + rise_fraction * drop_fraction * f[peaks[-1]]:
                troughs.append(itrough)
                rising, ipeak = True, i
    if not rising:
        troughs.append(itrough)
    open_peak = ipeak if rising and f[ipeak] >= floor and (not peaks or ipeak > peaks[-1]) else -1
    return Cycles(np.array(peaks, int), np.array(troughs, int), int(open_peak))


def mean_over(displacement, values, start=0.0):
    """Displacement-weighted mean of `values` where displacement >= start (a time mean at constant speed)."""
    d = np.asarray(displacement, dtype=float)
    v = np.asarray(values, dtype=float)
    keep = d >= start
    if keep.sum() < 2:
        return float(v[keep].mean()) if keep.any() else math.nan
    d, v = d[keep], v[keep]
    span = d[-1] - d[0]
    if span <= 0:
        return float(v.mean())
    return float(np.trapezoid(v, d) / span)


def fbar_max(force, drop_fraction=0.3):
    """Mean of the cycle peaks (the paper's F-bar-max); falls back to the largest value if no cycle closed."""
    cyc = detect_cycles(force, drop_fraction)
    f = np.asarray(force, dtype=float)
    if cyc.count == 0:
        return (float(f.max()) if f.size else math.nan), cyc
    return float(f[cyc.peaks].mean()), cyc


def indentation_fmax(force, drop_fraction=0.3, chip_volume=None, min_chip_volume=0.0, chip_index=None,
                     solver_sees_chips=False):
    """Largest force before the first chip; the whole maximum if no chip separated.

    The first chip, in order of preference:
    - `chip_volume` (the solver's detached-chip volume per sample): the first sample where it has grown by
      at least `min_chip_volume` (and by something);
    - `chip_index`: the sample at which the solver saw the chip separate (a detached body); with
      `solver_sees_chips` and no index, the solver saw no chip;
    - otherwise the first major force drop (detect_cycles), the lab's proxy, which at coarse resolution
      also fires when the rock under the tip crushes.
    F-max is the largest force up to the first chip. Returns (fmax, index of the peak, chipped flag).
    """
    f = np.asarray(force, dtype=float)
    if f.size == 0:
        return math.nan, -1, False
    if chip_volume is not None:
        grown = np.asarray(chip_volume, dtype=float) - float(np.asarray(chip_volume, dtype=float)[0])
        chip = np.nonzero((grown >= min_chip_volume) & (grown > 0.0))[0]
        chip_index = int(chip[0]) if chip.size else None
        solver_sees_chips = True
    if chip_index is not None and 0 <= chip_index < f.size:
        i = int(np.argmax(f[:chip_index + 1]))
        return float(f[i]), i, True
    if solver_sees_chips:
        i = int(np.argmax(f))
        return float(f[i]), i, False
    cyc = detect_cycles(f, drop_fraction)
    if cyc.count:
        i = int(cyc.peaks[0])
        return float(f[i]), i, True
    i = int(np.argmax(f))
    return float(f[i]), i, False


def summarize_linear_cut(history, steady_from, drop_fraction=0.3, energy_transfer_ratio=0.8,
                         cutting_power_kw=200.0):
    """The result.json metrics of a linear cut, in user units.

    SE follows Eq. 5 with the steady-stage mean cutting force and the whole travel l; `se_work_kwh_m3`
    uses the work actually done (integral of Fc over the travel) instead, which is what an energy
    balance would give: the two differ by how much the engagement stage departs from the steady mean.
    """
    d = np.asarray(history.displacement, dtype=float)
    fc = np.asarray(history.force_cutting, dtype=float)
    fmax, cyc = fbar_max(fc, drop_fraction)
    fmean = mean_over(d, fc, steady_from)
    travel = float(d[-1]) if d.size else 0.0
    volume = float(np.asarray(history.cut_volume, dtype=float)[-1]) if d.size else 0.0
    se = units.specific_energy_kwh_m3(fmean, travel, volume)
    work = float(np.trapezoid(fc, d)) if d.size > 1 else 0.0
    se_work = work / volume / units.KWH_M3 if volume > 0 else math.inf
    return {
        "fmax_kn": fmax / units.KN,
        "fpeak_kn": float(fc.max()) / units.KN if fc.size else math.nan,
        "fmean_kn": fmean / units.KN,
        "fnormal_mean_kn": mean_over(d, history.force_normal, steady_from) / units.KN,
        "fside_mean_kn": mean_over(d, history.force_side, steady_from) / units.KN,
        "n_cycles": cyc.count,
        "travel_mm": travel / units.MM,
        "volume_cm3": volume / units.CM3,
        "se_kwh_m3": se,
        "se_work_kwh_m3": se_work,
        "icr_m3_h": units.icr_m3_h(se, energy_transfer_ratio, cutting_power_kw),
        "volume_r2": volume_linearity(d, history.cut_volume, steady_from),
    }


def summarize_indentation(history, drop_fraction=0.3, min_chip_volume=0.0):
    """The result.json metrics of an indentation test; the chip rule used is named in `chip_rule`."""
    d = np.asarray(history.displacement, dtype=float)
    fa = np.asarray(history.force_cutting, dtype=float)
    chips = getattr(history, "chip_volume", None)
    info = getattr(history, "info", None) or {}
    chip_at = info.get("chip_at")
    chip_index = int(np.searchsorted(d, chip_at, side="right") - 1) if chip_at is not None and d.size else None
    fmax, i, chipped = indentation_fmax(fa, drop_fraction, chips, min_chip_volume, chip_index, "chip_at" in info)
    rule = "chip volume" if chips is not None else "solver chip" if "chip_at" in info else "force drop"
    volume = float(np.asarray(history.cut_volume, dtype=float)[-1]) if d.size else 0.0
    depth = float(d[i]) if i >= 0 else math.nan
    work = float(np.trapezoid(fa, d)) if d.size > 1 else 0.0
    se = work / volume / units.KWH_M3 if volume > 0 else math.inf
    out = {
        "fmax_kn": fmax / units.KN,
        "fpeak_kn": float(fa.max()) / units.KN if fa.size else math.nan,
        "fmean_kn": mean_over(d, fa) / units.KN,
        "fnormal_mean_kn": mean_over(d, history.force_normal) / units.KN,
        "fside_mean_kn": mean_over(d, history.force_side) / units.KN,
        "chipped": bool(chipped),
        "chip_rule": rule,
        "depth_at_fmax_mm": depth / units.MM,
        "volume_cm3": volume / units.CM3,
        "se_kwh_m3": se,                # indentation: work / chip volume (no Eq. 5 travel)
        "icr_m3_h": math.nan,
    }
    if chips is not None and d.size:
        out["chip_volume_cm3"] = float(np.asarray(chips, dtype=float)[-1]) / units.CM3
    return out


def volume_linearity(displacement, volume, start=0.0):
    """R^2 of a straight-line fit of cut volume against displacement over the steady stage."""
    d = np.asarray(displacement, dtype=float)
    v = np.asarray(volume, dtype=float)
    keep = d >= start
    if keep.sum() < 3 or np.ptp(v[keep]) == 0:
        return math.nan
    slope, icpt = np.polyfit(d[keep], v[keep], 1)
    res = v[keep] - (slope * d[keep] + icpt)
    tot = v[keep] - v[keep].mean()
    return float(1.0 - np.sum(res ** 2) / np.sum(tot ** 2))
