"""Output files: no failure of a run, and no other run, destroys what is already written
(docs/case-format.md, "Output file"; docs/validation.md, "Reliability")."""

import os
import random
import signal
import stat
import subprocess
import time

import numpy as np
import pytest

from runs import assert_same_run, build_case, read_output




def _run(sph2d, *args, timeout=300, env=None):
    return subprocess.run([sph2d, "run", *map(str, args), "--quiet"], capture_output=True, text=True,
                          timeout=timeout, env=env)


def _leftovers(folder):
    return sorted(p.name for p in folder.iterdir() if ".partial-" in p.name)


@pytest.fixture(scope="module")
def tank(tmp_path_factory):
    """A coarse tank: a short run (`short`) and one long enough to be caught running (`long`)."""
    d = tmp_path_factory.mktemp("tank")
    return {"short": build_case(d, "hydrostatic", "t_end=0.05", "average_from=0.01", name="short.h5"),
            "long": build_case(d, "hydrostatic", "t_end=3", "average_from=0.1", "output_interval=0.05",
                           name="long.h5")}


def test_a_second_run_never_touches_an_output_another_run_writes(sph2d, tank, tmp_path):
    """While run A writes out.h5, run B on the same output is refused (exit 2) with and
    without --overwrite, before it writes anything: A then completes with the output of an
    uninterrupted run, bit for bit, and no file of B is left."""
    ref = tmp_path / "ref.h5"
    assert _run(sph2d, tank["long"], "-o", ref).returncode == 0
    out = tmp_path / "out.h5"
    a = subprocess.Popen([sph2d, "run", str(tank["long"]), "-o", str(out), "--quiet"],
                         stderr=subprocess.PIPE, text=True)
    t0 = time.time()
    while not (tmp_path / "out.restart.h5").exists() and a.poll() is None and time.time() - t0 < 60:
        time.sleep(0.005)
    assert a.poll() is None, "run A ended before the test could start run B"
    size = out.stat().st_size
    for extra in (["--overwrite"], []):
        b = _run(sph2d, tank["short"], "-o", out, *extra)
        assert b.returncode == 2, b.stderr
        want = "being written by another sph2d run" if extra else "exists (use --overwrite"
        assert want in b.stderr, b.stderr
        assert out.stat().st_size >= size  # B truncated nothing
    # nor a resume of it while it runs
    b = subprocess.run([sph2d, "run", "--resume", str(out), "--quiet"], capture_output=True, text=True,
                       timeout=60)
    assert b.returncode == 2 and "being written by another sph2d run" in b.stderr, b.stderr
    assert a.poll() is None, "run A ended before run B was tried: make the long tank longer"
    assert a.wait(timeout=300) == 0, a.stderr.read()
    result = read_output(out)
    assert result[2] == "completed"
    assert_same_run(result, read_output(ref))
    assert _leftovers(tmp_path) == []


@pytest.mark.parametrize("how", ["itself", "symlink", "hard link", "restart file", "xdmf sidecar"])
def test_the_output_may_not_be_the_case_file(sph2d, tmp_path, how):
    """-o naming the case file (directly, through a symbolic or a hard link), or an output
    whose restart file or XDMF sidecar would be the case file, is refused with --overwrite
    too (exit 2), and the case file keeps its bytes."""
    case = build_case(tmp_path, "hydrostatic", "t_end=0.02", "average_from=0.01", name="case.h5")
    data = case.read_bytes()
    if how == "itself":
        out = case
    elif how == "symlink":
        out = tmp_path / "link.h5"
        out.symlink_to(case.name)
    elif how == "hard link":
        out = tmp_path / "hard.h5"
        os.link(case, out)
    elif how == "restart file":
        os.rename(case, tmp_path / "x.restart.h5")
        case, out = tmp_path / "x.restart.h5", tmp_path / "x.h5"
    else:
        os.rename(case, tmp_path / "y.xdmf")
        case, out = tmp_path / "y.xdmf", tmp_path / "y.h5"
    r = _run(sph2d, case, "-o", out, "--overwrite")
    assert r.returncode == 2, r.stderr
    assert "itself: sph2d does not write over its input" in r.stderr, r.stderr
    assert case.read_bytes() == data
    assert _leftovers(tmp_path) == []


def _odd_targets(tmp_path):
    """Paths that are not regular files: a FIFO, a folder, a symbolic link to a FIFO, and a
    character device node where this user may make one (root, as in CI)."""
    fifo = tmp_path / "fifo.h5"
    os.mkfifo(fifo)
    folder = tmp_path / "folder.h5"
    folder.mkdir()
    link = tmp_path / "link.h5"
    link.symlink_to(fifo.name)
    targets = [fifo, folder, link]
    dev = tmp_path / "null.h5"
    try:
        os.mknod(dev, stat.S_IFCHR | 0o600, os.makedev(1, 3))
        targets.append(dev)
    except PermissionError:
        pass
    return targets


