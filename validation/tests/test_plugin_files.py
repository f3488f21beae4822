"""The plugin loader against files that are not plugins (a shared object cut short, a FIFO, a
folder named *.so) from every way a path arrives, the SPH2D_* environment variables, and a
signal while a case's plugins load."""

import os
import shutil
import signal
import sys
import subprocess

import h5py
import numpy as np
import pytest

from sphval import casefile

# A hang guard, not a measurement: a FIFO used to block the loader for ever.
HANG = 120


def run(sph2d, *args, env=None, **kw):
    e = dict(os.environ, SPH2D_PLUGIN_PATH="")
    e.update(env or {})
    return subprocess.run([sph2d, *args], capture_output=True, text=True, timeout=HANG, env=e, **kw)


@pytest.fixture(scope="module")
def coarse_case(tmp_path_factory, sph2d):
    """The coarse hydrostatic tank, as `sphval build` writes it."""
    path = tmp_path_factory.mktemp("case") / "case.h5"
    subprocess.run([sys.executable, "-m", "sphval", "build", "hydrostatic", "--resolution",
                    "coarse", "-o", str(path)], check=True, capture_output=True, timeout=HANG)
    return path


def with_kernel_file(case, dst, value, kernel_id=None):
    """A copy of `case` whose /plugins/kernel/file is `value` (and id `kernel_id`): written as
    sphval writes strings (fixed-length UTF-8), so the copy passes the case's checks."""
    shutil.copy(case, dst)
    with h5py.File(dst, "r+") as f:
        g = f["plugins/kernel"]
        for name, text in [("file", value), ("id", kernel_id)]:
            if text is None:
                continue
            raw = text.encode()
            if name in g.attrs:
                del g.attrs[name]
            g.attrs.create(name, np.array(raw, dtype=f"S{len(raw)}"),
                           dtype=h5py.string_dtype("utf-8", len(raw)))
    return dst


def refused(stdout):
    """{file: reason} of the `refused:` list of `sph2d plugins`."""
    out, seen = {}, False
    for line in stdout.splitlines():
        if line == "refused:":
            seen = True
        elif seen and line.startswith("  "):
            path, _, why = line.strip().partition(": ")
            out[path] = why
    return out


def real_plugin(build_dir):
    return build_dir / "plugins" / "kernel-wendland.so"


def refused_from_every_path(sph2d, coarse_case, tmp_path, folder, bad, reason_ok):
    """`bad`, in plugin folder `folder`, must be listed as refused by `sph2d plugins` with a
    reason `reason_ok` accepts and skipped by a run, from --plugin-path and from
    SPH2D_PLUGIN_PATH; a case naming it as /plugins/kernel/file must end with exit 2 before
    any output.  Returns that case and its run's stderr."""
    for args, env in [(["--plugin-path", str(folder)], None), ([], {"SPH2D_PLUGIN_PATH": str(folder)})]:
        r = run(sph2d, "plugins", *args, env=env)
        assert r.returncode == 0, r.stderr  # not SIGBUS (-7), not a hang
        assert reason_ok(refused(r.stdout)[str(bad)]), r.stdout
        assert "wendland" in r.stdout  # the stock plugins still load
        r = run(sph2d, "run", str(coarse_case), "-o", str(tmp_path / "o.h5"), "--overwrite", "--quiet",
                "--max-steps", "2", *args, env=env)
        assert r.returncode == 0, r.stderr
    case = with_kernel_file(coarse_case, tmp_path / "case.h5", str(bad))
    r = run(sph2d, "run", str(case), "-o", str(tmp_path / "o2.h5"), "--quiet")
    assert r.returncode == 2, r.stderr
    assert not (tmp_path / "o2.h5").exists()
    return case, r.stderr


@pytest.mark.parametrize("fraction", [None, 0.25, 0.4, 0.5])
def test_a_truncated_plugin_is_refused_with_its_reason_from_every_path(sph2d, build_dir, coarse_case,
                                                                       tmp_path, fraction):
    whole = real_plugin(build_dir).read_bytes()
    cut = 1000 if fraction is None else int(len(whole) * fraction)
    folder = tmp_path / "plugins"
    folder.mkdir()
    so = folder / "cut.so"
    so.write_bytes(whole[:cut])
    why = "not a loadable shared object: truncated"
    case, err = refused_from_every_path(sph2d, coarse_case, tmp_path, folder, so,
                                        lambda reason: reason.startswith(why))
    assert f"{case}: /plugins/kernel/file = '{so}': {why}" in err
    assert f"the file has {cut} bytes" in err


def test_a_fifo_named_like_a_plugin_is_refused_at_once(sph2d, coarse_case, tmp_path):
    folder = tmp_path / "plugins"
    folder.mkdir()
    fifo = folder / "x.so"
    os.mkfifo(fifo)  # `sph2d plugins` and `run` used to wait for a writer for ever
    why = "not a regular file (a FIFO)"
    case, err = refused_from_every_path(sph2d, coarse_case, tmp_path, folder, fifo, lambda reason: reason == why)
    assert f"{case}: /plugins/kernel/file = '{fifo}': {why}" in err


