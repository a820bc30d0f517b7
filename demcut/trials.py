"""A calibration's finished trials, journalled so that an interrupted calibration resumes.

The search is deterministic: given the same inputs, trial n's material depends only on the results of the
trials before it. The journal (a JSON file) holds, under a key of every input, each finished trial's material
and what its virtual tests gave; a new calibration with the same key replays those results instead of running
the tests again, and so retraces the same path to where it stopped. A journal with another key is ignored.
"""
from __future__ import annotations

import dataclasses
import hashlib
import json
import os
from pathlib import Path
from types import SimpleNamespace


def journal_key(**inputs) -> str:
    def plain(x):
        if dataclasses.is_dataclass(x) and not isinstance(x, type):
            return dataclasses.asdict(x)
        return x
    text = json.dumps({k: plain(v) for k, v in sorted(inputs.items())}, sort_keys=True, default=repr)
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def _plain_material(mat):
    return json.loads(json.dumps(dataclasses.asdict(mat)))


class Journal:
    def __init__(self, path, key):
        self.path = Path(path) if path is not None else None
        self.key = key
        self.trials = []
        if self.path is not None and self.path.is_file():
            try:
                data = json.loads(self.path.read_text())
            except (OSError, ValueError):
                data = {}
            if data.get("key") == key:
                self.trials = list(data.get("trials", []))
        self.replayed = 0

    def recorded(self, iteration, mat):
        """(ucs_result, bts_result) of this trial if the journal has it for this very material, else None."""
        if iteration < len(self.trials) and self.trials[iteration]["material"] == _plain_material(mat):
            t = self.trials[iteration]
            self.replayed += 1
            return SimpleNamespace(**t["ucs"]), SimpleNamespace(**t["bts"])
        return None

    def add(self, iteration, mat, ucs_fields, bts_fields):
        del self.trials[iteration:]
        self.trials.append({"material": _plain_material(mat), "ucs": ucs_fields, "bts": bts_fields})
        if self.path is None:
            return
        tmp = self.path.with_name(f".{self.path.name}.{os.getpid()}.tmp")
        tmp.write_text(json.dumps({"key": self.key, "trials": self.trials}))
        os.replace(tmp, self.path)

    def finish(self):
        """A finished calibration needs no journal."""
        if self.path is not None and self.path.is_file():
            self.path.unlink()
