"""What every JSON the tool writes says about how it was made: versions, the solver's code, the command,
the inputs' hash, when, and on how many threads."""
from __future__ import annotations

import dataclasses
import datetime
import functools
import hashlib
import json
import sys
from importlib import metadata
from pathlib import Path


def rockcut_version():
    try:
        return metadata.version("rockcut")
    except metadata.PackageNotFoundError:
        return "unknown"


@functools.lru_cache(maxsize=None)
def _fingerprint_of(folder):
    h = hashlib.sha256()
    for path in sorted(Path(folder).rglob("*.py")):
        h.update(str(path.relative_to(folder)).encode())
        h.update(path.read_bytes())
    return h.hexdigest()[:16]


def code_fingerprint(module):
    """A hash of the solver package's source: any change to its code changes the key of what it made."""
    file = getattr(module, "__file__", None)
    if not file:
        return "unknown"
    path = Path(file)
    return _fingerprint_of(str(path.parent)) if path.name == "__init__.py" else _fingerprint_of_file(str(path))


@functools.lru_cache(maxsize=None)
def _fingerprint_of_file(file):
    return hashlib.sha256(Path(file).read_bytes()).hexdigest()[:16]


def _plain(x):
    if dataclasses.is_dataclass(x) and not isinstance(x, type):
        return {"__class__": type(x).__name__, **{k: _plain(v) for k, v in dataclasses.asdict(x).items()}}
    if isinstance(x, dict):
        return {str(k): _plain(v) for k, v in sorted(x.items(), key=lambda kv: str(kv[0]))}
    if isinstance(x, (list, tuple)):
        return [_plain(v) for v in x]
    if isinstance(x, float):
        return repr(x)
    return x


def input_hash(**parts):
    """sha256 over everything that changes a result (dataclasses, dicts, numbers, the code fingerprint)."""
    return hashlib.sha256(json.dumps(_plain(parts), sort_keys=True, default=str).encode()).hexdigest()[:16]


def utc_now():
    return datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds")


def threads():
    if "numba" in sys.modules:
        try:
            return int(sys.modules["numba"].get_num_threads())
        except Exception:          # numba present but its threading layer not started
            pass
    return None


def provenance(solver, key, started_utc):
    return {"rockcut_version": rockcut_version(),
            "solver": getattr(solver, "__name__", None), "solver_version": getattr(solver, "__version__", None),
            "solver_code": code_fingerprint(solver) if solver is not None else None,
            "command_line": list(sys.argv), "input_hash": key,
            "started_utc": started_utc, "finished_utc": utc_now(), "threads": threads()}
