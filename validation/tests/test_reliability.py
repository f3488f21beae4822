"""Reliability: damaged case files neither crash nor hang sph2d (docs/validation.md, "Reliability")."""

import subprocess

import pytest

from sphval import mutate

from runs import assert_same_run, build_case, read_output




def test_mutants_are_repeatable():
    import random

    data = bytes(range(256)) * 8
    a = [mutate.mutant(data, random.Random(5)) for _ in range(3)]
    b = [mutate.mutant(data, random.Random(5)) for _ in range(3)]
    assert a == b and all(m[1] != data for m in a)


@pytest.mark.parametrize("case,sets,count", [
    ("hydrostatic", ("t_end=0.02", "average_from=0.01"), 500),
    # bodies, outlines, imposed motion series and a contact law's parameters
    ("cylinder_in_tank", ("t_end=0.002",), 150),
    ("wedge_free_fall", ("t_end=0.0005", "breadth_over_dx=60"), 100),  # breadth/dx = 60: the damage is under test, not the accuracy
])
def test_damaged_case_files_end_with_exit_0_2_or_3(sph2d, tmp_path, case, sets, count):
    """A fixed seed, mutants of five kinds; each run ends within its limit with exit 0 (the
    damage hit bytes nothing reads), 2 (refused) or 3 (unstable): never a signal or a hang."""
    path = build_case(tmp_path, case, *sets)
    summary = mutate.check(str(path), count=count, seed=17, workers=2, timeout=60, keep=str(tmp_path / "failed"))
    assert not summary.failures, summary.text()
    table = summary.table()
    # the checksums refuse what they cover: the particles' arrays, which are most of the file
    assert table.get("exit 2", 0) >= 0.7 * count, summary.text()


@pytest.mark.parametrize("case,sets,n_kills", [
    ("hydrostatic", ("t_end=4", "average_from=0.1", "output_interval=0.05"), 20),
    # a free body, an impulse contact law and the Verlet scheme, whose saved state is n - 1
    ("cylinder_in_tank", ("water=1", "t_end_wet=0.3", "integrator=verlet", "output_interval=0.01"), 4),
    # a free body and its outline's pressure integral, symplectic
    ("wedge_free_fall", ("t_end=0.02", "output_interval=0.001", "breadth_over_dx=60"), 4),
])
def test_kill_9_then_resume_gives_the_same_run_bit_for_bit(sph2d, tmp_path, case, sets, n_kills):
    """One run killed with SIGKILL at random moments (20 times for the tank), resumed after
    each kill: after every kill the file opens and holds every frame completed before it,
    whole; the run that finally completes has the frames, series and final state of an
    uninterrupted run, bit for bit (a resume of a resume included)."""
    import os
    import random
    import signal
    import time

    import numpy as np

    path = build_case(tmp_path, case, *sets)
    env = dict(os.environ, OMP_WAIT_POLICY="passive")
    ref = tmp_path / "ref.h5"
    r = subprocess.run([sph2d, "run", str(path), "-o", str(ref), "--quiet", "--threads", "2"],
                       capture_output=True, text=True, timeout=300, env=env)
    assert r.returncode == 0, r.stderr
    ref_frames = read_output(ref)[0]
    assert not (tmp_path / "ref.restart.h5").exists()  # a completed run leaves none

    out, restart = tmp_path / "out.h5", tmp_path / "out.restart.h5"
    rng = random.Random(20261217)
    kills, seen_frames = 0, 0
    cmd = [sph2d, "run", str(path), "-o", str(out), "--quiet", "--threads", "2"]
    while True:
        p = subprocess.Popen(cmd, stderr=subprocess.PIPE, text=True, env=env)
        if kills < n_kills:
            t0 = time.time()
            while not restart.exists() and p.poll() is None and time.time() - t0 < 60:
                time.sleep(0.005)
            time.sleep(rng.uniform(0.0, 0.15))
            if p.poll() is None:
                p.send_signal(signal.SIGKILL)
                kills += 1
        err = p.communicate(timeout=300)[1]
        if p.returncode == 0:
            break
        assert p.returncode == -signal.SIGKILL, err
        frames, _ = read_output(out)[:2]  # opens; every frame in it reads whole
        for name, (t, step, fields) in frames.items():
            rt, rstep, rfields = ref_frames[name]
            assert (t, step) == (rt, rstep)
            assert all(np.array_equal(fields[k], rfields[k]) for k in fields), name
        seen_frames = max(seen_frames, len(frames))
        cmd = [sph2d, "run", "--resume", str(out), "--quiet", "--threads", str(rng.choice((1, 2)))]
    assert kills == n_kills
    assert_same_run(read_output(out), read_output(ref))
    assert not restart.exists()
    # a completed run is not resumed again
    r = subprocess.run([sph2d, "run", "--resume", str(out), "--quiet"], capture_output=True, text=True, timeout=60)
    assert r.returncode == 2 and "completed: nothing to resume" in r.stderr, r.stderr


def test_a_read_only_output_folder_is_exit_1_with_the_path_and_reason(sph2d, tmp_path, io_fault):
    import os

    path = build_case(tmp_path, "hydrostatic", "t_end=0.02", "average_from=0.01")
    ro = tmp_path / "ro"
    ro.mkdir()
    env = dict(os.environ, LD_PRELOAD=io_fault, SPH2D_FAULT_READONLY=str(ro))
    r = subprocess.run([sph2d, "run", str(path), "-o", str(ro / "out.h5"), "--quiet"],
                       capture_output=True, text=True, timeout=120, env=env)
    assert r.returncode == 1, r.stderr
    assert f"{ro / 'out.h5'}: cannot create: Read-only file system" in r.stderr
    assert list(ro.iterdir()) == []


