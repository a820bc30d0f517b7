"""Bad inputs, tried as a new user would: each is a command line on a (copied, altered) study, run as a fresh
process. Every case is classified:
- clean: exit status non-zero, one line on stderr, no traceback (or the expected signal status);
- handled: the input is legitimate after all (a BOM, a ';' delimiter) and the command succeeds;
- TRACEBACK: a Python traceback reached the user;
- LOST: a file that was already written changed (or vanished) although the command was refused;
- WRONG: anything else (a success where an error was due, an unexpected status).
Prints the table and writes benchmarks/results/bad_inputs.json. Uses femcut at smoke fidelity for the cases
that need a finished run; about 2-4 minutes.

    .venv/bin/python benchmarks/bad_inputs.py
"""
import json
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
STUDY = HERE.parent / "cases" / "chuanyandong"
ROCKCUT = [sys.executable, "-m", "compare.cli"]


def sh(args, env=None, cwd=None, timeout=600):
    e = {**os.environ, **(env or {})}
    return subprocess.run(args, capture_output=True, text=True, env=e, cwd=cwd or HERE.parent, timeout=timeout)


def classify(r, expect="error", status=None):
    err = r.stderr.strip()
    if "Traceback" in r.stderr:
        return "TRACEBACK"
    if expect == "ok":
        return "handled" if r.returncode == 0 else "WRONG"
    if status is not None:
        return "clean" if r.returncode == status else "WRONG"
    one_line = len([ln for ln in err.splitlines() if not ln.startswith("warning:")]) == 1
    return "clean" if r.returncode != 0 and one_line else "WRONG"


def study_copy(root, name, file=None, old=None, new=None, raw=None):
    folder = root / name
    shutil.copytree(STUDY, folder)
    if file is not None:
        path = folder / file
        if raw is not None:
            path.write_bytes(raw(path.read_bytes()))
        else:
            text = path.read_text()
            assert old in text, (name, old)
            path.write_text(text.replace(old, new, 1))
    return folder


