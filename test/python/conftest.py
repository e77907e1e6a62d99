"""Fixtures of the Python suite: the built module and CLI, and one synthetic recording with the
CLI's `auto` and `human` outputs on it, made once per session.

Run from the repository root (scripts/test does it):
    PYTHONPATH=build/python /usr/bin/python3 -m pytest test/python
TRAILPATCH_BIN names the CLI's folder (default build/bin beside this checkout).
"""
import json
import os
import pathlib
import subprocess

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
BIN = pathlib.Path(os.environ.get("TRAILPATCH_BIN", ROOT / "build" / "bin")) / "trailpatch"
FRAMES = 30  # The example's 30 frames; ~0.1 s each to generate.


def run_cli(*args, check=True):
    """Runs the CLI; returns the CompletedProcess (text)."""
    if not BIN.exists():
        pytest.fail(f"the CLI is not built: {BIN} (run scripts/build)")
    return subprocess.run([str(BIN), *map(str, args)], capture_output=True, text=True,
                          check=check)


def cli_error(*args):
    """The CLI's one-line error message (without 'error: '), asserting it failed with status 2."""
    r = run_cli(*args, check=False)
    assert r.returncode == 2, (r.returncode, r.stdout, r.stderr)
    line = r.stderr.strip().splitlines()[-1]
    assert line.startswith("error: "), r.stderr
    return line[len("error: "):]


@pytest.fixture(scope="session")
def work(tmp_path_factory):
    return tmp_path_factory.mktemp("trailpatch-python")


@pytest.fixture(scope="session")
def recording(work):
    out = work / "trail"
    run_cli("synth", "--out", out, "--frames", FRAMES, "--seed", 5, "--threads", 2)
    return out


@pytest.fixture(scope="session")
def auto_output(work, recording):
    """`trailpatch auto` on every frame, default options: (path, parsed JSON)."""
    out = work / "P.json"
    run_cli("auto", "--recording", recording, "--out", out, "--threads", 2)
    return out, json.loads(out.read_text())


@pytest.fixture(scope="session")
def human_output(work, recording):
    out = work / "H.json"
    run_cli("human", "--recording", recording, "--annotations",
            recording / "annotations" / "footsteps.json", "--out", out, "--threads", 2)
    return out, json.loads(out.read_text())