def test_a_full_disk_is_exit_1_the_frames_stay_readable_and_the_run_resumes(sph2d, tmp_path, io_fault):
    """The disk fills up after N bytes, for N across the whole run: each run stops with exit 1
    naming the file and "No space left on device"; its output opens with every frame it holds
    whole (those of the uninterrupted run, bit for bit), and once there is space again,
    `--resume` finishes it with the uninterrupted run's result."""
    import os

    import numpy as np

    path = build_case(tmp_path, "hydrostatic", "t_end=1", "average_from=0.1", "output_interval=0.05")
    ref = tmp_path / "ref.h5"
    r = subprocess.run([sph2d, "run", str(path), "-o", str(ref), "--quiet", "--no-restart"],
                       capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    ref_frames, ref_series = read_output(ref)[:2]
    total = ref.stat().st_size * 3  # the output, its restart file and their rewrites
    resumed = 0
    for k, budget in enumerate(np.linspace(2e4, total, 12).astype(int)):
        out = tmp_path / f"full{k}.h5"
        env = dict(os.environ, LD_PRELOAD=io_fault, SPH2D_FAULT_WRITE_BUDGET=str(budget))
        r = subprocess.run([sph2d, "run", str(path), "-o", str(out), "--quiet"], capture_output=True,
                           text=True, timeout=300, env=env)
        if r.returncode == 0:
            continue  # the budget outlasted the run
        assert r.returncode == 1, r.stderr
        assert "No space left on device" in r.stderr and str(tmp_path) in r.stderr, r.stderr
        if not out.exists():
            continue  # it could not even be created: nothing to read
        frames, _ = read_output(out)[:2]
        for name, (t, step, fields) in frames.items():
            assert (t, step) == ref_frames[name][:2]
            assert all(np.array_equal(v, ref_frames[name][2][f]) for f, v in fields.items())
        if (tmp_path / f"full{k}.restart.h5").exists():
            r = subprocess.run([sph2d, "run", "--resume", str(out), "--quiet"], capture_output=True,
                               text=True, timeout=300)
            assert r.returncode == 0, r.stderr
            frames, series = read_output(out)[:2]
            assert sorted(frames) == sorted(ref_frames)
            assert all(np.array_equal(frames[n][2]["x"], ref_frames[n][2]["x"]) for n in frames)
            assert all(np.array_equal(v, ref_series[s], equal_nan=v.dtype.kind == "f")
                       for s, v in series.items())
            resumed += 1
    assert resumed >= 6


def test_valgrind_finds_no_error_in_a_coarse_run(sph2d, tmp_path):
    """memcheck on the coarse tank, two threads: no invalid access or uninitialised use, and
    nothing definitely or indirectly lost (libgomp's thread set-up keeps one block, which
    memcheck calls possibly lost)."""
    import os
    import shutil

    if os.environ.get("SPH2D_SANITIZE") == "1":
        pytest.skip("this build runs under ASan, which valgrind cannot run (ASan checks the same)")
    valgrind = shutil.which("valgrind")
    assert valgrind, "valgrind is missing: `make deps` installs it"
    path = build_case(tmp_path, "hydrostatic", "t_end=0.01", "average_from=0.005")
    r = subprocess.run([valgrind, "--error-exitcode=9", "--leak-check=full",
                        "--errors-for-leak-kinds=definite,indirect", sph2d, "run", str(path), "-o",
                        str(tmp_path / "out.h5"), "--quiet", "--threads", "2"],
                       capture_output=True, text=True, timeout=600,
                       env=dict(os.environ, OMP_WAIT_POLICY="passive"))
    assert r.returncode == 0, r.stderr[-4000:]
    assert "ERROR SUMMARY: 0 errors" in r.stderr


def test_converting_damaged_format_1_files_never_crashes_or_hangs_sph2d(sph2d, tmp_path):
    """`sph2d convert` reads files without checksums, which HDF5 may crash or loop on: the
    conversion runs in a child process with a time limit, so each damaged copy ends with exit 0
    or 2 (and no half-written NEW.h5), whatever HDF5 does."""
    import os
    import random

    import h5py

    path = build_case(tmp_path, "hydrostatic", "t_end=0.01", "average_from=0.005")
    old = tmp_path / "format1.h5"
    with h5py.File(path, "r") as src, h5py.File(old, "w") as dst:  # h5py's defaults: format 1
        for g in src:
            src.copy(src[g], dst, name=g)
        dst.attrs["format_version"] = 1
        dst.attrs["title"] = "format 1"
        for name in list(dst["particles"]):
            data = dst["particles"][name][...]
            del dst["particles"][name]
            dst["particles"].create_dataset(name, data=data).attrs["units"] = "1"
    data = old.read_bytes()
    rng = random.Random(3)
    env = dict(os.environ, SPH2D_CONVERT_TIMEOUT="5")
    seen = set()
    for i in range(120):
        kind, b = mutate.mutant(data, rng)
        m, new = tmp_path / "m.h5", tmp_path / "new.h5"
        m.write_bytes(b)
        new.unlink(missing_ok=True)
        r = subprocess.run([sph2d, "convert", str(m), str(new)], capture_output=True, text=True, timeout=60, env=env)
        assert r.returncode in (0, 2), (i, kind, r.returncode, r.stderr)
        assert (r.returncode == 0) == new.exists(), (i, kind, r.stderr)
        seen.add(r.returncode)
    assert seen == {0, 2}
