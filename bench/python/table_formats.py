#!/usr/bin/python3
"""The patch table's format, measured (issue 17): SQLite or HDF5, by size, write and read speed.

Runs `auto` on a synthetic trail with --out P.json and P.sqlite, replicates the table --copies
times with shifted frames (SQL on a copy, no VACUUM: the writer's own file) to ~1M patches and
measures bytes per patch, the write time from Python (SQLite: the C++ writer's schema and a
transaction per frame; HDF5: per-frame appends, plain and gzip 4 + shuffle) and the read time
into NumPy. Targets: <= 150 bytes/patch, 1M patches read in <= 1 s. Medians of --repeats runs,
warm OS cache. Prints a Markdown table and writes WORK/table_formats.json.

    PYTHONPATH=build/python /usr/bin/python3 bench/python/table_formats.py [--copies 50]

h5py and pandas are optional (not in CI): without them, one line says so and their rows are
skipped. The HDF5 files hold what the table holds: the frames (a float64 row each) and read_auto's
patch columns but those it derives (status, kmin, kmax, normal, patch DoNG), strings as int8
codes, integers as int32; the seed index is the position within its frame.
"""
import argparse
import importlib.util
import json
import os
import pathlib
import re
import shutil
import sqlite3
import statistics
import subprocess
import sys
import time

import numpy as np

ROOT = pathlib.Path(__file__).resolve().parents[2]
try:
    import trailpatch as tp
except ImportError:
    sys.path.insert(0, str(ROOT / "build" / "python"))
    import trailpatch as tp
# Optional (not in CI): without them their rows are skipped.
h5py = importlib.import_module("h5py") if importlib.util.find_spec("h5py") else None
pandas = importlib.import_module("pandas") if importlib.util.find_spec("pandas") else None

DERIVED = {"status", "kmin", "kmax", "normal_x", "normal_y", "normal_z", "patch_dong_deg"}
CHUNK = 16384  # Rows per HDF5 chunk (128 KB of float64: inside h5py's 1 MB chunk cache).


def median_time(fn, repeats):
    """Median seconds of fn() over repeats runs, and the last run's result."""
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times), out


def run_auto(cli, rec, out):
    """`trailpatch auto` on rec: its wall time (time.monotonic) and median ms per frame."""
    t0 = time.monotonic()
    p = subprocess.run([str(cli), "auto", "--recording", str(rec), "--out", str(out),
                        "--threads", "2"], check=True, capture_output=True, text=True)
    wall = time.monotonic() - t0
    m = re.search(r"auto: median per frame ([0-9.]+) ms", p.stdout)
    return {"wall_s": wall, "median_ms_per_frame": float(m.group(1)) if m else None}


def replicate(src, dst, copies, frames):
    """dst: src's table plus copies - 1 copies with frames (and rowids) shifted by k * frames."""
    shutil.copyfile(src, dst)
    con = sqlite3.connect(dst, isolation_level=None)
    bits = int(con.execute("SELECT value FROM meta WHERE key = 'patch_index_bits'").fetchone()[0])
    fcols = [r[1] for r in con.execute("PRAGMA table_info(frames)")][1:]
    pcols = ", ".join(r[1] for r in con.execute("PRAGMA table_info(patches)"))
    con.execute("ATTACH ? AS src", (str(src),))
    con.execute("BEGIN")
    for k in range(1, copies):
        shift = k * frames
        con.execute(f"INSERT INTO frames SELECT frame + ?, {', '.join(fcols)} FROM src.frames "
                    "ORDER BY frame", (shift,))
        con.execute("INSERT INTO bad_frames SELECT frame + ?, error FROM src.bad_frames", (shift,))
        con.execute(f"INSERT INTO patches(rowid, {pcols}) SELECT rowid + ?, {pcols} "
                    "FROM src.patches ORDER BY rowid", (shift << bits,))
    con.execute("UPDATE meta SET value = ? WHERE key = 'frames_requested'",
                (f"0-{copies * frames - 1}",))
    con.execute("COMMIT")
    con.close()
    return bits


