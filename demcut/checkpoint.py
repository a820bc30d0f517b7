"""Checkpoint: the whole simulation state (bond/damage state, shear histories, pick position) and
the history recorded so far, in one npz; resume continues the same physics. A checkpoint binds to
the mechanisms of its run (meta["mechanisms"]): resuming it with others is an error."""
import json
from pathlib import Path

import numpy as np


def save(path, sim, history, meta):
    d = {"sim_" + k: np.asarray(v) for k, v in sim.state().items()}
    for k, v in history.items():
        d["hist_" + k] = np.asarray(v)
    d["meta"] = np.frombuffer(json.dumps(meta).encode(), np.uint8)
    tmp = Path(str(path) + ".tmp.npz")
    np.savez(tmp, **d)
    tmp.replace(path)


def load(path):
    z = np.load(path)
    state = {k[4:]: z[k] for k in z.files if k.startswith("sim_")}
    hist = {k[5:]: list(z[k]) for k in z.files if k.startswith("hist_")}
    meta = json.loads(bytes(z["meta"]).decode())
    return state, hist, meta


def check_mechanisms(meta, mechanisms):
    """ValueError (one line) if the checkpoint's mechanisms are not the ones given (both as
    mechanisms.describe dicts; a checkpoint without the key was written with none)."""
    had = json.dumps(meta.get("mechanisms", {}), sort_keys=True)
    now = json.dumps(mechanisms, sort_keys=True)
    if had != now:
        raise ValueError(f"checkpoint was written with mechanisms {had}, this run has {now}: resume with the "
                         f"same mechanisms or start afresh")
