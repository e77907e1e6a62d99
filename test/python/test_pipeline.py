"""process_frame and read_auto against the CLI's `auto` / `human` outputs, options and errors."""
import concurrent.futures
import json

import numpy as np
import pytest
import trailpatch as tp

import reference
from conftest import cli_error, run_cli


def assert_columns_equal(got, expected):
    assert list(got) == list(expected)
    for name, col in expected.items():
        assert got[name].dtype == col.dtype, name
        if col.dtype == object:
            assert list(got[name]) == list(col), name
        else:
            assert np.array_equal(got[name], col, equal_nan=col.dtype.kind == "f"), name


def test_process_frame_equals_cli_auto_patch_by_patch(recording, auto_output):
    _, auto = auto_output
    rec = tp.open_recording(str(recording))
    options = tp.PipelineOptions()
    assert options.to_dict() == auto["options"]
    patches = 0
    for expected in auto["frames"]:
        res = tp.process_frame(rec[expected["frame"]], options)
        assert res.to_dict() == expected  # Every number, bit for bit (JSON keeps doubles exact).
        assert res.patches == expected.get("patches", [])
        assert len(res) == len(res.patches)
        patches += len(res)
        rows = reference.columns(expected.get("patches", []))
        if rows:
            assert_columns_equal(res.patches_table(), rows)
    assert patches == auto["summary"]["patches_fitted"] > 100


def test_frame_result_fields(recording, auto_output):
    _, auto = auto_output
    f = tp.open_recording(str(recording))[0]
    res = tp.process_frame(f, tp.PipelineOptions(max_seeds=20, seed=3))
    frame = auto["frames"][0]
    assert res.processed and res.frame == 0
    assert res.gravity_source == frame["gravity_source"]
    np.testing.assert_array_equal(res.gravity, frame["gravity"])
    assert res.seeds["fitted"] == len(res) <= 20
    assert set(res.timings) == {"stage1", "stage2_3", "stage4", "total", "warmup"}
    assert res.timings["total"] > 0
    tbl = res.patches_table()
    assert len(tbl["kmin"]) == len(res)
    assert set(tbl["status"]) <= {"valid", "rejected_curvature", "rejected_residual",
                                  "rejected_coverage", "fit_failed"}


def test_seed_and_profile_change_the_result_as_the_cli(recording, work):
    out = work / "paper.json"
    run_cli("auto", "--recording", recording, "--out", out, "--frames", "4,7",
            "--profile", "paper", "--seed", 11, "--threads", 1)
    auto = json.loads(out.read_text())
    rec = tp.open_recording(str(recording))
    options = tp.PipelineOptions("paper", seed=11)
    assert options.to_dict() == auto["options"]
    for expected in auto["frames"]:
        assert tp.process_frame(rec[expected["frame"]], options).to_dict() == expected


def test_threads_run_frames_in_parallel_with_the_same_results(recording):
    rec = tp.open_recording(str(recording))
    options = tp.PipelineOptions(max_seeds=30)
    frames = [rec[i] for i in range(6)]
    serial = [tp.process_frame(f, options).to_dict() for f in frames]
    with concurrent.futures.ThreadPoolExecutor(3) as pool:
        threaded = list(pool.map(lambda f: tp.process_frame(f, options).to_dict(), frames))
    assert threaded == serial


def test_read_auto_equals_json_load(auto_output):
    path, auto = auto_output
    got = tp.read_auto(str(path))
    assert_columns_equal(got, reference.read_json(path))
    assert len(got["frame"]) == auto["summary"]["patches_fitted"]
    assert got["frame"].dtype == np.int64 and got["center_z"].dtype == np.float64
    assert int((got["status"] == "valid").sum()) == auto["summary"]["valid"]
    failed = got["status"] == "fit_failed"
    assert np.isnan(got["kmin"][failed]).all() and np.isfinite(got["kmin"][~failed]).all()


def test_read_human(human_output):
    path, human = human_output
    got = tp.read_auto(str(path))
    assert_columns_equal(got, reference.read_json(path))
    assert list(got["footstep_id"]) == [p["footstep_id"] for p in human["patches"]]
    assert len(got["footstep_id"]) > 0


