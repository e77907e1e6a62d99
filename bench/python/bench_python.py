#!/usr/bin/python3
"""Timings of the Python module (issue 16), medians over repeats (no pytest-benchmark):

  fit_patch   tp.fit_patch on 50 points of a rock-like patch (k = -4, -2.5 1/m at 1.5 m, Kinect
              noise; default options, no validation, as bench_patch_fit's fit50/ours) from
              Python, against the same C++ FitPatch timed without the binding in this process
              (tp._trailpatch._time_fit_patch) and, when built, bench_patch_fit's fit50/ours.
              Target: <= 3x the C++ fit and <= 30 us.
  read_auto   tp.read_auto of a 300-frame `auto` output against json.load plus a loop building
              the same columns (test/python/reference.py). Target: >= 5x faster.
  threads     process_frame on 2 threads against 1 (the GIL is released).

    PYTHONPATH=build/python /usr/bin/python3 bench/python/bench_python.py [--auto P.json]

Without --auto it makes one (synth 300 frames, auto) under build/bench-python/, once. The
machine's cores may be shared: every figure is a median of --repeats runs.
"""
import argparse
import json
import os
import pathlib
import statistics
import subprocess
import sys
import time
from concurrent.futures import ThreadPoolExecutor

import numpy as np

import trailpatch as tp
from trailpatch import _trailpatch

ROOT = pathlib.Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "test" / "python"))
import reference  # noqa: E402


def rock_points(n, seed):
    """A convex elliptic rock top (k = -4, -2.5 1/m) 1.5 m in front of the sensor, with Kinect
    axial noise (sigma 1.2 mm + 1.9 mm/m^2 (z - 0.4)^2): bench_patch_fit's neighbourhoods."""
    rng = np.random.default_rng(seed)
    xy = rng.uniform(-0.1, 0.1, size=(n, 2))
    z = 1.5 + 0.5 * (4.0 * xy[:, 0] ** 2 + 2.5 * xy[:, 1] ** 2)  # Edges farther: convex.
    z += rng.normal(0, 0.0012 + 0.0019 * (1.5 - 0.4) ** 2, n)
    return np.column_stack([xy, z])


def median_time(fn, calls, repeats):
    """Median over repeats of the per-call seconds of `calls` calls of fn()."""
    out = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        for _ in range(calls):
            fn()
        out.append((time.perf_counter() - t0) / calls)
    return statistics.median(out)


def bench_fit(repeats):
    sets = [rock_points(50, 1000 + i) for i in range(64)]
    py_us, cpp_us = [], []
    for pts in sets[:16]:
        py_us.append(1e6 * median_time(lambda: tp.fit_patch(pts, validate=False), 200, repeats))
        cpp_us.append(1e6 * _trailpatch._time_fit_patch(pts, 200, repeats))
    py, cpp = statistics.median(py_us), statistics.median(cpp_us)
    print(f"fit_patch 50 points: Python {py:.2f} us, C++ (same process, no binding) {cpp:.2f} us, "
          f"ratio {py / cpp:.2f}x (target <= 3x and <= 30 us)")
    exe = ROOT / "build" / "bench" / "bench_patch_fit"
    if exe.exists():
        out = ROOT / "build" / "bench-python" / "fit50.json"
        out.parent.mkdir(parents=True, exist_ok=True)
        # --benchmark_out: the executable prints its ratio lines on stdout after the table.
        subprocess.run([str(exe), "--benchmark_filter=^fit50/ours$", f"--benchmark_out={out}",
                        "--benchmark_out_format=json", f"--benchmark_repetitions={repeats}"],
                       capture_output=True, text=True, check=True)
        runs = [b for b in json.loads(out.read_text())["benchmarks"]
                if b.get("aggregate_name") == "median"]
        us = runs[0]["real_time"] if runs else float("nan")
        print(f"  bench_patch_fit fit50/ours (its own rock neighbourhoods): {us:.2f} us median, "
              f"Python / it = {py / us:.2f}x")
    return py, cpp


def make_auto(out_dir, frames):
    out_dir.mkdir(parents=True, exist_ok=True)
    auto = out_dir / f"auto{frames}.json"
    if auto.exists():
        return auto
    cli = ROOT / "build" / "bin" / "trailpatch"
    rec = out_dir / f"trail{frames}"
    subprocess.run([str(cli), "synth", "--out", str(rec), "--frames", str(frames), "--seed", "7"],
                   check=True, stdout=subprocess.DEVNULL)
    subprocess.run([str(cli), "auto", "--recording", str(rec), "--out", str(auto)], check=True,
                   stdout=subprocess.DEVNULL)
    return auto


