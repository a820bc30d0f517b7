"""Stale compiled kernels: numba's on-disk cache knows only the file a kernel is written in.

numba keys a cached kernel on the source of its own file. A kernel that inlines or calls functions from other
files (`explicit.advance` runs `damage.update_stress` and `mechanisms.joints.joint_cap`) is loaded from the
cache unchanged after only those files change: the old physics runs, silently. It happened here: a changed
constant in mechanisms/joints.py had no effect on a jointed UCS (10.1 MPa either way) until explicit.py's
cache files were deleted (4.1 MPa). An update of the package that changes only such a file would do the same
to a user's results.

So the package stamps its cache folders with a digest of all its source files, and when the digest changes it
deletes its own compiled kernels there (and nothing else), before any kernel is loaded. numba then compiles
them again, once. The folders are the ones numba's locators would use for each source folder of the package:
`NUMBA_CACHE_DIR`, the in-tree `__pycache__`, or the per-user cache.
"""
from __future__ import annotations

import hashlib
from pathlib import Path

from numba.core import caching

STAMP = "rockcut-kernel-sources.sha256"


def sources_digest(root: Path) -> str:
    h = hashlib.sha256()
    for p in sorted(root.rglob("*.py")):
        h.update(p.relative_to(root).as_posix().encode())
        h.update(b"\0")
        h.update(p.read_bytes())
    return h.hexdigest()


def _cache_folders(root: Path):
    """{cache folder: module names}: for each source folder, the folder of the first of numba's locators that
    serves it, as numba picks it. These locators give every file of a source folder the same cache folder, so
    one file per folder is asked (a locator probes its folder by writing a file; they take a function only for
    its line number)."""
    by_folder = {}
    for py in sorted(root.rglob("*.py")):
        by_folder.setdefault(py.parent, []).append(py)
    out = {}
    for files in by_folder.values():
        for cls in (caching.UserProvidedCacheLocator, caching.InTreeCacheLocator, caching.UserWideCacheLocator):
            loc = cls.from_function(sources_digest, str(files[0]))
            if loc is not None:
                out.setdefault(Path(loc.get_cache_path()), set()).update(f.stem for f in files)
                break
    return out


def purge_stale(root: Path) -> int:
    """Delete the package's compiled kernels from every cache folder whose stamp is not the current digest of
    the package's sources; stamp it. Returns how many files were deleted."""
    root = Path(root)
    digest = sources_digest(root)
    deleted = 0
    for folder, modules in _cache_folders(root).items():
        stamp = folder / STAMP
        try:
            if stamp.read_text() == digest:
                continue
        except OSError:
            pass
        for f in list(folder.glob("*.nb[ic]")):
            if f.name.split(".", 1)[0] in modules:
                f.unlink(missing_ok=True)
                deleted += 1
        try:
            stamp.write_text(digest)
        except OSError:   # a folder numba may not write either: nothing is cached there
            pass
    return deleted
