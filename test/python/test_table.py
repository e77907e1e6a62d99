"""P.sqlite, the patch table of `trailpatch auto` (issue 17): the same content as P.json, read by
Python, SQL and `report`, and crash safe: a run killed at any moment resumes to the bytes of an
uninterrupted one."""
import json
import random
import signal
import sqlite3
import subprocess
import time

import numpy as np
import pytest

import trailpatch as tp
from conftest import BIN, cli_error, run_cli


@pytest.fixture(scope="session")
def table_output(work, recording):
    out = work / "P.sqlite"
    run_cli("auto", "--recording", recording, "--out", out, "--threads", 2)
    return out


def test_read_auto_of_the_table_is_the_json_bit_for_bit(auto_output, table_output):
    from_json = tp.read_auto(str(auto_output[0]))
    from_table = tp.read_auto(str(table_output))
    assert sorted(from_table) == sorted(from_json)
    for name, a in from_json.items():
        b = from_table[name]
        assert a.dtype == b.dtype, name
        if a.dtype == np.float64:
            # Same bits (NaN where a failed fit has no value).
            assert np.array_equal(np.isnan(a), np.isnan(b)), name
            assert np.array_equal(a[~np.isnan(a)].view(np.int64), b[~np.isnan(b)].view(np.int64)), name
        else:
            assert list(a) == list(b), name


def test_sql_reads_the_table(auto_output, table_output):
    path, p = auto_output
    con = sqlite3.connect(table_output)
    meta = dict(con.execute("SELECT key, value FROM meta"))
    assert json.loads(meta["input"]) == p["input"]
    assert json.loads(meta["options"]) == p["options"]
    assert meta["complete"] == "1"
    patches = [q for f in p["frames"] for q in f.get("patches", [])]
    rows = con.execute("SELECT frame, status, kmin, kmax, don_deg, normal_z FROM patch_view "
                       "ORDER BY frame, seed_index").fetchall()
    assert len(rows) == len(patches)
    for row, q in zip(rows, patches):
        assert row[0] == q["frame"] and row[1] == q["status"] and row[4] == q["don_deg"]
        if "kmin" in q:
            assert (row[2], row[3]) == (q["kmin"], q["kmax"])
            assert row[5] == pytest.approx(q["normal"][2], abs=1e-12)
    valid = con.execute("SELECT count(*) FROM patch_view WHERE status = 'valid'").fetchone()[0]
    assert valid == p["summary"]["valid"]
    frames = con.execute("SELECT count(*) FROM frames WHERE processed = 1").fetchone()[0]
    assert frames == p["summary"]["frames_processed"]


def test_report_reads_the_table_as_the_json(work, human_output, auto_output, table_output):
    from_json, from_table = work / "report_json", work / "report_table"
    for out, auto in ((from_json, auto_output[0]), (from_table, table_output)):
        run_cli("report", "--human", human_output[0], "--auto", auto, "--out", out, "--scene", "off")
    assert (from_table / "table1.json").read_text() == (from_json / "table1.json").read_text()


def _run_killed(cmd, delay):
    """Starts cmd and kills it with SIGKILL after `delay` s: (None, "") when killed, else
    (exit status, stderr)."""
    proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    try:
        _, err = proc.communicate(timeout=delay)
        return proc.returncode, err
    except subprocess.TimeoutExpired:
        proc.send_signal(signal.SIGKILL)
        proc.communicate()
        return None, ""


