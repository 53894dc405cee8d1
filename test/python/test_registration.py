"""Registration.register on a generated pair: the known motion, the result's arrays, the input
layouts (one result whatever the dtype, width and strides)."""
import numpy as np
import pytest

import pcl_pwclo
from conftest import motion_error

# test/package/main.cpp's tolerances (those of test_registration_model): 0.10 m, 0.5 deg.
MAX_T_M, MAX_R_DEG = 0.10, 0.5


@pytest.fixture(scope="module")
def pair_result(reg, sequence):
    return reg.register(sequence.scan(1), sequence.scan(0))


def test_known_motion_recovered(pair_result, sequence):
    t_err, r_err = motion_error(sequence.relative(1), pair_result.transform)
    assert pair_result.converged
    assert t_err < MAX_T_M and r_err < MAX_R_DEG, (t_err, r_err)
    # a motion, not the identity: the pair moved
    assert np.linalg.norm(sequence.relative(1)[:3, 3]) > 0.3


def test_result_arrays(pair_result):
    T = pair_result.transform
    assert T.dtype == np.float64 and T.shape == (4, 4)
    np.testing.assert_array_equal(T[3], [0, 0, 0, 1])
    np.testing.assert_allclose(T[:3, :3] @ T[:3, :3].T, np.eye(3), atol=1e-5)
    assert np.isfinite(pair_result.fitness) and pair_result.fitness >= 0
    assert pair_result.fitness_score(max_range=0.01) < pair_result.fitness  # far pairs left out


def test_fitness_is_pcl_get_fitness_score(pair_result, sequence):
    """The lazily computed fitness equals PCL's getFitnessScore() after the same align()."""
    reg = pcl_pwclo.Registration(threads=1)
    _, cpp_fitness = reg._time_align(sequence.scan(1), sequence.scan(0), 1, True)
    assert pair_result.fitness == pytest.approx(cpp_fitness, rel=1e-9)
    assert len(pair_result.level_transforms) == 4
    assert pair_result.refinement_start in (0, 1)


def test_mask_shape_and_range(pair_result, reg, sequence):
    pts, w = pair_result.mask_points, pair_result.mask_weights
    assert pts.dtype == np.float32 and w.dtype == np.float32
    assert pts.ndim == 2 and pts.shape[1] == 3 and w.shape == (pts.shape[0],)
    assert 0 < pts.shape[0] <= 8192  # the output level's points (the model's N at most)
    assert np.all(np.isfinite(pts)) and np.all(np.isfinite(w))
    assert np.all(w >= 0) and np.all(w <= 1)
    assert abs(float(w.sum()) - 1.0) < 1e-3  # a softmax over points, averaged over channels
    # sampled source points inside the network's crop (|x|, |y| < 30 m), above the ground cut
    assert np.all(np.abs(pts[:, :2]) < 30.0 + 1e-4)
    assert np.all(pts[:, 2] >= reg.ground_cut - 1e-4)
    # each is a point of the source scan (in its frame)
    src = sequence.scan(1)[:, :3]
    sample = pts[:: max(1, len(pts) // 20)]
    d = np.min(np.linalg.norm(src[None, :, :] - sample[:, None, :], axis=2), axis=1)
    assert np.all(d < 1e-4)


def test_layouts_give_one_result(pair_result, reg, sequence):
    s4, t4 = sequence.scan(1), sequence.scan(0)
    views = [
        (s4[:, :3], t4[:, :3]),  # (N, 3) strided views of the (N, 4) rows, no copy
        (s4.astype(np.float64), t4.astype(np.float64)),  # float64: the same values
        (np.asfortranarray(s4[:, :3]), np.asfortranarray(t4[:, :3])),  # column-major
    ]
    for s, t in views:
        r = reg.register(s, t)
        np.testing.assert_array_equal(r.transform, pair_result.transform)


def test_guess(reg, sequence):
    truth = sequence.relative(1)
    r = reg.register(sequence.scan(1), sequence.scan(0), guess=truth)
    t_err, r_err = motion_error(truth, r.transform)
    assert t_err < MAX_T_M and r_err < MAX_R_DEG


def test_options_round_trip():
    r = pcl_pwclo.Registration(num_points=4096, refinement="vgicp", seed=3, threads=1, minimum_range=2.0,
                               ground_alignment=True, sensor_height=1.73)
    assert (r.num_points, r.refinement, r.seed, r.threads, r.minimum_range, r.ground_alignment) == (
        4096, "vgicp", 3, 1, 2.0, True)
    assert r.ground_cut == pytest.approx(0.55 - 1.73)
    r.refinement = "none"
    assert r.refinement == "none"
    assert r.guess_warped_start is True  # PWCLORegistration's default
    r.guess_warped_start = False
    assert r.guess_warped_start is False
    r.mount_yaw = 90.0
    assert r.mount_yaw == 90.0
    with pytest.raises(pcl_pwclo.Error, match="setMountYaw.*400"):
        r.mount_yaw = 400.0
    assert "Registration(" in repr(r)
    assert r.model_path == pcl_pwclo.default_model_path()
