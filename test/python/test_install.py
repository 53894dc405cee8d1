"""`cmake --install` puts the package where Debian's python3 finds it for the prefix, and the
installed module loads its libraries by RUNPATH (no PYTHONPATH, no LD_LIBRARY_PATH)."""
import os
import re
import subprocess
import sys


def _cache(build_dir, name):
    text = (build_dir / "CMakeCache.txt").read_text()
    return re.search(rf"^{name}:[A-Z]+=(.*)$", text, re.M).group(1)


def _interpreter(build_dir):
    return (build_dir / "python" / "interpreter.txt").read_text().strip()  # python/CMakeLists.txt writes it


def test_install_dir_is_on_debian_python_path_for_usr_local(build_dir):
    rel = _cache(build_dir, "PWCLO_PYTHON_INSTALL_DIR")
    python = _interpreter(build_dir)
    # the folders this interpreter searches for prefix /usr/local (Debian: /usr/local/lib/python3.X/dist-packages)
    out = subprocess.run([python, "-c", "import site; print('\\n'.join(site.getsitepackages(['/usr/local'])))"],
                         check=True, capture_output=True, text=True, env={}).stdout.split()
    assert os.path.join("/usr/local", rel) in out, (rel, out)
    path = subprocess.run([python, "-c", "import sys; print('\\n'.join(sys.path))"], check=True,
                          capture_output=True, text=True, env={}).stdout.split()
    if _cache(build_dir, "CMAKE_INSTALL_PREFIX") == "/usr/local":
        assert os.path.join("/usr/local", rel) in path, (rel, path)


def test_installed_module_imports_without_environment(build_dir, tmp_path):
    prefix = tmp_path / "prefix"
    subprocess.run(["cmake", "--install", str(build_dir), "--prefix", str(prefix)], check=True,
                   stdout=subprocess.DEVNULL)
    rel = _cache(build_dir, "PWCLO_PYTHON_INSTALL_DIR")
    assert (prefix / rel / "pcl_pwclo" / "__init__.pyi").exists()
    # site.getsitepackages([prefix]) is what python3 searches for a prefix: the package must be in one
    # of them; the check imports it from there in a clean environment, from another folder.
    code = (
        "import site, sys\n"
        f"dirs = site.getsitepackages([{str(prefix)!r}])\n"
        "for d in dirs: site.addsitedir(d)\n"
        "import pcl_pwclo\n"
        "assert any(pcl_pwclo.__file__.startswith(d) for d in dirs), pcl_pwclo.__file__\n"
        "import numpy as np\n"
        "m = pcl_pwclo.kitti_metric(np.tile(np.eye(4), (3, 1, 1)), np.tile(np.eye(4), (3, 1, 1)))\n"
        "assert m['frames'] == 3\n"
        "reg = pcl_pwclo.Registration(threads=1)\n"
        "print(pcl_pwclo.__file__)\n"
    )
    python = _interpreter(build_dir)
    out = subprocess.run([python, "-c", code], check=True, capture_output=True, text=True, env={}, cwd=tmp_path)
    assert str(prefix) in out.stdout
    assert sys.version_info.major == 3