def test_a_folder_named_like_a_plugin_is_refused(sph2d, coarse_case, tmp_path):
    folder = tmp_path / "plugins"
    (folder / "y.so").mkdir(parents=True)
    r = run(sph2d, "plugins", "--plugin-path", str(folder))
    assert r.returncode == 0, r.stderr
    assert refused(r.stdout)[str(folder / "y.so")] == "not a regular file (a directory)"
    # a relative `file` is named as the case holds it, then the file it resolved to
    case = with_kernel_file(coarse_case, tmp_path / "case.h5", "plugins/y.so")
    r = run(sph2d, "run", str(case), "-o", str(tmp_path / "o.h5"), "--quiet", cwd=tmp_path)
    assert r.returncode == 2, r.stderr
    assert (f"{case}: /plugins/kernel/file = 'plugins/y.so' ({folder / 'y.so'}): "
            "not a regular file (a directory)") in r.stderr


@pytest.mark.parametrize("name,value,command,accepted", [
    ("SPH2D_PAIR_LOOP", "bogus", "run", "'base'"),
    ("SPH2D_PAIR_LOOP", "BASE", "run", "'base'"),
    ("SPH2D_CONVERT_TIMEOUT", "abc", "convert", "a number of seconds > 0"),
    ("SPH2D_CONVERT_TIMEOUT", "0", "convert", "a number of seconds > 0"),
    ("SPH2D_CONVERT_TIMEOUT", "5s", "convert", "a number of seconds > 0"),
    ("SPH2D_CONVERT_TIMEOUT", "nan", "convert", "a number of seconds > 0"),
    ("SPH2D_VERBOSE", "yes", "plugins", "takes 1"),
    ("SPH2D_VERBOSE", "yes", "run", "takes 1"),
    ("SPH2D_PLUGIN_PATH", "/nonexistent", "plugins", "folders separated by ':'"),
    ("SPH2D_PLUGIN_PATH", "CASE", "run", "folders separated by ':'"),
])
def test_an_environment_variable_sph2d_cannot_use_is_exit_2_naming_it(sph2d, coarse_case, tmp_path,
                                                                      name, value, command, accepted):
    value = str(coarse_case) if value == "CASE" else value  # a file, not a folder
    out = tmp_path / "out.h5"
    args = {"run": ["run", str(coarse_case), "-o", str(out), "--quiet", "--max-steps", "2"],
            "convert": ["convert", str(coarse_case), str(out)], "plugins": ["plugins"]}[command]
    r = run(sph2d, *args, env={name: value})
    assert r.returncode == 2, r.stderr
    assert name in r.stderr and f"'{value}'" in r.stderr and accepted in r.stderr, r.stderr
    assert not out.exists()


@pytest.mark.parametrize("name,value,command", [
    ("SPH2D_PAIR_LOOP", "base", "run"), ("SPH2D_PAIR_LOOP", "", "run"),
    ("SPH2D_VERBOSE", "1", "plugins"), ("SPH2D_VERBOSE", "0", "plugins"),
    ("SPH2D_PLUGIN_PATH", "", "plugins"), ("SPH2D_PLUGIN_PATH", "::", "plugins"),
])
def test_the_accepted_values_still_work(sph2d, coarse_case, tmp_path, name, value, command):
    args = {"run": ["run", str(coarse_case), "-o", str(tmp_path / "o.h5"), "--quiet", "--max-steps", "2"],
            "plugins": ["plugins"]}[command]
    r = run(sph2d, *args, env={name: value})
    assert r.returncode == 0, r.stderr


def test_a_plugin_path_that_is_not_a_folder_is_exit_2(sph2d, coarse_case, build_dir):
    so = real_plugin(build_dir)
    r = run(sph2d, "plugins", "--plugin-path", str(so))  # a plugin, not its folder
    assert r.returncode == 2
    assert f"--plugin-path: '{so}' is not a folder" in r.stderr


@pytest.mark.parametrize("sig,code", [(signal.SIGTERM, 143), (signal.SIGINT, 130)])
def test_a_signal_while_the_case_plugins_load_is_exit_128_plus_it(sph2d, build_dir, coarse_case,
                                                                  tmp_path, sig, code):
    # the fixture's create() waits for a signal, then fails as an interrupted call does: the
    # failure it causes must not hide the signal behind exit 2
    fixture = build_dir / "tests" / "plugins" / "wait_create.so"
    assert fixture.exists(), "make build/tests/plugins/wait_create.so"
    case = with_kernel_file(coarse_case, tmp_path / "case.h5", str(fixture), kernel_id="wait_create")
    p = subprocess.Popen([sph2d, "run", str(case), "-o", str(tmp_path / "o.h5"), "--quiet"],
                         stderr=subprocess.PIPE, text=True, env=dict(os.environ, SPH2D_PLUGIN_PATH=""))
    try:
        line = p.stderr.readline()
        assert "create() waits for a signal" in line, line
        p.send_signal(sig)
        rest = p.communicate(timeout=HANG)[1]
    finally:
        p.kill()
        p.wait()
    assert p.returncode == code, line + rest