def test_overwrite_replaces_only_regular_files(sph2d, tank, tmp_path):
    """--overwrite onto a FIFO, a folder, a link to a FIFO or a device node is refused
    (exit 2, naming what it is) without opening it (no hang) and leaves it in place."""
    for target in _odd_targets(tmp_path):
        before = os.lstat(target)
        r = _run(sph2d, tank["short"], "-o", target, "--overwrite", timeout=60)
        assert r.returncode == 2, (target, r.stderr)
        assert "sph2d replaces only regular files" in r.stderr, r.stderr
        after = os.lstat(target)
        assert (after.st_mode, after.st_ino) == (before.st_mode, before.st_ino), target
    assert _leftovers(tmp_path) == []


def test_a_failed_overwrite_leaves_the_completed_output_as_it_was(sph2d, tank, tmp_path, io_fault):
    """A run with --overwrite whose writes fail before its first frame is whole (a full disk
    after N bytes, for several N; a read-only folder) ends with exit 1, and the completed
    output it was to replace keeps every byte, as do its sidecars; nothing of the failed
    run is left."""
    out = tmp_path / "out.h5"
    assert _run(sph2d, tank["short"], "-o", out, "--no-restart").returncode == 0
    keep = {p: p.read_bytes() for p in (out, tmp_path / "out.xdmf")}
    failed = 0
    for budget in (0, 2000, 20000, 60000):
        env = dict(os.environ, LD_PRELOAD=io_fault, SPH2D_FAULT_WRITE_BUDGET=str(budget))
        r = _run(sph2d, tank["short"], "-o", out, "--overwrite", env=env)
        if r.returncode == 0:
            break  # the budget outlasted the first frame: the run replaced it, as asked
        assert r.returncode == 1 and "No space left on device" in r.stderr, r.stderr
        assert {p: p.read_bytes() for p in keep} == keep, budget
        assert _leftovers(tmp_path) == []
        failed += 1
    assert failed >= 2
    env = dict(os.environ, LD_PRELOAD=io_fault, SPH2D_FAULT_READONLY=str(tmp_path))
    for p, data in keep.items():
        p.write_bytes(data)
    r = _run(sph2d, tank["short"], "-o", out, "--overwrite", env=env)
    assert r.returncode == 1 and "Read-only file system" in r.stderr, r.stderr
    assert {p: p.read_bytes() for p in keep} == keep


@pytest.mark.parametrize("case,sets,n_stops", [
    ("hydrostatic", ("t_end=3", "average_from=0.1", "output_interval=0.05"), 6),
    # a free body and its outline's pressure integral
    ("wedge_free_fall", ("t_end=0.02", "output_interval=0.001", "breadth_over_dx=60"), 4),
])
def test_sigint_or_sigterm_then_resume_gives_the_same_run_bit_for_bit(sph2d, tmp_path, case, sets, n_stops):
    """A run stopped by SIGINT or SIGTERM (exit 130, 143) at random moments and resumed each
    time: after every stop the file holds frames of the uninterrupted run only, and the run
    that finally completes has its frames, series and final state, bit for bit (no frame at
    the interrupt time, no renumbered frames)."""
    path = build_case(tmp_path, case, *sets)
    env = dict(os.environ, OMP_WAIT_POLICY="passive")
    ref = tmp_path / "ref.h5"
    assert _run(sph2d, path, "-o", ref, "--threads", "2", env=env).returncode == 0
    ref_run = read_output(ref)
    out, restart = tmp_path / "out.h5", tmp_path / "out.restart.h5"
    rng = random.Random(20261222)
    stops = 0
    cmd = [sph2d, "run", str(path), "-o", str(out), "--quiet", "--threads", "2"]
    while True:
        p = subprocess.Popen(cmd, stderr=subprocess.PIPE, text=True, env=env)
        sig = (signal.SIGINT, signal.SIGTERM)[stops % 2]
        if stops < n_stops:
            t0 = time.time()
            while not restart.exists() and p.poll() is None and time.time() - t0 < 60:
                time.sleep(0.005)
            time.sleep(rng.uniform(0.02, 0.3))
            if p.poll() is None:
                p.send_signal(sig)
                stops += 1
        err = p.communicate(timeout=300)[1]
        if p.returncode == 0:
            break
        assert p.returncode == (130 if sig == signal.SIGINT else 143), err
        frames, _, status = read_output(out)
        assert status == "interrupted"
        for name, (t, step, fields) in frames.items():
            assert (t, step) == ref_run[0][name][:2], name  # no frame at the interrupt time
            assert all(np.array_equal(v, ref_run[0][name][2][k]) for k, v in fields.items()), name
        cmd = [sph2d, "run", "--resume", str(out), "--quiet", "--threads", str(rng.choice((1, 2)))]
    assert stops == n_stops
    assert_same_run(read_output(out), ref_run)
    assert not restart.exists()
