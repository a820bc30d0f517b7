"""The rockcut command line: the study job, its JSON, and one-line errors."""
import json
import os
import subprocess
import sys

import pytest

from conftest import ROOT, STUDY


def rockcut(*args, cwd=ROOT):
    return subprocess.run([sys.executable, "-m", "compare.cli", *args], cwd=cwd, capture_output=True, text=True,
                          timeout=120)


def test_study_writes_json(tmp_path):
    out = tmp_path / "out.json"
    r = rockcut("study", str(STUDY), "--json", str(out))
    assert r.returncode == 0, r.stderr
    data = json.loads(out.read_text())
    rows = data["layers"]
    assert data["provenance"]["rockcut_version"] and data["provenance"]["command_line"]
    assert [row["layer"] for row in rows] == ["bU", "b", "bD", "a", "aD"]
    for row in rows:
        for key in ("layer", "ucs_mpa", "bts_mpa", "fmax_kn", "fmax_ci95_kn", "class", "class_strict"):
            assert key in row
        assert row["class"] in ("easy", "middle", "difficult")
        lo, hi = row["fmax_ci95_kn"]
        assert lo < row["fmax_kn"] < hi
    assert "b: Eq. 5" in r.stdout and "10.58" in r.stdout


def test_wrong_arguments_give_one_line_and_nonzero():
    cases = [
        ("study",),                                                     # missing STUDY
        ("study", "no/such/folder"),
        ("frobnicate",),
        ("run", str(STUDY), "--layer", "b", "--method", "xyz", "--test", "indentation", "--out", "x"),
        ("run", str(STUDY), "--layer", "b", "--method", "dem", "--test", "indentation", "--out", "x",
         "--velocity", "-1"),
        ("run", str(STUDY), "--layer", "nope", "--method", "dem", "--test", "linear_cut", "--out", "x"),
    ]
    for args in cases:
        r = rockcut(*args)
        assert r.returncode != 0, args
        assert "Traceback" not in r.stderr, args
        assert len(r.stderr.strip().splitlines()) == 1, (args, r.stderr)


def test_help_says_what_each_command_does():
    r = rockcut("--help")
    assert r.returncode == 0
    for cmd in ("study", "calibrate", "compare", "run", "lab", "mechanisms"):
        assert cmd in r.stdout, cmd
    # each command's help carries its own description and its own options, not only a usage line
    expect = {"study": ("measured F-bar-max", "--json"),
              "calibrate": ("virtual UCS and Brazilian", "--method", "--with", "--mechanism"),
              "run": ("--resume continues it", "--velocity", "--elastic", "--with", "--mechanism"),
              "compare": ("against the other method", "--methods"),
              "lab": ("triaxial", "--test", "--with", "--mechanism"),
              "mechanisms": ("condition columns it reads", "--json")}
    for cmd, words in expect.items():
        r = rockcut(cmd, "--help")
        text = " ".join(r.stdout.split())
        assert r.returncode == 0, cmd
        for w in words:
            assert w in text, (cmd, w)


def _run_script(tmp_path, body):
    """A script that runs compare.cli.main with the stand-in solver as 'dem'."""
    code = ("import os, signal, sys, time\n"
            f"sys.path.insert(0, {str(ROOT / 'tests')!r})\n"
            "import fake_solver\n"
            "from compare import cli, runner\n"
            "runner.METHODS['dem'] = 'fake_solver'\n" + body)
    env = {**os.environ, "ROCKCUT_CACHE": str(tmp_path / "cache")}
    return subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True, timeout=120,
                          env=env)


SIGNAL_DURING_RUN = """
original = fake_solver.run_indentation
def run(*args, **kwargs):
    try:
        os.kill(os.getpid(), signal.{sig})
        time.sleep(10)
    except KeyboardInterrupt:
        res = original(*args, **kwargs)
        res.interrupted = True
        return res
    raise SystemExit('the signal did not interrupt the run')
fake_solver.run_indentation = run
sys.exit(cli.main(['run', {study!r}, '--layer', 'b', '--method', 'dem', '--test', 'indentation',
                   '--out', {out!r}]))
"""


@pytest.mark.parametrize("sig,status", [("SIGTERM", 143), ("SIGINT", 130)])
def test_a_signal_stops_a_run_with_the_shells_status(tmp_path, sig, status):
    """SIGTERM and SIGINT during a run go through the solver's interrupt path: the partial result is written
    (marked interrupted) and `rockcut run` exits 128 + the signal's number, never 0 and never a traceback."""
    out = tmp_path / "run"
    r = _run_script(tmp_path, SIGNAL_DURING_RUN.format(sig=sig, study=str(STUDY), out=str(out)))
    assert r.returncode == status, r.stderr
    assert "Traceback" not in r.stderr
    assert f"interrupted by {sig}" in r.stderr
    assert json.loads((out / "result.json").read_text())["interrupted"] is True


def test_compare_stops_as_a_whole_when_a_run_is_interrupted(tmp_path):
    """Ctrl-C in the first sub-run of `rockcut compare` stops the whole comparison: no further runs, and
    reconcile.json says it is partial."""
    out = tmp_path / "cmp"
    body = SIGNAL_DURING_RUN.format(sig="SIGINT", study=str(STUDY), out=str(out)).replace(
        "sys.exit(cli.main(['run'", "calls = []\noriginal_cut = fake_solver.run_linear_cut\n"
        "fake_solver.run_linear_cut = lambda *a, **k: calls.append(1) or original_cut(*a, **k)\n"
        "sys.exit(cli.main(['compare'").replace("'--method', 'dem', '--test', 'indentation',",
                                                "'--methods', 'dem', '--tests', 'indentation,linear_cut',")
    r = _run_script(tmp_path, body)
    assert r.returncode == 130, r.stderr
    report = json.loads((out / "reconcile.json").read_text())
    assert report["interrupted"] is True and "indentation was interrupted" in report["partial"]
    assert "linear_cut" not in report["methods"]["dem"]