def bench_read_auto(path, repeats):
    size_mb = os.path.getsize(path) / 1e6
    t_tp, t_json = [], []
    for _ in range(repeats):
        t0 = time.perf_counter()
        cols = tp.read_auto(str(path))
        t_tp.append(time.perf_counter() - t0)
        t0 = time.perf_counter()
        ref = reference.read_json(path)
        t_json.append(time.perf_counter() - t0)
    assert list(cols) == list(ref)
    a, b = statistics.median(t_tp), statistics.median(t_json)
    print(f"read_auto {path.name} ({size_mb:.1f} MB, {len(cols['frame'])} patches), repeated in "
          f"one process: {1e3 * a:.1f} ms; json.load + loop {1e3 * b:.1f} ms; {b / a:.1f}x faster "
          f"(target >= 5x)")
    # The first call of a process: nothing allocated yet (read_auto keeps its buffers per thread).
    code = ("import sys, time; sys.path.insert(0, {ref!r}); import reference, trailpatch as tp; "
            "t = time.perf_counter(); {call}; print(time.perf_counter() - t)")
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(sys.path))
    fresh = {}
    for name, call in [("read_auto", f"tp.read_auto({str(path)!r})"),
                       ("json", f"reference.read_json({str(path)!r})")]:
        src = code.format(ref=str(ROOT / "test" / "python"), call=call)
        fresh[name] = statistics.median(
            float(subprocess.run([sys.executable, "-c", src], capture_output=True, text=True,
                                 env=env, check=True).stdout)
            for _ in range(max(3, repeats // 2)))
    print(f"  first call in a fresh process: read_auto {1e3 * fresh['read_auto']:.0f} ms, "
          f"json.load + loop {1e3 * fresh['json']:.0f} ms, "
          f"{fresh['json'] / fresh['read_auto']:.1f}x faster")
    return a, b


def bench_threads(rec_path, frames, repeats):
    rec = tp.open_recording(str(rec_path))
    fs = [rec[i] for i in range(min(frames, len(rec)))]
    options = tp.PipelineOptions()
    times = {}
    for threads in (1, 2):
        # One pool for all repeats, warmed first: each thread's first frame allocates its
        # buffers (pipeline.h StageTimings.warmup), which is not the steady state.
        with ThreadPoolExecutor(threads) as pool:
            list(pool.map(lambda f: tp.process_frame(f, options), fs[:2 * threads]))
            runs = []
            for _ in range(repeats):
                t0 = time.perf_counter()
                list(pool.map(lambda f: tp.process_frame(f, options), fs))
                runs.append(time.perf_counter() - t0)
        times[threads] = statistics.median(runs)
    # The CLI's own speed-up on the same frames, now: what the shared cores allow.
    cli = ROOT / "build" / "bin" / "trailpatch"
    out = ROOT / "build" / "bench-python" / "threads.json"
    walls = {}
    for threads in (1, 2):
        runs = []
        for _ in range(repeats):
            subprocess.run([str(cli), "auto", "--recording", str(rec_path), "--frames",
                            f"0-{len(fs) - 1}", "--threads", str(threads), "--out", str(out)],
                           check=True, stdout=subprocess.DEVNULL)
            runs.append(json.loads(out.with_suffix(".timings.json").read_text())["wall_s"])
        walls[threads] = statistics.median(runs)
    print(f"process_frame {len(fs)} frames: 1 thread {times[1]:.2f} s, 2 threads {times[2]:.2f} s, "
          f"speed-up {times[1] / times[2]:.2f}x; `auto --threads 1/2` in the same run "
          f"{walls[1] / walls[2]:.2f}x ({os.cpu_count()} cores, shared; load average "
          f"{os.getloadavg()[0]:.1f})")


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--auto", help="a 300-frame auto output (default: made under build/)")
    ap.add_argument("--repeats", type=int, default=7)
    ap.add_argument("--skip", nargs="*", default=[], choices=["fit", "read_auto", "threads"])
    args = ap.parse_args()
    if "fit" not in args.skip:
        bench_fit(args.repeats)
    if "read_auto" in args.skip and "threads" in args.skip:
        return
    auto = pathlib.Path(args.auto) if args.auto else make_auto(ROOT / "build" / "bench-python", 300)
    if "read_auto" not in args.skip:
        bench_read_auto(auto, args.repeats)
    if "threads" not in args.skip:
        rec = json.load(open(auto))["input"]["recording"]
        bench_threads(rec, 60, max(3, args.repeats // 2))


if __name__ == "__main__":
    main()
