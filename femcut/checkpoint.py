"""Checkpoint of an interrupted run: the simulation state, the recorded history, and a key that ties
it to the inputs (a resumed run must continue the same physics, so a checkpoint of other inputs is refused).

The key covers the mechanisms too (`cutting._key_tail`), and the checkpoint stores their repr, so a resume
with other mechanisms is refused with a message that says so."""
from __future__ import annotations

import hashlib
from pathlib import Path

import numpy as np

NAME = "checkpoint.npz"


def inputs_key(*objects) -> str:
    return hashlib.sha256(repr(objects).encode()).hexdigest()[:16]


def _describe(mechanisms) -> str:
    return ", ".join(repr(m) for m in mechanisms) or "none"


def save(out_dir: Path, key: str, state: dict, history: dict, mechanisms=()) -> Path:
    path = Path(out_dir) / NAME
    tmp = path.with_suffix(".tmp.npz")
    np.savez(tmp, key=np.array(key), mechanisms=np.array(_describe(mechanisms)),
             **{f"s_{k}": v for k, v in state.items()}, **{f"h_{k}": np.asarray(v) for k, v in history.items()})
    tmp.replace(path)
    return path


def load(out_dir: Path, key: str, mechanisms=()):
    path = Path(out_dir) / NAME
    if not path.exists():
        return None
    z = np.load(path)
    if str(z["key"]) != key:
        saved = str(z["mechanisms"]) if "mechanisms" in z.files else "none"
        if saved != _describe(mechanisms):
            raise ValueError(f"{path} was written with mechanisms ({saved}), this run has ({_describe(mechanisms)}); "
                             f"remove it or run without resume")
        raise ValueError(f"{path} was written for other inputs; remove it or run without resume")
    state = {k[2:]: z[k] for k in z.files if k.startswith("s_")}
    history = {k[2:]: z[k] for k in z.files if k.startswith("h_")}
    return state, history