def write_sqlite_like_cpp(template, out, copies, frames, bits):
    """Writes template's table copies times from Python as the C++ writer does: its schema
    (copied from sqlite_master), its pragmas, one transaction and one executemany per frame."""
    src = sqlite3.connect(template)
    schema = [r[0] for r in src.execute("SELECT sql FROM sqlite_master WHERE sql IS NOT NULL "
                                        "ORDER BY rowid")]
    meta, names = src.execute("SELECT * FROM meta").fetchall(), src.execute("SELECT * FROM names").fetchall()
    frame_rows = src.execute("SELECT * FROM frames ORDER BY frame").fetchall()
    by_frame = {f[0]: [] for f in frame_rows}
    for row in src.execute("SELECT rowid, * FROM patches ORDER BY rowid"):
        by_frame[row[0] >> bits].append(row)
    pcols = [r[1] for r in src.execute("PRAGMA table_info(patches)")]
    src.close()
    ins_f = f"INSERT INTO frames VALUES ({', '.join(['?'] * len(frame_rows[0]))})"
    ins_p = (f"INSERT INTO patches(rowid, {', '.join(pcols)}) "
             f"VALUES ({', '.join(['?'] * (len(pcols) + 1))})")

    def write():
        out.unlink(missing_ok=True)
        con = sqlite3.connect(out, isolation_level=None)
        con.executescript("PRAGMA page_size = 4096; PRAGMA journal_mode = TRUNCATE; "
                          "PRAGMA synchronous = OFF;")
        con.execute("BEGIN")
        for sql in schema:
            con.execute(sql)
        con.executemany("INSERT INTO meta VALUES (?, ?)", meta)
        con.executemany("INSERT INTO names VALUES (?, ?, ?)", names)
        con.execute("COMMIT")
        for k in range(copies):
            shift, pshift = k * frames, (k * frames) << bits
            for f in frame_rows:
                con.execute("BEGIN")
                con.execute(ins_f, (f[0] + shift,) + f[1:])
                con.executemany(ins_p, [(p[0] + pshift,) + p[1:] for p in by_frame[f[0]]])
                con.execute("COMMIT")
        con.close()
    return write


def h5_inputs(cols, table):
    """The HDF5 columns (strings as int8 codes, ints as int32) and the frames as float64 rows."""
    out = {}
    for name, a in cols.items():
        if name in DERIVED:
            continue
        if a.dtype == object:
            codes = {v: i for i, v in enumerate(sorted({v for v in a if v is not None}))}
            a = np.fromiter((codes.get(v, -1) for v in a), np.int8, len(a))
        out[name] = a.astype(np.int32) if a.dtype.kind == "i" and a.dtype != np.int8 else a
    con = sqlite3.connect(table)
    rows = con.execute("SELECT * FROM frames ORDER BY frame").fetchall()
    con.close()
    text = {}  # Text columns (skip reason, gravity source) as codes.
    fmat = np.array([[text.setdefault((j, v), len(text)) if isinstance(v, str) else v
                      for j, v in enumerate(r)] for r in rows], dtype=np.float64)
    bounds = np.searchsorted(cols["frame"], fmat[:, 0].astype(np.int64), side="left")
    return out, fmat, np.append(bounds, len(cols["frame"]))


def write_h5(path, cols, fmat, bounds, gzip):
    """Appends frame by frame (resize, then write the frame's rows), as a streaming writer would."""
    kw = {"compression": "gzip", "compression_opts": 4, "shuffle": True} if gzip else {}
    with h5py.File(path, "w") as f:
        fr = f.create_dataset("frames", (0, fmat.shape[1]), np.float64, maxshape=(None, fmat.shape[1]),
                              chunks=(1024, fmat.shape[1]), **kw)
        ds = {k: f.create_dataset(k, (0,), a.dtype, maxshape=(None,), chunks=(CHUNK,), **kw)
              for k, a in cols.items()}
        for i in range(len(fmat)):
            fr.resize(i + 1, axis=0)
            fr[i] = fmat[i]
            s, e = bounds[i], bounds[i + 1]
            if e > s:
                for k, d in ds.items():
                    d.resize((e,))
                    d[s:e] = cols[k][s:e]


def same(a, b):
    """Equal columns, NaN equal to NaN (strings and None compared as objects)."""
    if a.dtype == object or b.dtype == object:
        return a.shape == b.shape and bool(np.all(a == b))
    return np.array_equal(a, b, equal_nan=a.dtype.kind == "f")


def check(orig, rep, copies, frames):
    """rep holds copies tiles of orig, with the frame shifted by k * frames."""
    n = len(orig["frame"])
    assert list(rep) == list(orig) and len(rep["frame"]) == copies * n, "replicated row count"
    for k in range(copies):
        for name, a in orig.items():
            want = a + k * frames if name == "frame" else a
            assert same(rep[name][k * n:(k + 1) * n], want), f"copy {k}: column {name} differs"


def sqlite_reads(rep, repeats, row):
    """Reads of the replicated table without trailpatch: pandas (view, packed) and fetchall."""
    con = sqlite3.connect(rep)
    if pandas is not None:
        t, _ = median_time(lambda: pandas.read_sql("SELECT * FROM patch_view", con), repeats)
        row("  pandas.read_sql patch_view", read=t, note="SQLite computes normal, DoNG, names")
        t, _ = median_time(lambda: pandas.read_sql("SELECT * FROM patches", con), repeats)
        row("  pandas.read_sql patches", read=t, note="packed columns, no rowid")
    pcols = ", ".join(r[1] for r in con.execute("PRAGMA table_info(patches)"))
    t, _ = median_time(lambda: np.array(con.execute(f"SELECT rowid, {pcols} FROM patches")
                                        .fetchall(), dtype=np.float64), repeats)
    row("  np.array(fetchall()) patches", read=t, note="float64 matrix, NULL -> NaN")
    con.close()