def test_pipeline_options_fields():
    o = tp.PipelineOptions(max_seeds=100, fit={"center": "ray"}, neighbourhood={"max_points": 60})
    d = o.to_dict()
    assert d["max_seeds"] == 100 and d["fit"]["center"] == "ray"
    assert d["neighbourhood"]["max_points"] == 60 == o.neighbourhood["max_points"]
    assert o.profile == "accurate" and o.patch_cloud == "raw"
    o.seed = 42
    o.fit.ray_kernel_m = 0.02  # A reference into the options.
    o.validation = {"max_residual_rms_m": 0.02}
    o.don_max_deg = 20
    d = o.to_dict()
    assert (d["seed"], d["fit"]["ray_kernel_m"], d["validation"]["max_residual_rms_m"],
            d["don_max_deg"]) == (42, 0.02, 0.02, 20.0)
    o.fit.center = "free"  # The accurate profile's jet needs the ray: a field check catches it.
    with pytest.raises(tp.Error, match=r"^PipelineOptions: \(top level\): surface_order: 4 "
                                       r"needs center ray"):
        o.seed = 43
    assert o.seed == 42
    o.fit.center = "ray"
    paper = tp.PipelineOptions("paper")
    assert paper.patch_cloud == "filtered" and paper.fit.center == "auto"
    assert tp.PipelineOptions(**paper.to_dict()).to_dict() == paper.to_dict()
    o.update(profile="paper", max_seeds=7)
    assert o.to_dict() == tp.PipelineOptions("paper", max_seeds=7).to_dict()


def test_pipeline_options_from_json_and_thresholds(tmp_path):
    cfg = tmp_path / "c.json"
    cfg.write_text('{"profile": "paper", "max_seeds": 12, "fit": {"weighted": true}}')
    o = tp.PipelineOptions.from_json(str(cfg))
    assert o.profile == "paper" and o.max_seeds == 12 and o.fit.weighted
    th = tmp_path / "t.json"
    th.write_text('{"don_max_deg": 11, "dong_max_deg": 30, "kmin_min": -9, "kmax_max": 12}')
    o.apply_thresholds(str(th))
    d = o.to_dict()
    assert (d["don_max_deg"], d["dong_max_deg"], d["validation"]["min_curvature_per_m"],
            d["validation"]["max_curvature_per_m"]) == (11, 30, -9, 12)


@pytest.mark.parametrize("text", [
    '{"max_seeds": 0}',
    '{"max_seeds": "many"}',
    '{"seeds": 3}',
    '{"fit": {"center": "middle"}}',
    '{"neighbourhood": {"radius": 0.1}}',
    '{"profile": "fast"}',
    '{"downsample": {"factor": 3}, "max_seeds": 10,\n "bilateral": {"sigma_s_px": -1}}',
    '{"max_seeds": 10,\n "fit": {\n "center": "ray",,\n}}',
])
def test_config_errors_are_the_cli_messages(tmp_path, recording, text):
    cfg = tmp_path / "bad.json"
    cfg.write_text(text)
    cli = cli_error("auto", "--recording", recording, "--config", cfg, "--out", tmp_path / "x.json")
    with pytest.raises(tp.Error) as e:
        tp.PipelineOptions.from_json(str(cfg))
    assert str(e.value) == cli
    # The same fields given as keywords: the same message, naming PipelineOptions as the source.
    try:
        fields = json.loads(text)
    except json.JSONDecodeError:
        return
    with pytest.raises(tp.Error) as e:
        tp.PipelineOptions(**fields)
    assert str(e.value) == cli.replace(str(cfg), "PipelineOptions")


