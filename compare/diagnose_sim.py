"""The simulations a diagnosis needs, every one through compare/batch.py (Dask, cached by input hash), and the
emulator that carries them to every row.

- Baseline: all mechanisms off, so a prediction depends only on the layer (and the seed): one run per layer and
  seed. A stochastic solver (demcut) is repeated over `repeats` seeds; the seeds' scatter of log F is carried
  into the per-layer misfit's interval.
- A mechanism's grid: for each layer, a few levels of the mechanism's feature (all the levels of the rows when
  they are few, else levels spread over their range) x a theta grid fixed in advance per mechanism
  (THETA_GRID), at the first seed. The grid does not depend on which rows are in a fold, so the
  cross-validation and the gain's permutations reuse it without a run.
- A mechanism whose geometry the run's seed draws (joints: where the planes fall) is simulated at
  POSITIONS seeds per grid point, each against the baseline at the same seed, and the grid holds the mean of
  log F over them: the measured rows come from specimens whose joints fall where they fall, so what the
  data can show is the effect of the spacing averaged over positions, not one position's.
- Emulator: log F interpolated in theta, then in the feature: shape-preserving piecewise cubic (PCHIP) through
  3 or more points, linear through 2. The mechanism's effect on a row
  is delta = log F(theta, feature) - log F(baseline, first seed): a common-random-numbers ratio that holds the
  seed's noise out of it. Rows where the mechanism is off (no joint spacing given: intact; no loading rate: the
  reference rate) keep delta = 0.
"""
from __future__ import annotations

import dataclasses
import math

import numpy as np

from . import batch
from .errors import RockcutError
from .inputs import MECHANISMS, SATURATION

# the theta values simulated per mechanism (user units), fixed in advance: the declared range's ends and the
# default or a middle value; wear's response log(r + D) is curved at small D, hence a fourth, small value
THETA_GRID = {"confinement": (None,), "moisture": (0.0, 1.5, 3.0), "joints": (0.0, 30.0, 60.0),
              "wear": (0.0, 1.0, 3.0, 10.0), "rate": (0.0, 0.15, 0.3)}
GRID_RUNS_PER_LAYER = 12         # levels x thetas at most, per layer
POSITIONAL = {"joints"}          # mechanisms whose geometry the seed draws
POSITIONS = 4                    # seeds (joint positions) per grid point of a positional mechanism
FINE = 241                       # theta values the emulator is evaluated at for the fit


def mechanism_on(column, raw):
    """Whether the mechanism runs for a row: joints need a spacing, rate a loading rate."""
    if column == "joint_spacing_mm" or column == "loading_rate_mm_s":
        return raw is not None
    return True


def fine_thetas(mechanism):
    t = MECHANISMS[mechanism].theta
    if t is None:
        return np.array([math.nan])
    return np.linspace(t.low, t.high, FINE)