def main():
    root = Path(tempfile.mkdtemp(prefix="rockcut-bad-"))
    env = {"ROCKCUT_CACHE": str(root / "cache"), "NUMBA_NUM_THREADS": "1"}
    S = str(STUDY)
    run = ["run", S, "--layer", "b", "--method", "fem", "--test", "indentation", "--fidelity", "smoke"]
    cases = []

    def case(name, args, expect="error", status=None, env_extra=None, guard=None, setup=None, cwd=None):
        if setup:
            setup()
        before = {p: p.read_bytes() for p in (guard or [])}
        r = sh(ROCKCUT + args, env={**env, **(env_extra or {})}, cwd=cwd)
        verdict = classify(r, expect, status)
        if guard and any(not p.exists() or p.read_bytes() != b for p, b in before.items()):
            verdict = "LOST"
        cases.append({"case": name, "verdict": verdict, "status": r.returncode,
                      "stderr": r.stderr.strip().splitlines()[-1:] if r.stderr.strip() else []})
        print(f"{verdict:<10} {name:<58} {cases[-1]['stderr'][0][:110] if cases[-1]['stderr'] else ''}", flush=True)

    # --- the command line
    case("no command", [])
    case("unknown command", ["frobnicate"])
    case("study: no such folder", ["study", "no/such/folder"])
    case("run: no --layer", ["run", S, "--method", "fem", "--test", "indentation", "--out", str(root / "x")])
    case("run: unknown method", run[:5] + ["xyz"] + run[6:] + ["--out", str(root / "x")])
    case("run: unknown test", ["run", S, "--layer", "b", "--method", "fem", "--test", "drill", "--out", str(root / "x")])
    case("run: velocity -1", run + ["--out", str(root / "x"), "--velocity", "-1"])
    case("run: velocity abc", run + ["--out", str(root / "x"), "--velocity", "abc"])
    case("run: seed -1", run + ["--out", str(root / "x"), "--seed", "-1"])
    case("run: seed 2^31", run + ["--out", str(root / "x"), "--seed", str(2 ** 31)])
    case("run: fidelity bogus", ["run", S, "--layer", "b", "--method", "fem", "--test", "indentation", "--fidelity",
                                 "ultra", "--out", str(root / "x")])
    case("run: no such layer", ["run", S, "--layer", "zz", "--method", "fem", "--test", "indentation",
                                "--out", str(root / "x")])
    case("run: --with unknown column", run + ["--out", str(root / "x"), "--with", "joint_spacing=30"])
    case("run: --with bad value", run + ["--out", str(root / "x"), "--with", "confining_stress_mpa=-3"])
    case("run: --with bad choice", run + ["--out", str(root / "x"), "--with", "water_state=soaked"])
    case("run: --with without =", run + ["--out", str(root / "x"), "--with", "water_state"])
    case("run: unknown mechanism", run + ["--out", str(root / "x"), "--mechanism", "damping"])
    case("run: theta out of range", run + ["--out", str(root / "x"), "--mechanism", "moisture=9",
                                           "--with", "water_state=saturated"])
    case("run: theta on confinement", run + ["--out", str(root / "x"), "--mechanism", "confinement=2"])
    case("run: mechanism without its condition", run + ["--out", str(root / "x"), "--mechanism", "joints"])
    case("run: --resume with no checkpoint", run + ["--out", str(root / "x"), "--resume"])
    (root / "afile").write_text("x")
    case("run: --out is a file", run + ["--out", str(root / "afile")], guard=[root / "afile"])
    case("lab: unknown test", ["lab", S, "--layer", "b", "--method", "fem", "--test", "shear", "--out", str(root / "x")])
    case("lab: ucs with a confining stress", ["lab", S, "--layer", "b", "--method", "fem", "--test", "ucs",
                                              "--out", str(root / "x"), "--with", "confining_stress_mpa=5"])
    case("lab: confinement mechanism", ["lab", S, "--layer", "b", "--method", "fem", "--test", "triaxial",
                                        "--out", str(root / "x"), "--mechanism", "confinement",
                                        "--with", "confining_stress_mpa=5"])
    case("study: --json to /dev/null", ["study", S, "--json", "/dev/null"])
    case("study: --json into a missing folder", ["study", S, "--json", str(root / "no" / "such" / "out.json")])
    case("NUMBA_NUM_THREADS=0", run + ["--out", str(root / "x")], env_extra={"NUMBA_NUM_THREADS": "0"})
    case("NUMBA_NUM_THREADS=abc", ["mechanisms"], env_extra={"NUMBA_NUM_THREADS": "abc"})
    (root / "full").mkdir()
    (root / "full" / "keep.txt").write_text("mine")
    case("init: into a non-empty folder", ["init", str(root / "full")], guard=[root / "full" / "keep.txt"])
    case("compare: bad --methods", ["compare", S, "--layer", "b", "--methods", "dem,xyz", "--out", str(root / "x")])
    for args, name in ((["--methods", "dem,xyz"], "case script: bad --methods"), (["--seed", "-1"], "case script: seed -1")):
        r = sh([sys.executable, str(STUDY / "walkthrough.py"), *args, "--out", str(root / "x")], env=env)
        verdict = classify(r)
        cases.append({"case": name, "verdict": verdict, "status": r.returncode, "stderr": r.stderr.strip().splitlines()[-1:]})
        print(f"{verdict:<10} {name:<58} {r.stderr.strip()[:110]}", flush=True)

    # --- study files
    def bad_study(name, file=None, old=None, new=None, raw=None, expect="error"):
        folder = study_copy(root, name.replace(" ", "_").replace("/", "_").replace(":", ""), file, old, new, raw)
        case(name, ["study", str(folder)], expect=expect)

    bad_study("layers.toml: a Latin-1 byte", "layers.toml", raw=lambda b: b.replace(b"Dolomitic", b"Dolomitic \xe9", 1))
    bad_study("csv: a cp1252 byte", "indentation.csv", raw=lambda b: b.replace(b"Very dense", b"Very dense \x96", 1))
    bad_study("csv: UTF-8 with a BOM", "indentation.csv", raw=lambda b: b"\xef\xbb\xbf" + b, expect="ok")
    bad_study("csv: ';' delimiter", "indentation.csv",
              raw=lambda b: b"\n".join(ln.replace(b",", b";") for ln in b.split(b"\n") if not ln.startswith(b"#")),
              expect="ok")
    bad_study("csv: tab delimiter", "indentation.csv",
              raw=lambda b: b"\n".join(ln.replace(b",", b"\t") for ln in b.split(b"\n") if not ln.startswith(b"#")),
              expect="ok")
    bad_study("csv: header only", "indentation.csv",
              raw=lambda b: next(ln for ln in b.split(b"\n") if ln.startswith(b"layer,")) + b"\n")
    bad_study("csv: empty file", "indentation.csv", raw=lambda b: b"")
    bad_study("csv: a layer with no specimen rows", "indentation.csv",
              raw=lambda b: b"\n".join(ln for ln in b.split(b"\n") if not ln.startswith(b"aD,")), expect="ok")
    bad_study("csv: a layer with one specimen", "indentation.csv",
              raw=lambda b: b"\n".join(ln for ln in b.split(b"\n") if not ln.startswith((b"a,a-2", b"a,a-3", b"a,a-4",
                                                                                           b"a,a-5"))), expect="ok")
    bad_study("csv: duplicate specimen id", "indentation.csv", "b,b-2,", "b,b-1,")
    bad_study("csv: fmax_kn nan", "indentation.csv", ",2.41\n", ",nan\n")
    bad_study("csv: fmax_kn -1", "indentation.csv", ",2.41\n", ",-1\n")
    bad_study("csv: fmax_kn 1e999", "indentation.csv", ",2.41\n", ",1e999\n")
    bad_study("csv: unknown column", "indentation.csv", ",loading_rate_mm_s,", ",loading_rate_mm_per_s,")
    bad_study("csv: missing column fmax_kn", "indentation.csv", ",fmax_kn", ",fmax")
    bad_study("csv: ragged row", "indentation.csv", ",2.41\n", ",2.41,9\n")
    bad_study("csv: property disagrees with layers.toml", "indentation.csv", "b,b-1,indentation,2.75,21.35",
              "b,b-1,indentation,2.75,99.0")
    bad_study("layers.toml: misspelt publishd_class", "layers.toml", 'published_class = "easy"', 'publishd_class = "easy"')
    bad_study("layers.toml: misspelt published_se_kwh_m", "layers.toml", "published_se_kwh_m3 = 10.00",
              "published_se_kwh_m = 10.00")
    bad_study("layers.toml: misspelt cuting_power_kw", "layers.toml", "cutting_power_kw = 200.0", "cuting_power_kw = 200.0")
    bad_study("layers.toml: TOML syntax error", "layers.toml", "ucs_mpa = 21.35", "ucs_mpa = = 21.35")
    bad_study("layers.toml: ucs_mpa a text", "layers.toml", "ucs_mpa = 21.35", 'ucs_mpa = "abc"')
    bad_study("layers.toml: layer_order mismatch", "layers.toml", 'layer_order = ["bU", "b", "bD", "a", "aD"]',
              'layer_order = ["bU", "b", "bD", "a"]')
    bad_study("setups.toml: resolution_mm 0", "setups.toml", "resolution_mm = 2.0", "resolution_mm = 0.0")
    bad_study("setups.toml: unknown table", "setups.toml", "[roadheader]", "[roadheadr]")
    bad_study("setups.toml: misspelt cuting_power_kw", "setups.toml", "cutting_power_kw = 200.0", "cuting_power_kw = 200.0")
    folder = study_copy(root, "no_setups")
    (folder / "setups.toml").unlink()
    case("setups.toml missing", ["study", str(folder)])
    tilted = study_copy(root, "tilted", "setups.toml", "attack_angle_deg = 0.0", "attack_angle_deg = 15.0")
    case("run: attack_angle_deg 15 in setups.toml", ["run", str(tilted)] + run[2:] + ["--out", str(root / "tilt")])

    # --- nothing already written is lost (a finished femcut smoke run)
    fem_out = root / "fem_run"
    t0 = time.monotonic()
    r = sh(ROCKCUT + run + ["--out", str(fem_out)], env=env)
    print(f"(a finished fem smoke run for the cases below: status {r.returncode}, {time.monotonic() - t0:.0f} s)")
    guard = [p for p in fem_out.iterdir() if p.is_file()]
    case("dem run into a folder holding a finished fem run", ["run", S, "--layer", "b", "--method", "dem", "--test",
                                                              "indentation", "--fidelity", "smoke", "--out", str(fem_out)],
         guard=guard)
    case("fem run, other seed, into that folder", run + ["--out", str(fem_out), "--seed", "4"], guard=guard)
    case("the same run again (nothing to do)", run + ["--out", str(fem_out)], expect="ok", guard=guard)
    case("--resume of a finished run", run + ["--out", str(fem_out), "--resume"], guard=guard)
    target = root / "real.json"
    target.write_text("{}")
    (root / "link.json").symlink_to(target)
    case("study: --json through a symlink", ["study", S, "--json", str(root / "link.json")], expect="ok")
    cases[-1]["verdict"] = cases[-1]["verdict"] if (root / "link.json").is_symlink() and json.loads(
        target.read_text()) else "LOST"
    # an interrupted run: SIGTERM mid-run, then the resume cases
    part = root / "partial"
    p = subprocess.Popen(ROCKCUT + run + ["--out", str(part), "--fidelity", "coarse"], env={**os.environ, **env},
                         cwd=HERE.parent, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    deadline = time.monotonic() + 300
    while time.monotonic() < deadline and not (part / "calibration.json").exists():
        time.sleep(1)
    time.sleep(15)
    p.send_signal(signal.SIGTERM)
    _, err = p.communicate(timeout=300)
    verdict = "TRACEBACK" if "Traceback" in err else ("clean" if p.returncode == 143 and
                                                        (part / "result.json").exists() else "WRONG")
    cases.append({"case": "SIGTERM during a coarse run", "verdict": verdict, "status": p.returncode,
                  "stderr": err.strip().splitlines()[-1:]})
    print(f"{verdict:<10} {'SIGTERM during a coarse run':<58} {err.strip().splitlines()[-1][:110] if err.strip() else ''}")
    if (part / "checkpoint.npz").exists():
        keep = part / "checkpoint.npz"
        case("--resume with another velocity", run[:-1] + ["coarse", "--out", str(part), "--resume", "--velocity", "0.25"],
             guard=[keep])
        good = keep.read_bytes()
        keep.write_bytes(b"garbage")
        case("--resume from a garbage checkpoint", run[:-1] + ["coarse", "--out", str(part), "--resume"])
        keep.write_bytes(good[: len(good) // 2])
        case("--resume from a truncated checkpoint", run[:-1] + ["coarse", "--out", str(part), "--resume"])
        keep.write_bytes(good)
    counts = {}
    for c in cases:
        counts[c["verdict"]] = counts.get(c["verdict"], 0) + 1
    print(f"\n{len(cases)} bad inputs: " + ", ".join(f"{v} {k}" for k, v in sorted(counts.items())))
    (HERE / "results").mkdir(exist_ok=True)
    (HERE / "results" / "bad_inputs.json").write_text(json.dumps({"counts": counts, "cases": cases}, indent=2) + "\n")
    shutil.rmtree(root, ignore_errors=True)


if __name__ == "__main__":
    main()
