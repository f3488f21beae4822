"""Semantic mutants: case files that are valid HDF5 with valid checksums but wrong content
(sphval.semantic; docs/validation.md, "Reliability")."""

import pathlib
import random
import subprocess

import h5py
import numpy as np
import pytest

from sphval import semantic

from runs import build_case

# The dry cylinder set up to meet the tank's wall within a short run: released 1.5 cm from it,
# moving towards it (contact from t = 0.021 s to the end, 0.03 s)
CYLINDER = ("t_end=0.03", "t1=0.05", "water_depth=0.05", "release_x=-0.15", "release_vx=-1")
CASES = {
    "tank": ("hydrostatic", ("t_end=0.02", "average_from=0.01")),
    # breadth/dx = 60: the damage is under test, not the accuracy
    "wedge": ("wedge_free_fall", ("t_end=0.0005", "breadth_over_dx=60")),
    "cylinder_restitution": ("cylinder_in_tank", CYLINDER + ("contact_law=restitution",)),
    "cylinder_penalty": ("cylinder_in_tank", CYLINDER + ("contact_law=penalty",)),
}


@pytest.fixture(scope="module")
def built(tmp_path_factory, sph2d):
    """Each case of CASES built once: name -> path."""
    folder = tmp_path_factory.mktemp("semantic-cases")
    out = {}
    for name, (case, sets) in CASES.items():
        out[name] = build_case(folder, case, *sets, name=f"{name}.h5")
    return out


def _files(folder: pathlib.Path) -> dict:
    """A mutant's folder as {name: bytes, or "fifo" / "dir"}."""
    out = {}
    for p in sorted(folder.iterdir()):
        out[p.name] = "fifo" if p.is_fifo() else "dir" if p.is_dir() else p.read_bytes()
    return out


def test_the_tree_writes_back_the_same_case(built, sph2d, tmp_path):
    """read_tree then write_tree, unmutated: sph2d sees the same case (`sph2d info` prints
    the same summary, parameters and plugins)."""
    for name, path in built.items():
        copy = tmp_path / f"{name}.h5"
        semantic.write_tree(semantic.read_tree(str(path)), str(copy))
        a, b = (subprocess.run([sph2d, "info", str(p)], capture_output=True, text=True, timeout=60)
                for p in (path, copy))
        assert a.returncode == b.returncode == 0, a.stderr + b.stderr
        assert a.stdout.splitlines()[1:] == b.stdout.splitlines()[1:], name  # the first line is the file name


def test_semantic_mutants_are_repeatable(built, tmp_path):
    """The same seed gives the same mutations, and the same bytes in the case file and the
    files beside it; another seed other mutations."""
    tree = semantic.read_tree(str(built["cylinder_penalty"]))
    ctx = semantic.Context.from_solver()
    runs = []
    for attempt, seed in enumerate((11, 11, 12)):
        deal = semantic.mutations(tree, random.Random(seed), ctx)
        labels, files = [], []
        for i in range(40):
            m = next(deal)
            folder = tmp_path / f"{attempt}-{i}"
            semantic.write_mutant(tree, m, folder)
            labels.append((m.cls, m.label, m.refuse, m.blame))
            files.append(_files(folder))
        runs.append((labels, files))
    assert runs[0] == runs[1]
    assert runs[0][0] != runs[2][0]
    original = tmp_path / "original.h5"
    semantic.write_tree(tree, str(original))
    assert all(f[semantic.CASE_NAME] != original.read_bytes() for f in runs[0][1])  # every one changed


def _superblock_version(path: pathlib.Path) -> int:
    data = path.read_bytes()
    assert data[:8] == b"\x89HDF\r\n\x1a\n"
    return data[8]


def _checksummed_datasets(path: pathlib.Path) -> list:
    """The datasets reached by hard links, each checked to carry Fletcher-32 and no
    variable-length type, and read whole (HDF5 verifies each chunk's checksum)."""
    seen = []
    with h5py.File(path, "r") as f:
        def visit(g):
            for name in g:
                if not isinstance(g.get(name, getlink=True), h5py.HardLink):
                    continue
                obj = g[name]
                if isinstance(obj, h5py.Group):
                    visit(obj)
                elif obj.is_virtual or obj.external:
                    continue
                else:
                    assert obj.fletcher32, obj.name
                    assert h5py.check_vlen_dtype(obj.dtype) is None, obj.name
                    string = h5py.check_string_dtype(obj.dtype)
                    assert string is None or string.length is not None, obj.name  # fixed-length
                    obj[()]
                    seen.append(obj.name)
        visit(f)
    return seen