def h5_rows(cols, rep, work, repeats, row):
    """HDF5 (a) uncompressed and (b) gzip 4 + shuffle: size, per-frame write, read of all."""
    hcols, fmat, bounds = h5_inputs(cols, rep)
    for tag, gz in (("a", False), ("b", True)):
        path = work / f"P_{tag}.h5"
        t_w, _ = median_time(lambda: write_h5(path, hcols, fmat, bounds, gz), repeats)

        def read_h5():
            with h5py.File(path, "r") as f:
                return {k: f[k][...] for k in f}
        t_r, got = median_time(read_h5, repeats)
        assert all(same(got[k], v) for k, v in hcols.items()), f"{path.name} differs"
        row(f"HDF5 ({tag}) {'gzip 4 + shuffle' if gz else 'uncompressed'}",
            os.path.getsize(path) / len(cols["frame"]), t_w, t_r,
            f"{len(hcols)} columns + frames, chunks of {CHUNK}")


def print_table(rows, total):
    """The Markdown table; times for all `total` patches (us per patch beside the write)."""
    num = lambda v, f: "—" if v is None else f.format(v)  # noqa: E731
    print("| format / reader | bytes per patch | write (s; us/patch) | read all (s) | note |")
    print("|---|---:|---:|---:|---|")
    for r in rows:
        w = r["write_s"] and f"{r['write_s']:.2f}; {1e6 * r['write_s'] / total:.1f}"
        print(f"| {r['format']} | {num(r['bytes_per_patch'], '{:.1f}')} | {w or '—'} | "
              f"{num(r['read_s'], '{:.3f}')} | {r['note']} |")


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--bin", default=str(ROOT / "build" / "bin" / "trailpatch"))
    ap.add_argument("--work", default="/work/bench-work/table_formats")
    ap.add_argument("--frames", type=int, default=200)
    ap.add_argument("--copies", type=int, default=50)
    ap.add_argument("--repeats", type=int, default=3)
    a = ap.parse_args()
    work, R, K, N = pathlib.Path(a.work), a.repeats, a.copies, a.frames
    work.mkdir(parents=True, exist_ok=True)
    for mod, name in ((h5py, "h5py"), (pandas, "pandas")):
        if mod is None:
            print(f"table_formats: {name} is not installed: skipping its rows")
    rec = work / f"trail{N}"
    if not (rec.is_dir() and any(rec.iterdir())):
        subprocess.run([a.bin, "synth", "--out", str(rec), "--frames", str(N), "--seed", "2",
                        "--threads", "2"], check=True, stdout=subprocess.DEVNULL)
    pj, ps, rep = work / "P.json", work / "P.sqlite", work / f"P_x{K}.sqlite"
    autos = {p.name: run_auto(a.bin, rec, p) for p in (pj, ps)}
    bits = replicate(ps, rep, K, N)

    orig = tp.read_auto(str(ps))
    assert all(same(orig[c], v) for c, v in tp.read_auto(str(pj)).items()), "P.sqlite != P.json"
    t_rep, cols = median_time(lambda: tp.read_auto(str(rep)), R)
    check(orig, cols, K, N)
    n, total = len(orig["frame"]), len(cols["frame"])
    rows = []

    def row(fmt, bpp=None, write=None, read=None, note=""):
        rows.append({"format": fmt, "bytes_per_patch": bpp, "write_s": write, "read_s": read,
                     "note": note})

    t_json, _ = median_time(lambda: tp.read_auto(str(pj)), R)
    wall = {k: f"`auto` wall {v['wall_s']:.1f} s, median {v['median_ms_per_frame']} ms/frame"
            for k, v in autos.items()}
    row("P.json (`auto`)", os.path.getsize(pj) / n, None, t_json / n * total,
        f"{wall[pj.name]}; read_auto {1e6 * t_json / n:.2f} us/patch x {total}")
    row("P.sqlite (`auto`)", os.path.getsize(ps) / n, None, None, wall[ps.name])
    row(f"P.sqlite x{K} (SQL copies)", os.path.getsize(rep) / total, None, t_rep, "tp.read_auto")
    sqlite_reads(rep, R, row)
    py_sql = work / "python_writer.sqlite"
    t, _ = median_time(write_sqlite_like_cpp(ps, py_sql, K, N, bits), R)
    with sqlite3.connect(py_sql) as c:
        assert c.execute("SELECT count(*) FROM patches").fetchone()[0] == total, "Python writer"
    row("SQLite from Python", os.path.getsize(py_sql) / total, t, None,
        "executemany + a transaction per frame")
    if h5py is not None:
        h5_rows(cols, rep, work, R, row)

    print(f"\n{total} patches ({K} x {n} from {N} frames, {total / (K * N):.1f} per frame); "
          f"medians of {R}, warm cache; targets <= 150 bytes/patch, 1M read in <= 1 s\n")
    print_table(rows, total)
    result = {"frames": N, "copies": K, "patches_original": n, "patches_total": total,
              "repeats": R, "auto": autos, "rows": rows}
    (work / "table_formats.json").write_text(json.dumps(result, indent=1) + "\n")
    print(f"\nwrote {work / 'table_formats.json'}")


if __name__ == "__main__":
    main()
