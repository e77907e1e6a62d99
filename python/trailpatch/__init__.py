"""trailpatch: rough-terrain contact patches (Kanoulas & Vona, ICRA 2014) for Python.

    import trailpatch as tp
    rec = tp.open_recording("out/trail")         # any supported format
    f = rec[10]                                  # f.depth: H x W float32 view, NaN invalid
    p = tp.fit_patch(f.points()[:50], center="auto")
    res = tp.process_frame(f, tp.PipelineOptions(max_seeds=100))
    tbl = res.patches_table()                    # dict of NumPy columns
    auto = tp.read_auto("P.json")                # an `auto` / `human` output as columns

Everything is the C++ library's own code (README "Python"): the same numbers as the CLI.
Bad inputs raise trailpatch.Error (a ValueError) with the CLI's one-line message.
"""

from ._trailpatch import (  # noqa: F401
    Error,
    FitOptions,
    Frame,
    FrameResult,
    KinectNoiseModel,
    PatchFit,
    PipelineOptions,
    Recording,
    __version__,
    fit_patch,
    open_recording,
    process_frame,
    read_auto,
    run_auto,
)

__all__ = [
    "Error",
    "FitOptions",
    "Frame",
    "FrameResult",
    "KinectNoiseModel",
    "PatchFit",
    "PipelineOptions",
    "Recording",
    "fit_patch",
    "open_recording",
    "process_frame",
    "read_auto",
    "run_auto",
]