@pytest.mark.parametrize("cls", semantic.CLASSES)
def test_each_class_writes_a_case_with_valid_checksums(built, sph2d, tmp_path, cls):
    """Every class's mutants open with h5py, keep superblock 3 and a Fletcher-32 checksum on
    every dataset stored in the file (external storage and virtual datasets, which the link
    class makes on purpose, store none), and `sph2d info` refuses none of them as damaged:
    what it refuses, it refuses for the content."""
    ctx = semantic.Context.from_solver()
    rng = random.Random(5)
    for name in ("tank", "cylinder_penalty"):
        tree = semantic.read_tree(str(built[name]))
        if cls not in semantic.applicable(tree):
            continue
        for i in range(12):
            m = semantic.MAKERS[cls](tree, rng, ctx)
            assert m.cls == cls
            folder = tmp_path / f"{name}-{i}"
            path = semantic.write_mutant(tree, m, folder)
            assert _superblock_version(path) == 3
            assert _checksummed_datasets(path)
            if any(e.kind == "fifo" for e in m.extras):
                continue  # `sph2d info` on a FIFO is what the judge's time limit is for
            r = subprocess.run([sph2d, "info", semantic.CASE_NAME], cwd=folder, capture_output=True, text=True,
                               timeout=60)
            assert r.returncode in (0, 2), (m.label, r.returncode, r.stderr)
            assert "cannot be read (damaged file?)" not in r.stderr, (m.label, r.stderr)
            if "checksums the file's metadata and datasets" in r.stderr:  # a dataset stored without its checksum
                assert cls == "link" and ("external storage" in m.label or "virtual" in m.label), (m.label, r.stderr)


def test_names():
    """A message names a field by its path, or in a list of its group's fields."""
    assert semantic.names("case.h5: /parameters/cfl = 0: must be > 0", "/parameters/cfl")
    assert semantic.names("case.h5: /particles/x[17] = nan: must be finite", "/particles/x")
    assert not semantic.names("/parameters/hydrostatic_init = 1 needs gravity_y < 0", "/parameters/h")
    assert not semantic.names("/particles/xx[1] = 0", "/particles/x")
    assert semantic.names("/bodies/0/cx, cy = -0.15, 1000: outside the domain", "/bodies/0/cy")
    assert semantic.names("/particles/vx[680] = 0, vy[680] = -1e+06: the speed", "/particles/vy")
    assert not semantic.names("/bodies/0/cx, cy = -0.15, 1000: outside the domain", "/bodies/0/angle")
    assert not semantic.names("/parameters/h = 0.0074 m is 1414 dx (dx = 5e-06 m): must be", "/parameters/dx")
    assert not semantic.names("/parameters: parameter 'cfl' = -1: must be > 0", "/parameters/cfl")
    assert semantic.names_in_words("/parameters: parameter 'cfl' = -1: must be > 0", "/parameters/cfl")
    assert not semantic.names_in_words("/plugins/eos: unknown eos plugin 'x'", "/plugins/kernel/id")


def test_the_judge_reads_the_output(built, sph2d, tmp_path):
    """A completed run of the unmutated tank passes; a NaN in a frame's pressure or an inf in
    a probe's series fails it; a NaN in a probe's series (no fluid there) does not."""
    tree = semantic.read_tree(str(built["tank"]))
    m = semantic.Mutation("extreme", "/title", "= 'x'", False, ("/title",))
    folder = tmp_path / "run"
    semantic.write_mutant(tree, m, folder)
    result, err = semantic.run_one(sph2d, folder, 120)
    assert result == "exit 0", err
    out = folder / "out.h5"
    assert semantic.judge(result, err, m, out, tree) == ("exit 0", True, "")
    assert semantic.judge("exit 0", "", semantic.Mutation("string", "/parameters/integrator", "", True, ()), out,
                          tree)[:2] == ("exit 0 refused by the format", False)
    with h5py.File(out, "r+") as f:
        f["series/probes/pressure"][0, 0] = np.nan
    assert semantic.check_output(out, tree, m) is None
    with h5py.File(out, "r+") as f:
        f["series/probes/pressure"][0, 0] = np.inf
    assert semantic.check_output(out, tree, m) == ("exit 0 non-finite", "/series/probes/pressure[0, 0]")
    with h5py.File(out, "r+") as f:
        f["series/probes/pressure"][0, 0] = 0.0
        last = sorted(f["frames"])[-1]
        f["frames"][last]["p"][3] = np.nan
    assert semantic.check_output(out, tree, m) == ("exit 0 non-finite", f"/frames/{last}/p")
    assert semantic.judge("exit 3", "", m, folder / "none.h5", tree)[:2] == ("exit 3 at set-up", False)
    assert semantic.judge("exit 2", "case.h5: /title = 'x': bad", m, out, tree) == ("exit 2", True, "")
    assert semantic.judge("exit 2", "case.h5: bad", m, out, tree)[:2] == ("exit 2 not naming the field", False)
    assert semantic.judge("signal 7", "", m, out, tree)[:2] == ("signal 7", False)