def test_attribute_errors_leave_the_options_unchanged(recording):
    o = tp.PipelineOptions()
    with pytest.raises(tp.Error, match=r"^PipelineOptions: max_seeds: must be >= 1 \(n_s\), got 0$"):
        o.max_seeds = 0
    assert o.max_seeds == 100
    with pytest.raises(tp.Error, match=r"^PipelineOptions: max_seeds: expected an integer"):
        o.max_seeds = 2.5
    assert o.max_seeds == 100
    with pytest.raises(tp.Error, match=r"^PipelineOptions: seeds: unknown key"):
        o.update(max_seeds=5, seeds=1)
    assert o.max_seeds == 100
    with pytest.raises(tp.Error, match=r"^PipelineOptions: patch_cloud: expected filtered or raw$"):
        o.patch_cloud = "smoothed"
    with pytest.raises(tp.Error, match=r"^PipelineOptions: neighbourhood.radius: unknown key"):
        o.neighbourhood = {"radius": 0.2}
    assert o.to_dict() == tp.PipelineOptions().to_dict()
    o.fit.boundary_probability = 5.0  # Unchecked until used, as a struct field in C++.
    with pytest.raises(tp.Error, match=r"^pipeline options: ") as checked:
        o.check()
    with pytest.raises(tp.Error) as processed:
        tp.process_frame(tp.open_recording(str(recording))[0], o)
    assert str(processed.value) == str(checked.value)


def test_read_auto_errors(tmp_path, recording, auto_output):
    other = tmp_path / "other.json"
    other.write_text('{"tool": "trailpatch synth"}')
    with pytest.raises(tp.Error, match=r"other.json: tool: expected trailpatch auto or "
                                       r"trailpatch human, got 'trailpatch synth'$"):
        tp.read_auto(str(other))
    broken = tmp_path / "broken.json"
    broken.write_text('{"tool": "trailpatch auto",\n "frames": [\n}')
    with pytest.raises(tp.Error) as e:
        tp.read_auto(str(broken))
    # The message every JSON reader of the CLI gives (file, line, what).
    assert str(e.value) == cli_error("auto", "--recording", recording, "--config", broken,
                                     "--out", tmp_path / "x.json")
    missing = tmp_path / "missing.json"
    with pytest.raises(tp.Error) as e:
        tp.read_auto(str(missing))
    assert str(e.value) == cli_error("auto", "--recording", recording, "--config", missing,
                                     "--out", tmp_path / "x.json")


def _main_thread_steps_while(work):
    """How often the main thread gets the GIL back while `work` runs in another thread, with
    the switch interval so long that only a call releasing the GIL lets it in."""
    import sys
    import threading
    import time
    old = sys.getswitchinterval()
    sys.setswitchinterval(1000.0)
    try:
        t = threading.Thread(target=work)
        t.start()
        steps = 0
        while t.is_alive():
            time.sleep(0)  # Hands the GIL over; back only when the worker lets go of it.
            steps += 1
        t.join()
    finally:
        sys.setswitchinterval(old)
    return steps


def test_process_frame_and_read_auto_release_the_gil(recording, auto_output):
    f = tp.open_recording(str(recording))[0]
    options = tp.PipelineOptions()
    calls = 10

    def frames():
        for _ in range(calls):
            tp.process_frame(f, options)

    def tables():
        for _ in range(calls):
            tp.read_auto(str(auto_output[0]))

    def python_only():  # Holds the GIL throughout: the contrast that shows the test can fail.
        for _ in range(calls):
            sum(i * i for i in range(30000))

    assert _main_thread_steps_while(python_only) <= 2 * calls + 2
    assert _main_thread_steps_while(frames) > 20 * calls
    assert _main_thread_steps_while(tables) > 20 * calls


def test_run_auto_is_the_cli_auto(recording, work):
    out = work / "some.json"
    run_cli("auto", "--recording", recording, "--out", out, "--frames", "1-3,8", "--profile",
            "paper", "--threads", 2)
    rec = tp.open_recording(str(recording))
    output, timings = tp.run_auto(rec, tp.PipelineOptions("paper"), frames=[8, 3, 2, 1, 3],
                                  threads=2)
    assert output == json.loads(out.read_text())
    assert timings["threads"] == 2 and len(timings["frames"]) == 4
    with pytest.raises(tp.Error, match=r"^run_auto: frames: frame 30 out of range: the recording "
                                       r"has 30 frames$"):
        tp.run_auto(rec, frames=[0, 30])
