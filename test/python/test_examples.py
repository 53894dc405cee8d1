"""The Python examples (examples/python/) run on a generated sequence."""
import importlib.util
import pathlib
import subprocess
import sys

import pytest

EXAMPLES = pathlib.Path(__file__).resolve().parents[2] / "examples" / "python"


def _run(*args, cwd):
    return subprocess.run([sys.executable, *map(str, args)], check=True, capture_output=True, text=True, cwd=cwd)


def test_register_pair(sequence, tmp_path):
    out = _run(EXAMPLES / "register_pair.py", sequence.scan_paths[1], sequence.scan_paths[0], cwd=tmp_path).stdout
    assert "transform (source -> target)" in out and "embedding mask" in out


def test_odometry_plot(sequence, tmp_path):
    png = tmp_path / "odo.png"
    out = _run(EXAMPLES / "odometry_plot.py", sequence.root, "--frames", "4", "--out", png, cwd=tmp_path).stdout
    assert "t_rel" in out
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


@pytest.mark.skipif(importlib.util.find_spec("open3d") is None, reason="Open3D not installed (python3-open3d)")
def test_open3d_register(sequence, tmp_path):
    ply = tmp_path / "merged.ply"
    out = _run(EXAMPLES / "open3d_register.py", sequence.scan_paths[1], sequence.scan_paths[0], "--out", ply,
               cwd=tmp_path).stdout
    assert "inlier RMSE" in out and ply.stat().st_size > 1000


def test_benchmark_script(sequence, tmp_path):
    bench = EXAMPLES.parents[1] / "python" / "benchmarks" / "bench_register.py"
    out = _run(bench, sequence.root, "--pairs", "1", "--repeats", "1", cwd=tmp_path).stdout
    assert "Python adds" in out and "getFitnessScore" in out
