#!/usr/bin/python3
"""DoNG histogram of a recording's automatic patches, from Python.

Reads a recording, runs the salient-patch pipeline (paper Sec. III) on its first frames (on
threads: process_frame releases the GIL) and writes a histogram of the valid patches' DoNG, the
angle between the fitted normal and the up direction (-gravity), with the phi_g threshold.

    PYTHONPATH=build/python /usr/bin/python3 examples/histograms.py out/demo/trail \\
        --frames 30 --out dong.png
"""
import argparse
import concurrent.futures
import os

import matplotlib

matplotlib.use("Agg")  # Files only, no display needed.
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import trailpatch as tp  # noqa: E402


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("recording", help="recording directory (any supported format)")
    ap.add_argument("--frames", type=int, default=30, help="first N frames (default 30)")
    ap.add_argument("--profile", default="accurate", help="accurate or paper")
    ap.add_argument("--threads", type=int, default=os.cpu_count() or 1)
    ap.add_argument("--out", default="dong.png", help="PNG to write")
    args = ap.parse_args()

    rec = tp.open_recording(args.recording)
    options = tp.PipelineOptions(args.profile)
    n = min(args.frames, len(rec))

    def run(i):
        return tp.process_frame(rec[i], options).patches_table()

    with concurrent.futures.ThreadPoolExecutor(args.threads) as pool:
        tables = [t for t in pool.map(run, range(n)) if len(t.get("status", ())) > 0]
    if not tables:
        raise SystemExit(f"histograms.py: no patches in the first {n} frames of {args.recording}")
    status = np.concatenate([t["status"] for t in tables])
    dong = np.concatenate([t["patch_dong_deg"] for t in tables])[status == "valid"]

    fig, ax = plt.subplots(figsize=(6, 4))
    ax.hist(dong, bins=np.arange(0, options.dong_max_deg + 2.5, 2.5), color="#4a7ebb")
    ax.axvline(options.dong_max_deg, color="k", linestyle="--",
               label=f"phi_g = {options.dong_max_deg:g} deg")
    ax.set_xlabel("DoNG of the fitted patch [deg]")
    ax.set_ylabel("valid patches")
    ax.set_title(f"{len(dong)} valid patches, {n} frames ({args.profile})")
    ax.legend()
    fig.tight_layout()
    fig.savefig(args.out, dpi=100)
    print(f"histograms.py: {len(dong)} valid patches of {len(status)} in {n} frames; "
          f"median DoNG {np.median(dong):.1f} deg; wrote {args.out}")


if __name__ == "__main__":
    main()
