"""`make install` and an out-of-tree plugin: the README's example builds with pkg-config and loads."""

import csv
import io
import os
import re
import subprocess

import pytest

from conftest import REPO


@pytest.fixture(scope="module")
def prefix(tmp_path_factory, build_dir):
    dest = tmp_path_factory.mktemp("prefix")
    r = subprocess.run(["make", "-s", "-C", str(REPO), "install", f"PREFIX={dest}", f"BUILD={build_dir}"],
                       capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stdout + r.stderr
    return dest


def test_install_tree(prefix):
    for rel in ["bin/sph2d", "lib/libsph2d.so", "lib/libsph2d.so.2", "include/sph2d/plugin.h", "include/sph2d/sph2d.h",
                "lib/pkgconfig/sph2d.pc", "lib/sph2d/plugins/kernel-wendland.so"]:
        assert (prefix / rel).exists(), rel
    r = subprocess.run([str(prefix / "bin/sph2d"), "plugins"], capture_output=True, text=True)
    assert r.returncode == 0
    # the installed binary finds the installed plugins, not the build tree's
    assert str(prefix / "lib/sph2d/plugins") in r.stdout
    assert r.stdout.count(".so") == 8


def test_the_library_has_a_soname(prefix):
    """The installed binary records the soname, so a library of another API is not taken."""
    r = subprocess.run(["readelf", "-d", str(prefix / "lib/libsph2d.so.2")], capture_output=True, text=True)
    assert "(SONAME)" in r.stdout and "[libsph2d.so.2]" in r.stdout, r.stdout
    r = subprocess.run(["readelf", "-d", str(prefix / "bin/sph2d")], capture_output=True, text=True)
    assert "Shared library: [libsph2d.so.2]" in r.stdout, r.stdout
    assert os.path.islink(prefix / "lib/libsph2d.so") and os.readlink(prefix / "lib/libsph2d.so") == "libsph2d.so.2"


def test_readme_plugin_builds_out_of_tree(prefix, tmp_path):
    readme = (REPO / "README.md").read_text()
    code = re.search(r"```c\n(.*?)```", readme, re.S).group(1)
    src = tmp_path / "eos_linear.c"
    src.write_text(code)
    env = dict(os.environ, PKG_CONFIG_PATH=str(prefix / "lib/pkgconfig"))
    cflags = subprocess.run(["pkg-config", "--cflags", "sph2d"], capture_output=True, text=True,
                            env=env, check=True).stdout.split()
    assert f"-I{prefix}/include" in cflags
    so = tmp_path / "eos-linear.so"
    makefile = re.search(r"```make\n(.*?)```", readme, re.S).group(1)
    assert len(makefile.strip().splitlines()) == 3
    (tmp_path / "Makefile").write_text(makefile)
    r = subprocess.run(["make", "-C", str(tmp_path)], capture_output=True, text=True, env=dict(env, CFLAGS="-Werror"))
    assert r.returncode == 0 and so.is_file(), r.stdout + r.stderr
    # the installed sph2d's conformance checks pass for the README's plugin, every row
    r = subprocess.run([str(prefix / "bin/sph2d"), "check-plugin", str(so)], capture_output=True, text=True)
    assert r.returncode == 0, r.stdout + r.stderr
    rows = list(csv.DictReader(io.StringIO(r.stdout)))
    assert len(rows) >= 8 and {row["passed"] for row in rows} <= {"1", ""} and "1" in {row["passed"] for row in rows}
    r = subprocess.run([str(prefix / "bin/sph2d"), "plugins", "--plugin-path", str(tmp_path)],
                       capture_output=True, text=True)
    assert r.returncode == 0
    line = next(l for l in r.stdout.splitlines() if "eos-linear.so" in l)
    abi = re.search(r"plugin ABI (\d+\.\d+)", subprocess.run([str(prefix / "bin/sph2d"), "--version"],
                                                           capture_output=True, text=True).stdout).group(1)
    assert line.split()[:4] == ["eos", "linear", "1.0.0", abi]