# a seed of its own for each case: the two cylinders have fields alike, so that one seed would
# draw the same damage to both
@pytest.mark.parametrize("name,count,seed", [("tank", 100, 25), ("wedge", 60, 26), ("cylinder_restitution", 70, 27),
                                             ("cylinder_penalty", 70, 28)])
def test_semantic_mutants_neither_crash_hang_nor_mislead(built, sph2d, tmp_path, name, count, seed):
    """A fixed seed, mutants of every class of damage the case has fields for (a series needs a
    free body): each run ends within its limit; exit 2 names the field changed; exit 0 is a
    completed run with finite results; exit 3 is an instability after set-up; and what the
    format refuses is refused (sphval.semantic's judge)."""
    summary = semantic.check(str(built[name]), count=count, seed=seed, workers=2, timeout=10,
                             keep=str(tmp_path / "failed"))
    assert not summary.failures, summary.text()
    table = summary.table()
    tree = semantic.read_tree(str(built[name]))
    for cls in semantic.applicable(tree):  # every class, dealt in rounds
        assert sum(table.get(cls, {}).values()) >= count // len(semantic.applicable(tree)), summary.text()


def _drawn(tree, cls, *texts):
    """The first mutation of a class whose label holds all the texts, from a seeded generator."""
    ctx = semantic.Context.from_solver()
    rng = random.Random(1)
    for _ in range(5000):
        m = semantic.MAKERS[cls](tree, rng, ctx)
        if all(t in m.label for t in texts):
            return m
    raise AssertionError(f"no {cls} mutation {texts} drawn")


def _attr(cls, path, value, refuse=False):
    return semantic.Mutation(cls, path, f"= {value!r}", refuse, (path,), semantic.set_attr(path, value))


# The issue's examples (issue 25), each judged as the random mutants are
EXAMPLES = [
    ("cylinder_restitution", lambda t: _attr("extreme", "/plugins/eos/c0", np.float64(1e300))),
    ("cylinder_restitution", lambda t: _attr("string", "/plugins/contact/id", "", refuse=True)),
    ("tank", lambda t: _attr("string", "/parameters/integrator", "verlet\0junk", refuse=True)),
    ("tank", lambda t: _attr("string", "/parameters/integrator", "symplectic" + "x" * 4000, refuse=True)),
    ("tank", lambda t: _attr("extreme", "/parameters/cfl", np.float64(1e-300))),
    ("tank", lambda t: _attr("extreme", "/parameters/dt_fixed", np.float64(1e-300))),
    ("tank", lambda t: _attr("extreme", "/parameters/dt_fixed", np.float64(1e-12))),
    ("tank", lambda t: _attr("extreme", "/parameters/h", np.float64(1e-300))),
    ("tank", lambda t: _attr("extreme", "/plugins/eos/c0", np.float64(1e-300))),
    ("tank", lambda t: _attr("extreme", "/plugins/eos/rho0", np.float64(1e300))),
    ("tank", lambda t: _attr("moved", "/parameters/hydrostatic_surface_y", np.float64(1e6))),
    ("cylinder_penalty", lambda t: _attr("extreme", "/bodies/0/vx", np.float64(1e300))),
    ("cylinder_penalty", lambda t: _attr("extreme", "/bodies/0/omega", np.float64(1e6))),
    ("cylinder_penalty", lambda t: _drawn(t, "moved", "/bodies/0/outline_y [", "moved by +1e+06 m")),
    ("cylinder_penalty", lambda t: _drawn(t, "series", "times [-1e300, 1e300] (linear)")),
    ("cylinder_penalty", lambda t: _drawn(t, "series", "1e-300 s apart")),
    ("tank", lambda t: _drawn(t, "plugin", "kernel/file = 'kernel.so': truncated")),
    ("tank", lambda t: _drawn(t, "plugin", "kernel/file = 'kernel.so': fifo")),
    ("tank", lambda t: _drawn(t, "plugin", "eos/file = 'eos.so': directory")),
    ("tank", lambda t: _drawn(t, "link", "/particles/x replaced by an external link to a copy")),
    ("tank", lambda t: _drawn(t, "link", "/particles/rho replaced by an external link to a FIFO")),
]


@pytest.mark.parametrize("k", range(len(EXAMPLES)))
def test_the_issues_examples_are_judged_right(built, sph2d, tmp_path, k):
    """Each damage the issue names, on the case it names: refused naming the field, or run
    to a finite, completed result (or an instability after set-up), within the time limit."""
    name, make = EXAMPLES[k]
    tree = semantic.read_tree(str(built[name]))
    m = make(tree)
    semantic.write_mutant(tree, m, tmp_path / "m")
    result, err = semantic.run_one(sph2d, tmp_path / "m", 10)
    outcome, ok, found = semantic.judge(result, err, m, tmp_path / "m" / "out.h5", tree)
    assert ok, (m.label, outcome, found or err)