class Simulator:
    def __init__(self, study, method, fidelity, seed=0, repeats=1, scheduler=None, workers=None, client=None,
                 progress=True):
        self.study, self.method, self.fidelity, self.seed, self.repeats = study, method, fidelity, seed, repeats
        self.scheduler, self.workers, self.client, self.progress = scheduler, workers, client, progress
        self._own = False
        self.counts = {"baseline": 0, "extension": 0, "check": 0, "cached": 0, "calibrations": 0}
        self.grids = {}

    def close(self):
        if self._own and self.client is not None:
            cluster = getattr(self.client, "cluster", None)
            self.client.close()
            if cluster is not None:
                cluster.close()
            self.client, self._own = None, False

    def _job(self, layer, seed, conditions=None, mechanisms=None):
        return batch.Job.make("run", self.study.folder, layer, self.method, "indentation", self.fidelity, seed=seed,
                              conditions=conditions, mechanisms=mechanisms, model=self.study.model_overrides)

    def run(self, jobs, role):
        """fmax_kn of each job (a failed run is a one-line error naming it; an interrupt stops, resumable)."""
        if not jobs:
            return []
        if self.client is None and any(batch.cached(batch.job_key(j, self.study)) is None for j in jobs):
            self.client = batch.connect(self.scheduler, self.workers)
            self._own = True
        entries, stats = batch.run_batch(jobs, client=self.client, progress=self.progress, label=f"diagnose {role}")
        if stats["interrupted"]:
            raise KeyboardInterrupt
        self.counts[role] += stats["runs"]
        self.counts["cached"] += stats["cached"]
        self.counts["calibrations"] += stats["calibrations"]
        out = []
        for e in entries:
            if e["result"] is None:
                raise RockcutError(f"diagnose: the {role} run {e['job'].label} failed: {e['error'] or 'no result'}")
            f = e["result"].get("fmax_kn")
            if not (isinstance(f, (int, float)) and f > 0 and math.isfinite(f)):
                raise RockcutError(f"diagnose: the {role} run {e['job'].label} gave F-max {f!r}: no log residual "
                                   "can be formed (a run that never loads the pick?)")
            out.append(float(f))
        return out

    # ----------------------------------------------------------------------------------------- baseline
    def baseline(self, layers):
        seeds = [self.seed + i for i in range(self.repeats)]
        jobs = [self._job(lay, s) for lay in layers for s in seeds]
        f = np.array(self.run(jobs, "baseline")).reshape(len(layers), len(seeds))
        out = {}
        for lay, fk in zip(layers, f):
            lg = np.log(fk)
            var = float(lg.var(ddof=1) / lg.size) if lg.size > 1 else 0.0
            out[lay] = {"fmax_kn": fk.tolist(), "log_mean": float(lg.mean()), "log_first_seed": float(lg[0]),
                        "var_log_mean": var, "seeds": seeds}
        return out

    # ------------------------------------------------------------------------------------ mechanism grid
    def node_conditions(self, col, layer_rows, x):
        """The conditions of a simulated level: the mechanism's columns, from a row at that level."""
        name = col.name
        idx = [i for i in layer_rows if col.x[i] == x]
        rep = idx[0]
        if name == "water_state":
            state = next(w for w, s in SATURATION.items() if s == x)
            return {"water_state": state}
        if name == "confining_stress_mpa":
            return {name: float(x)}
        if name == "tip_radius_mm":
            return {name: float(x)}
        if name == "loading_rate_mm_s":
            return {name: float(col.raw[rep])}
        if name == "joint_spacing_mm":
            cond = {name: float(col.raw[rep])}
            for extra in ("joint_dip_deg", "joint_strike_deg"):
                vals = [self._rows[i].conditions.get(extra) for i in layer_rows]
                vals = [v for v in vals if v is not None]
                if vals:
                    cond[extra] = max(set(vals), key=vals.count)   # the most common orientation of the layer
            return cond
        raise KeyError(name)

    def grid(self, col, specimens, base):
        """The mechanism's simulated grid for column `col` (cached per column)."""
        if col.name in self.grids:
            return self.grids[col.name]
        self._rows = specimens
        mech = col.mechanism
        thetas = THETA_GRID[mech]
        layers = np.array([s.layer for s in specimens])
        per_layer, jobs, where = {}, [], []
        max_nodes = max(2, GRID_RUNS_PER_LAYER // len(thetas))
        for lay in dict.fromkeys(layers):
            rows = [i for i in np.flatnonzero(layers == lay) if mechanism_on(col.name, col.raw[i])]
            if not rows:
                continue
            levels = np.unique(col.x[rows])
            if levels.size > max_nodes:
                levels = levels[np.unique(np.round(np.linspace(0, levels.size - 1, max_nodes)).astype(int))]
            per_layer[lay] = {"nodes": levels, "thetas": thetas, "rows": rows,
                              "conditions": [self.node_conditions(col, rows, x) for x in levels]}
            for k, cond in enumerate(per_layer[lay]["conditions"]):
                for j, th in enumerate(thetas):
                    jobs.append(self._job(lay, self.seed, cond, {mech: th}))
                    where.append((lay, k, j))
        seeds = self.grid_seeds(mech)
        jobs = [dataclasses.replace(j, seed=s) for j in jobs for s in seeds]
        base_jobs = [self._job(lay, s) for lay in per_layer for s in seeds[1:]]   # the first seed's is `base`
        f = np.array(self.run(jobs + base_jobs, "extension"))
        base_f = f[len(jobs):].reshape(len(per_layer), len(seeds) - 1)
        f = f[:len(jobs)].reshape(-1, len(seeds))
        # each seed's run against the baseline at the same seed, averaged in log: log_f holds the first
        # seed's baseline plus the mean paired effect, so that delta = log_f - base_log is that mean
        pair = {lay: np.concatenate([[base[lay]["log_first_seed"]], np.log(base_f[i])])
                for i, lay in enumerate(per_layer)}
        for lay, g in per_layer.items():
            g["log_f"] = np.full((len(g["nodes"]), len(thetas)), math.nan)
            g["seeds"], g["pair"] = seeds, pair[lay]
        for (lay, k, j), v in zip(where, f):
            per_layer[lay]["log_f"][k, j] = pair[lay][0] + float(np.mean(np.log(v) - pair[lay]))
        grid = Grid(col, mech, per_layer, {lay: b["log_first_seed"] for lay, b in base.items()})
        self.grids[col.name] = grid
        return grid

    def grid_seeds(self, mechanism):
        return [self.seed + i for i in range(POSITIONS if mechanism in POSITIONAL else 1)]

    def check(self, grid, theta, specimens, n=2):
        """A few runs at the fitted theta: the emulator's error there (log F simulated - interpolated)."""
        col = grid.col
        lay = next(iter(grid.per_layer))
        g = grid.per_layer[lay]
        levels = np.unique(col.x[g["rows"]])
        off_node = [x for x in levels if not np.any(np.isclose(x, g["nodes"]))]
        d = [abs(grid.delta_at(lay, x, theta)) for x in levels]
        picks = [levels[int(np.argmax(d))]]
        if off_node:
            picks.append(off_node[len(off_node) // 2])
        elif levels.size > 2:
            picks.append(levels[levels.size // 2])
        picks = list(dict.fromkeys(picks))[:n]
        th = None if theta is None or math.isnan(theta) else float(f"{theta:.4g}")
        if th is None and not off_node:
            return []                                   # no theta and every level simulated: nothing to check
        self._rows = specimens
        seeds = g.get("seeds", [self.seed])
        jobs = [self._job(lay, s, self.node_conditions(col, g["rows"], x), {grid.mechanism: th})
                for x in picks for s in seeds]
        f = np.array(self.run(jobs, "check")).reshape(len(picks), len(seeds))
        pair = g.get("pair", np.array([grid.base_log[lay]]))
        out = []
        for x, v in zip(picks, f):
            emu = grid.base_log[lay] + grid.delta_at(lay, x, th)
            sim_log = grid.base_log[lay] + float(np.mean(np.log(v) - pair))    # the same position average
            out.append({"layer": lay, "feature": float(x), "theta": th, "simulated_kn": math.exp(sim_log),
                        "emulated_kn": math.exp(emu), "log_error": sim_log - emu, "seeds": len(seeds)})
        return out


def interp(x, nodes, values):
    """Shape-preserving piecewise-cubic (PCHIP) interpolation through 3 or more nodes, linear through 2, the
    nodes' value for 1; clamped to the nodes' range."""
    nodes = np.asarray(nodes, dtype=float)
    values = np.asarray(values, dtype=float)
    x = np.clip(np.asarray(x, dtype=float), nodes.min(), nodes.max())
    tail = (1,) * (values.ndim - 1)
    if nodes.size == 1:
        return np.broadcast_to(values[0], x.shape + values.shape[1:]).copy()
    if nodes.size == 2:
        w = ((x - nodes[0]) / (nodes[1] - nodes[0])).reshape(x.shape + tail)
        return values[0] + w * (values[1] - values[0])
    from scipy.interpolate import PchipInterpolator
    return PchipInterpolator(nodes, values, axis=0)(x)


class Grid:
    def __init__(self, col, mechanism, per_layer, base_log):
        self.col, self.mechanism, self.per_layer, self.base_log = col, mechanism, per_layer, base_log

    @property
    def n_runs(self):
        return sum(g["log_f"].size for g in self.per_layer.values())

    def delta_at(self, layer, x, theta):
        g = self.per_layer[layer]
        th = np.array([t if t is not None else math.nan for t in g["thetas"]], dtype=float)
        at_nodes = g["log_f"][:, 0] if th.size == 1 else np.array([interp(theta, th, row) for row in g["log_f"]])
        return float(interp(x, g["nodes"], at_nodes) - self.base_log[layer])

    def matrix(self, layers, thetas):
        """delta for every row and each theta of `thetas`: (n rows, len(thetas)); 0 where the mechanism is off."""
        n = len(layers)
        D = np.zeros((n, len(thetas)))
        for lay, g in self.per_layer.items():
            th = np.array([t if t is not None else math.nan for t in g["thetas"]], dtype=float)
            if th.size == 1:
                at = np.repeat(g["log_f"][:, :1], len(thetas), axis=1)
            else:
                at = np.vstack([interp(thetas, th, row) for row in g["log_f"]])      # (nodes, T)
            rows = np.asarray(g["rows"])
            D[rows] = interp(self.col.x[rows], g["nodes"], at) - self.base_log[lay]
        return D

    def loo_error(self):
        """Interpolation error at interior grid points left out (levels and thetas), linearly between their
        neighbours: a conservative emulator check that costs no run."""
        errs = []
        for g in self.per_layer.values():
            V, xs = g["log_f"], g["nodes"]
            th = np.array([t if t is not None else math.nan for t in g["thetas"]], dtype=float)
            for k in range(1, len(xs) - 1):
                for j in range(V.shape[1]):
                    w = (xs[k] - xs[k - 1]) / (xs[k + 1] - xs[k - 1])
                    errs.append(V[k, j] - ((1 - w) * V[k - 1, j] + w * V[k + 1, j]))
            if th.size > 2:
                for j in range(1, th.size - 1):
                    w = (th[j] - th[j - 1]) / (th[j + 1] - th[j - 1])
                    errs.extend(V[:, j] - ((1 - w) * V[:, j - 1] + w * V[:, j + 1]))
        return float(np.sqrt(np.mean(np.square(errs)))) if errs else 0.0

    def record(self):
        return {lay: {"levels": [float(x) for x in g["nodes"]], "thetas": list(g["thetas"]),
                      "conditions": g["conditions"], "fmax_kn": np.exp(g["log_f"]).tolist()}
                for lay, g in self.per_layer.items()}
