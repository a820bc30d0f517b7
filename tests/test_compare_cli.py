"""The rockcut command line: the study job, its JSON, and one-line errors."""
import json
import subprocess
import sys

from conftest import ROOT, STUDY


def rockcut(*args, cwd=ROOT):
    return subprocess.run([sys.executable, "-m", "compare.cli", *args], cwd=cwd, capture_output=True, text=True,
                          timeout=120)


def test_study_writes_json(tmp_path):
    out = tmp_path / "out.json"
    r = rockcut("study", str(STUDY), "--json", str(out))
    assert r.returncode == 0, r.stderr
    rows = json.loads(out.read_text())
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
    assert r.returncode == 0 and "study" in r.stdout and "calibrate" in r.stdout and "run" in r.stdout
    for cmd in ("study", "calibrate", "run"):
        r = rockcut(cmd, "--help")
        assert r.returncode == 0 and "usage" in r.stdout


def test_sigterm_stops_a_run_like_ctrl_c(tmp_path):
    """A run sent SIGTERM exits through the KeyboardInterrupt path (one line, status 130), never a traceback."""
    code = ("import os, signal, sys, time\n"
            "from compare import cli\n"
            "cli._interrupt_on_signals()\n"
            "try:\n"
            "    os.kill(os.getpid(), signal.SIGTERM)\n"
            "    time.sleep(5)\n"
            "except KeyboardInterrupt:\n"
            "    sys.exit(130)\n")
    r = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True, timeout=60)
    assert r.returncode == 130, r.stderr
