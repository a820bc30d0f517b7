"""The report's plots (matplotlib, Agg), each returned as PNG bytes; and history.csv read back.

One function per figure; each takes plain arrays per method, so the figures know nothing of the runs.
"""
from __future__ import annotations

import csv
import io
import math

import numpy as np

COLORS = {"dem": "tab:orange", "fem": "tab:blue"}
NAMES = {"dem": "demcut (DEM)", "fem": "femcut (FEM)"}


def read_history(text):
    """history.csv text -> {column: float array}; an empty or missing history gives {}."""
    if not text:
        return {}
    rows = list(csv.reader(io.StringIO(text)))
    if len(rows) < 2:
        return {}
    head = rows[0]
    data = np.array([[float(x) for x in r] for r in rows[1:] if len(r) == len(head)], dtype=float)
    if data.size == 0:
        return {}
    return {h: data[:, i] for i, h in enumerate(head)}


def _plt():
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    return plt


def _png(fig):
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=96, bbox_inches="tight")
    _plt().close(fig)
    return buf.getvalue()


def linear_fit(x, y, start=0.0):
    """(slope, intercept, R^2) of y against x where x >= start; NaNs when fewer than 3 points or a flat y."""
    x, y = np.asarray(x, float), np.asarray(y, float)
    keep = x >= start
    if keep.sum() < 3 or np.ptp(y[keep]) == 0:
        return math.nan, math.nan, math.nan
    slope, icpt = np.polyfit(x[keep], y[keep], 1)
    res = y[keep] - (slope * x[keep] + icpt)
    tot = y[keep] - y[keep].mean()
    return float(slope), float(icpt), float(1.0 - np.sum(res ** 2) / np.sum(tot ** 2))


def indentation(curves, specimens, mean, ci95, sim_fmax=None):
    """Force against depth per method, with the lab's F-max: the specimens, the mean and its 95 % CI."""
    plt = _plt()
    fig, ax = plt.subplots(figsize=(6.4, 3.8))
    for method, h in curves.items():
        if h:
            ax.plot(h["displacement_mm"], h["fc_kn"], color=COLORS.get(method), label=NAMES.get(method, method))
            if sim_fmax and sim_fmax.get(method) is not None:
                ax.axhline(sim_fmax[method], color=COLORS.get(method), ls=":", lw=1)
    if mean is not None and math.isfinite(mean):
        if ci95 and all(c is not None and math.isfinite(c) for c in ci95):
            ax.axhspan(ci95[0], ci95[1], color="grey", alpha=0.2, label="lab F-max, 95 % CI of the mean")
        ax.axhline(mean, color="black", lw=1.5, label=f"lab F-max mean {mean:.2f} kN")
    for i, f in enumerate(specimens):
        ax.plot([1.0], [f], marker="x", color="black", ls="none", transform=ax.get_yaxis_transform(),
                clip_on=False, label="lab specimens" if i == 0 else None)
    ax.set_xlabel("indentation depth below first contact (mm)")
    ax.set_ylabel("indentation force (kN)")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, loc="upper left")
    return _png(fig)


def cut_forces(histories):
    """Fig. 9 analogue: cutting, normal and side force against travel, one panel per component."""
    plt = _plt()
    fig, axes = plt.subplots(3, 1, figsize=(6.4, 6.0), sharex=True)
    for ax, col, name in zip(axes, ("fc_kn", "fn_kn", "fs_kn"), ("cutting Fc", "normal Fn", "side Fs")):
        for method, h in histories.items():
            if h:
                ax.plot(h["displacement_mm"], h[col], color=COLORS.get(method), lw=0.8, label=NAMES.get(method, method))
        ax.set_ylabel(f"{name} (kN)")
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=7)
    axes[-1].set_xlabel("pick travel (mm)")
    return _png(fig)


def cut_volume(histories, steady_from_mm):
    """Fig. 12 analogue: cut volume against travel with the steady stage's linear fit and its R^2."""
    plt = _plt()
    fig, ax = plt.subplots(figsize=(6.4, 3.6))
    fits = {}
    for method, h in histories.items():
        if not h:
            continue
        d, v = h["displacement_mm"], h["volume_cm3"]
        ax.plot(d, v, color=COLORS.get(method), label=NAMES.get(method, method))
        slope, icpt, r2 = linear_fit(d, v, steady_from_mm)
        fits[method] = {"slope_cm3_per_mm": slope, "intercept_cm3": icpt, "r2": r2}
        if math.isfinite(slope):
            x = np.array([steady_from_mm, d[-1]])
            ax.plot(x, slope * x + icpt, color=COLORS.get(method), ls="--", lw=1,
                    label=f"fit from {steady_from_mm:g} mm: {slope:.4f} cm3/mm, R^2 = {r2:.3f}")
    ax.set_xlabel("pick travel (mm)")
    ax.set_ylabel("cut volume (cm3)")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7)
    return _png(fig), fits


def crack_counts(histories, xlabel="pick travel (mm)"):
    """Tensile and shear crack counts (cumulative) against travel."""
    plt = _plt()
    fig, ax = plt.subplots(figsize=(6.4, 3.4))
    for method, h in histories.items():
        if h:
            ax.plot(h["displacement_mm"], h["cracks_tensile"], color=COLORS.get(method), label=f"{method} tensile")
            ax.plot(h["displacement_mm"], h["cracks_shear"], color=COLORS.get(method), ls="--", label=f"{method} shear")
    ax.set_xlabel(xlabel)
    ax.set_ylabel("cracks (cumulative count)")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7)
    return _png(fig)


def velocity(points):
    """Mean cutting force and cut volume against the pick's speed: {method: [(v m/s, fmean kN, V cm3)]}."""
    plt = _plt()
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(7.2, 3.0))
    for method, pts in points.items():
        pts = sorted(pts)
        if not pts:
            continue
        v = [p[0] for p in pts]
        a1.plot(v, [p[1] for p in pts], "o-", color=COLORS.get(method), label=NAMES.get(method, method))
        a2.plot(v, [p[2] for p in pts], "o-", color=COLORS.get(method))
    for a, lab in ((a1, "mean cutting force (kN)"), (a2, "cut volume (cm3)")):
        a.set_xscale("log")
        a.set_xlabel("pick speed (m/s)")
        a.set_ylabel(lab)
        a.grid(alpha=0.3)
    a1.legend(fontsize=7)
    return _png(fig)
