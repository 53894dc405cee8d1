"""Bad input: each a Python exception whose message says what was wrong (the C++ ones carry
pcl_pwclo::Error's message)."""
import numpy as np
import pytest

import pcl_pwclo


@pytest.fixture(scope="module")
def cloud(sequence):
    return sequence.scan(0)


@pytest.mark.parametrize("shape", [(100, 2), (100, 5), (400,), (10, 10, 3)])
def test_wrong_shape(reg, cloud, shape):
    bad = np.zeros(shape, dtype=np.float32)
    with pytest.raises(ValueError, match=r"source: expected an \(N, 3\) or \(N, 4\) array.*got shape"):
        reg.register(bad, cloud)
    with pytest.raises(ValueError, match="target: "):
        reg.register(cloud, bad)


@pytest.mark.parametrize("dtype", [np.int32, np.int64, np.float16, np.complex64, ">f4", object])
def test_wrong_dtype(reg, cloud, dtype):
    with pytest.raises(TypeError, match="dtype .* is not supported; pass float32 or float64"):
        reg.register(cloud.astype(dtype), cloud)


def test_not_an_array(reg, cloud):
    with pytest.raises(TypeError):
        reg.register(None, cloud)
    with pytest.raises(TypeError):
        reg.register("points", cloud)


def test_empty(reg, cloud):
    with pytest.raises(ValueError, match="source: the array has no point"):
        reg.register(np.zeros((0, 3), np.float32), cloud)
    with pytest.raises(ValueError, match="target: the array has no point"):
        reg.register(cloud, np.zeros((0, 4), np.float64))


def test_nan_only(reg, cloud):
    nan = np.full((1000, 3), np.nan, np.float32)
    with pytest.raises(pcl_pwclo.Error, match="source: no usable point"):
        reg.register(nan, cloud)
    with pytest.raises(RuntimeError, match="target: no usable point"):  # Error is a RuntimeError
        reg.register(cloud, nan)


def test_too_near_only(reg, cloud):
    near = np.zeros((500, 3), np.float32)  # (0, 0, 0): beams without a return
    with pytest.raises(pcl_pwclo.Error, match="no usable point.*setMinimumRange"):
        reg.register(near, cloud)


def test_bad_guess(reg, cloud):
    with pytest.raises(ValueError, match="guess: expected a 4x4 transform"):
        reg.register(cloud, cloud, guess=np.eye(3))
    with pytest.raises(ValueError, match="non-finite"):
        reg.register(cloud, cloud, guess=np.full((4, 4), np.nan))


def test_bad_options(tmp_path):
    missing = str(tmp_path / "missing.pwclo")
    with pytest.raises(pcl_pwclo.Error, match="missing.pwclo"):
        pcl_pwclo.Registration(model_path=missing)
    with pytest.raises(pcl_pwclo.Error, match="refinement|gicp"):
        pcl_pwclo.Registration(refinement="icp-ish")
    with pytest.raises(pcl_pwclo.Error, match="setMinimumRange"):
        pcl_pwclo.Registration(minimum_range=-1.0)
    with pytest.raises(ValueError, match="num_points"):
        pcl_pwclo.Registration(num_points=-5)
    with pytest.raises(TypeError):
        pcl_pwclo.Registration(refinment="gicp")  # a misspelt keyword
    with pytest.raises(pcl_pwclo.Error):
        pcl_pwclo.Registration(sensor_height=50.0)


def test_registration_usable_after_errors(reg, sequence):
    with pytest.raises(ValueError):
        reg.register(np.zeros((0, 3), np.float32), sequence.scan(0))
    r = reg.register(sequence.scan(1), sequence.scan(0))
    assert r.converged
