"""Reliability: damaged case files neither crash nor hang sph2d (docs/validation.md, "Reliability")."""

import subprocess
import sys

import pytest

from sphval import mutate


def _build(tmp_path, case, *sets):
    path = tmp_path / f"{case}.h5"
    args = [sys.executable, "-m", "sphval", "build", case, "--resolution", "coarse", "-o", str(path)]
    for s in sets:
        args += ["--set", s]
    r = subprocess.run(args, capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    return path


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
    ("wedge_free_fall", ("t_end=0.0005",), 100),
])
def test_damaged_case_files_end_with_exit_0_2_or_3(sph2d, tmp_path, case, sets, count):
    """A fixed seed, mutants of five kinds; each run ends within its limit with exit 0 (the
    damage hit bytes nothing reads), 2 (refused) or 3 (unstable): never a signal or a hang."""
    path = _build(tmp_path, case, *sets)
    summary = mutate.check(str(path), count=count, seed=17, workers=2, timeout=60, keep=str(tmp_path / "failed"))
    assert not summary.failures, summary.text()
    table = summary.table()
    # the checksums refuse what they cover: the particles' arrays, which are most of the file
    assert table.get("exit 2", 0) >= 0.7 * count, summary.text()
