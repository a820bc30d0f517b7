"""Both solvers drop their compiled kernels from numba's cache when any of their source files changes.

numba keys a cached kernel on the source of its own file only, so a kernel that inlines a function from another
file keeps the old code after only that file changes (femcut/_kernel_cache.py). The test builds a two-file
package whose kernel inlines a constant from the other file, runs it in a fresh process, changes the other file,
and runs it again.
"""
import os
import subprocess
import sys
import textwrap

import pytest

KERNEL = textwrap.dedent("""
    from numba import njit
    from .law import strength

    @njit(cache=True)
    def peak():
        return strength()
""")
LAW = textwrap.dedent("""
    from numba import njit
    STRENGTH = {value}

    @njit(inline="always", cache=True)
    def strength():
        return STRENGTH
""")
INIT = textwrap.dedent("""
    from pathlib import Path
    from {solver}._kernel_cache import purge_stale
    {call}purge_stale(Path(__file__).parent)
""")


def _run(tmp_path, env):
    out = subprocess.run([sys.executable, "-c", "from toy.kernel import peak; print(peak())"], cwd=tmp_path,
                         env=env, capture_output=True, text=True, check=True)
    return float(out.stdout)


@pytest.mark.parametrize("solver", ["femcut", "demcut"])
@pytest.mark.parametrize("where", ["NUMBA_CACHE_DIR", "in-tree __pycache__"])
def test_a_change_in_an_inlined_file_reaches_the_cached_kernel(solver, where, tmp_path, monkeypatch):
    pkg = tmp_path / "toy"
    pkg.mkdir()
    (pkg / "__init__.py").write_text(INIT.format(solver=solver, call=""))
    (pkg / "kernel.py").write_text(KERNEL)
    (pkg / "law.py").write_text(LAW.format(value="1.0"))
    env = {k: v for k, v in os.environ.items() if k != "NUMBA_CACHE_DIR"}
    env["PYTHONPATH"] = os.pathsep.join([str(tmp_path)] + sys.path)
    if where == "NUMBA_CACHE_DIR":
        env["NUMBA_CACHE_DIR"] = str(tmp_path / "cache")
    assert _run(tmp_path, env) == 1.0
    assert _run(tmp_path, env) == 1.0                       # from the cache
    (pkg / "law.py").write_text(LAW.format(value="2.0"))    # kernel.py is unchanged
    assert _run(tmp_path, env) == 2.0


def test_without_the_purge_numba_keeps_the_stale_kernel(tmp_path):
    """What the purge is for: the same change, with the purge switched off, still runs the old constant (if a
    later numba tracks the files a kernel inlines, this fails, and the purge can go)."""
    pkg = tmp_path / "toy"
    pkg.mkdir()
    (pkg / "__init__.py").write_text(INIT.format(solver="femcut", call="# "))
    (pkg / "kernel.py").write_text(KERNEL)
    (pkg / "law.py").write_text(LAW.format(value="1.0"))
    env = {k: v for k, v in os.environ.items() if k != "NUMBA_CACHE_DIR"}
    env["PYTHONPATH"] = os.pathsep.join([str(tmp_path)] + sys.path)
    env["NUMBA_CACHE_DIR"] = str(tmp_path / "cache")
    assert _run(tmp_path, env) == 1.0
    (pkg / "law.py").write_text(LAW.format(value="2.0"))
    assert _run(tmp_path, env) == 1.0
