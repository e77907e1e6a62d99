"""fit_patch: known paraboloids, the CLI's `fit --json` bit for bit, options and errors."""
import json

import numpy as np
import pytest
import trailpatch as tp

from conftest import cli_error, run_cli


def paraboloid(kx, ky, n=50, seed=1, depth_m=1.0, half_size_m=0.1):
    """n points of z = depth - (kx x^2 + ky y^2) / 2 in front of the camera (optical frame): the
    camera at the origin looks at it along +z, so the fitted normal faces -z, and the patch's
    curvatures are (kx, ky): a bowl (edges nearer the camera) positive, a rock top negative."""
    rng = np.random.default_rng(seed)
    half = rng.uniform(-half_size_m, half_size_m, size=(n // 2, 2))
    xy = np.concatenate([half, -half])  # Centroid on the axis: every vertex model is exact.
    z = depth_m - 0.5 * (kx * xy[:, 0] ** 2 + ky * xy[:, 1] ** 2)
    return np.column_stack([xy, z])


@pytest.mark.parametrize("kx,ky,surface", [(2.0, 5.0, "elliptic"), (-3.0, 4.0, "hyperbolic"),
                                           (-6.0, -6.0, "circular")])
@pytest.mark.parametrize("center", ["auto", "free", "centroid_line", "ray"])
def test_known_paraboloid(kx, ky, surface, center):
    pts = paraboloid(kx, ky, n=200, seed=int(10 * abs(kx)))
    anchor = np.array([0.0, 0.0, 1.0]) if center == "ray" else None
    p = tp.fit_patch(pts, center=center, anchor=anchor, validate=False)
    assert p.status == "ok", p
    assert p.kmin == pytest.approx(min(kx, ky), abs=1e-4)
    assert p.kmax == pytest.approx(max(kx, ky), abs=1e-4)
    assert p.surface == surface
    np.testing.assert_allclose(p.normal, [0, 0, -1], atol=1e-5)
    assert p.residual_rms_m < 1e-6
    assert p.num_points == 200
    if center in ("free", "ray"):  # The vertex itself (auto / centroid_line: on the centroid line).
        np.testing.assert_allclose(p.center, [0, 0, 1], atol=1e-5)


def test_plane_and_rotation():
    pts = paraboloid(0.0, 0.0)
    p = tp.fit_patch(pts)
    assert p.ok and p.surface == "plane"
    np.testing.assert_allclose(p.rotation[:, 2], p.normal, atol=1e-12)
    assert p.covariance is None
    c = tp.fit_patch(pts, covariance=True)
    assert c.covariance.shape == (8, 8) and np.allclose(c.covariance, c.covariance.T)
    assert c.normal_covariance.shape == (3, 3) and c.covariance_rank > 0


def test_same_as_cli_fit_json(tmp_path):
    pts = paraboloid(3.0, 7.0, n=80, seed=4)
    pts += np.random.default_rng(9).normal(0, 0.001, pts.shape)  # Kinect-like noise.
    csv = tmp_path / "pts.csv"
    csv.write_text("x,y,z\n" + "".join(f"{x!r},{y!r},{z!r}\n" for x, y, z in pts))
    for extra, kwargs in [([], {}), (["--covariance"], {"covariance": True}),
                          (["--center", "free"], {"center": "free"}),
                          (["--no-validation"], {"validate": False})]:
        cli = json.loads(run_cli("fit", "--points", csv, "--json", *extra, check=False).stdout)
        for k in ("points_file", "format", "skipped_invalid_points"):
            del cli[k]
        assert tp.fit_patch(pts, **kwargs).to_dict() == cli, extra


def test_solver_exit():
    pts = paraboloid(2.0, 5.0, n=100)
    p = tp.fit_patch(pts, center="centroid_line")
    assert p.ok and p.solver_exit.startswith("converged_"), p.solver_exit
    assert p.to_dict()["solver_exit"] == p.solver_exit
    one = tp.FitOptions(center="centroid_line", max_iterations=1)
    noisy = pts + np.random.default_rng(3).normal(0, 0.001, pts.shape)
    q = tp.fit_patch(noisy, options=one)
    assert q.status == "not_converged" and q.solver_exit == "max_iterations"
    jet = tp.fit_patch(pts, options=tp.FitOptions.accurate(), anchor=[0, 0, 1.0])
    assert jet.ok and jet.iterations == 0 and jet.solver_exit == "none"
    assert tp.fit_patch(np.zeros((3, 3))).solver_exit == "none"


def test_layouts_give_the_same_fit():
    pts = paraboloid(2.0, 9.0, n=60)
    ref = tp.fit_patch(pts).to_dict()
    assert tp.fit_patch(np.asfortranarray(pts)).to_dict() == ref
    assert tp.fit_patch(pts.tolist()).to_dict() == ref
    wide = np.zeros((60, 6))
    wide[:, ::2] = pts
    assert tp.fit_patch(wide[:, ::2]).to_dict() == ref


def test_failed_fit_is_a_status():
    p = tp.fit_patch(np.zeros((3, 3)))
    assert p.status == "too_few_points" and not p.ok
    assert p.kmin == 0.0


def test_fit_options():
    o = tp.FitOptions(center="ray", surface_order=4, ray_kernel_m=0.03, robust_c=3.0)
    assert o.center == "ray" and o.surface_order == 4
    acc = tp.FitOptions.accurate()
    assert acc.to_dict() == o.to_dict() | {"max_center_offset_ratio": acc.max_center_offset_ratio}
    assert tp.PipelineOptions().to_dict()["fit"] == acc.to_dict()
    assert tp.FitOptions(**acc.to_dict()).to_dict() == acc.to_dict()
    o.viewpoint = [0.0, 0.0, -1.0]
    assert list(o.viewpoint) == [0.0, 0.0, -1.0]
    o.noise.lateral_px = 1.5
    assert o.noise.lateral_px == 1.5
    pts = paraboloid(2.0, 5.0, n=100)
    p = tp.fit_patch(pts, options=o, anchor=[0, 0, 1.0])
    assert p.ok and p.iterations == 0  # The quartic jet is solved linearly.


def test_fit_option_errors(tmp_path, recording):
    with pytest.raises(tp.Error, match=r"^FitOptions: center: expected auto, free, "
                                       r"centroid_line or ray$"):
        tp.FitOptions(center="middle")
    with pytest.raises(tp.Error, match=r"^FitOptions: centre: unknown key \(expected one of: "):
        tp.FitOptions(centre="ray")
    with pytest.raises(tp.Error, match=r"^fit_patch: center: expected auto, free, centroid_line "
                                       r"or ray, got 'x'$"):
        tp.fit_patch(paraboloid(1, 1), center="x")
    with pytest.raises(tp.Error, match=r"^fit_patch: points: expected an N x 3 array"):
        tp.fit_patch(np.zeros((10, 2)))
    with pytest.raises(tp.Error, match=r"^fit_patch: anchor: only with center='ray'$"):
        tp.fit_patch(paraboloid(1, 1), anchor=[0, 0, 1])
    o = tp.FitOptions()
    o.boundary_probability = 2.0
    with pytest.raises(tp.Error, match=r"^fit_patch: options: "):
        tp.fit_patch(paraboloid(1, 1), options=o)
    bad = tmp_path / "fit.json"
    bad.write_text('{"surface_order": 3.5}')
    with pytest.raises(tp.Error) as e:
        tp.FitOptions.from_json(str(bad))
    # The pipeline config reader's message for the same field.
    cfg = tmp_path / "cfg.json"
    cfg.write_text('{"fit": {"surface_order": 3.5}}')
    cli = cli_error("auto", "--recording", recording, "--config", cfg, "--out", tmp_path / "x.json")
    assert str(e.value) == cli.replace(str(cfg), str(bad)).replace("fit.surface_order",
                                                                  "surface_order")


def test_validation_thresholds():
    pts = paraboloid(2.0, 5.0, n=100)
    assert tp.fit_patch(pts).status == "ok"
    assert tp.fit_patch(pts, validation={"max_curvature_per_m": 4.0}).status == "rejected_curvature"
    assert tp.fit_patch(pts, validation={"max_curvature_per_m": 4.0}, validate=False).ok
    with pytest.raises(tp.Error, match=r"^fit_patch: validation.max_residual: unknown key"):
        tp.fit_patch(pts, validation={"max_residual": 0.1})