def test_killed_at_random_moments_resume_gives_the_uninterrupted_bytes(tmp_path, recording,
                                                                      table_output):
    """kill -9 at random moments, then `--resume` (itself killed too) until the run completes:
    the table is the uninterrupted run's, byte for byte."""
    whole = table_output.read_bytes()
    rng = random.Random(20140531)
    # The run's length on this machine, so the kills land inside it.
    start = time.monotonic()
    run_cli("auto", "--recording", recording, "--out", tmp_path / "timing.sqlite", "--threads", 2)
    duration = time.monotonic() - start
    kills = 0
    for attempt in range(4):
        out = tmp_path / f"P{attempt}.sqlite"
        cmd = [str(BIN), "auto", "--recording", str(recording), "--out", str(out), "--threads", "2"]
        for step in range(40):
            resume = out.exists() and step > 0
            rc, err = _run_killed(cmd + (["--resume"] if resume else []), rng.uniform(0.0, duration))
            if rc is None:
                kills += 1
                continue
            # Killed after its last commit, before exiting: the table is complete already.
            assert rc == 0 or "the run is already complete" in err, err
            break
        else:
            pytest.fail("the run never completed")
        assert out.read_bytes() == whole, f"attempt {attempt}"
        assert not (tmp_path / f"P{attempt}.sqlite-journal").exists()
    assert kills >= 4  # The kills did happen.


def test_partial_table_opens_at_its_last_frame(tmp_path, recording, human_output):
    out = tmp_path / "P.sqlite"
    cmd = [str(BIN), "auto", "--recording", str(recording), "--out", str(out), "--threads", "1"]
    proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    # Kill once a few frames are in.
    deadline = time.monotonic() + 60
    while time.monotonic() < deadline:
        if out.exists():
            try:
                con = sqlite3.connect(f"file:{out}?mode=ro", uri=True)
                n = con.execute("SELECT count(*) FROM frames").fetchone()[0]
                con.close()
            except sqlite3.Error:
                n = 0
            if n >= 3:
                break
        time.sleep(0.01)
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    r = subprocess.run([str(BIN), "report", "--human", str(human_output[0]), "--auto", str(out),
                        "--out", str(tmp_path / "r"), "--scene", "off"], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert "the run did not finish" in r.stderr, r.stderr
    cols = tp.read_auto(str(out))
    assert len(cols["frame"]) > 0
    assert cols["frame"].max() < 30


def test_table_errors(tmp_path, recording, auto_output, human_output, table_output):
    assert cli_error("auto", "--recording", recording, "--out", tmp_path / "P.json", "--resume") == \
        "trailpatch auto: --resume needs a table output (--out P.sqlite)"
    assert "HDF5 is not written" in cli_error("auto", "--recording", recording, "--out",
                                               tmp_path / "P.h5")
    # A finished table, or another job's, is refused by --resume with the reason.
    assert cli_error("auto", "--recording", recording, "--out", table_output, "--resume") == \
        f"{table_output}: --resume: the run is already complete"
    partial = tmp_path / "partial.sqlite"
    partial.write_bytes(table_output.read_bytes())
    con = sqlite3.connect(partial)
    con.execute("DELETE FROM meta WHERE key = 'complete'")
    con.commit()
    con.close()
    assert cli_error("auto", "--recording", recording, "--out", partial, "--resume", "--seed", "7") == \
        f"{partial}: meta.options: --resume: the table was made with another set of options than this run's"
    assert cli_error("thresholds", table_output, "--out", tmp_path / "T.json") == \
        f"{table_output}: expected the output of trailpatch human, got a trailpatch auto table"
    bogus = tmp_path / "bogus.sqlite"
    bogus.write_text("not a table")
    assert cli_error("report", "--human", auto_output[0], "--auto", bogus, "--out", tmp_path / "r") \
        .startswith(str(auto_output[0]) + ": tool: expected \"trailpatch human\"")
    assert cli_error("report", "--human", table_output, "--auto", bogus, "--out", tmp_path / "r") \
        == f"{table_output}: expected the output of trailpatch human, got a trailpatch auto table"
    assert cli_error("report", "--human", human_output[0], "--auto", bogus, "--out", tmp_path / "r") \
        == f"{bogus}: not an SQLite table (expected a trailpatch auto table)"
    with pytest.raises(tp.Error, match="not an SQLite table"):
        tp.read_auto(str(bogus))
