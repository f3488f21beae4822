"""Files that are valid HDF5 with valid checksums but wrong content, read by sph2d: links and
datasets that read other files, strings that are empty or hold a NUL, values too long for a
message (docs/case-format.md, "Case file", "Checksums" and the conventions)."""

import os
import shutil
import signal
import subprocess
import time

import h5py
import numpy as np
import pytest

from runs import build_case

REASON = "sph2d reads only objects stored in the file itself"
NUL_REASON = "nothing but padding may follow a NUL"


def _run(sph2d, *args, timeout=120):
    """sph2d with args; the timeout only ends a hang (the run is then a failure)."""
    return subprocess.run([sph2d, *args], capture_output=True, text=True, timeout=timeout)


@pytest.fixture(scope="module")
def built(tmp_path_factory):
    """Coarse case files of sphval build: a tank with probes, the dry cylinder with a contact law."""
    d = tmp_path_factory.mktemp("cases")
    out = {}
    for case, sets in (("hydrostatic", ()), ("cylinder_in_tank", ("t_end=0.002",))):
        out[case] = build_case(d, case, *sets)
    return out


def _copy(built, case, tmp_path, name="case.h5"):
    path = tmp_path / name
    shutil.copy(built[case], path)
    return path


def _string_attr(obj, name, raw: bytes):
    """A fixed-length UTF-8 string attribute holding exactly `raw` (NULs included), as
    sphval's writer stores strings."""
    width = max(len(raw), 1)
    obj.attrs.create(name, np.array(raw, dtype=f"S{width}"), dtype=h5py.string_dtype("utf-8", width))


def _string_dataset(group, name, values):
    """Replaces a string dataset by fixed-length strings holding exactly `values`, checksummed."""
    width = max([len(v) for v in values] + [1])
    data = np.array(values, dtype=f"S{width}").astype(h5py.string_dtype("utf-8", width))
    del group[name]
    group.create_dataset(name, data=data, chunks=data.shape, fletcher32=True)


def _refused(sph2d, path, tmp_path, *needles):
    """`sph2d run` and `sph2d info` both end with exit 2 and a message naming the file and
    holding every needle; no output is made."""
    out = tmp_path / "out.h5"
    # a few steps: a case wrongly accepted fails on its exit code, not on the timeout
    for args in (("run", str(path), "-o", str(out), "--max-steps", "5"), ("info", str(path))):
        r = _run(sph2d, *args, timeout=60)
        assert r.returncode == 2, (args, r.returncode, r.stderr)
        for n in (str(path),) + needles:
            assert n in r.stderr, (n, r.stderr)
    assert not out.exists()


def _other_file(tmp_path, x):
    """Another file holding the particles' x, checksummed as a case's datasets are."""
    other = tmp_path / "other.h5"
    with h5py.File(other, "w", libver=("v110", "v110")) as o:
        o.create_dataset("x", data=x, chunks=x.shape, fletcher32=True)
    return other


# ------------------------------------------------------------------ links, other files

def _external_link(f, tmp_path, x):
    other = _other_file(tmp_path, x)
    del f["particles/x"]
    f["particles/x"] = h5py.ExternalLink(str(other), "/x")
    return f"/particles/x is an external link to /x in {other}"


def _soft_link(f, tmp_path, x):
    f["xcopy"] = f["particles/x"]
    del f["particles/x"]
    f["particles/x"] = h5py.SoftLink("/xcopy")
    return "/particles/x is a soft link to /xcopy"


def _second_name(f, tmp_path, x):
    f["copy_of_x"] = f["particles/x"]  # visited before /particles, in name order
    return "/copy_of_x is one of the 2 names (hard links) of one object"


def _virtual(f, tmp_path, x):
    other = _other_file(tmp_path, x)
    del f["particles/x"]
    layout = h5py.VirtualLayout(shape=x.shape, dtype="f8")
    layout[:] = h5py.VirtualSource(str(other), "x", shape=x.shape)
    f["particles"].create_virtual_dataset("x", layout)
    return f"dataset /particles/x is a virtual dataset (its values are read from {other})"


def _external_storage(f, tmp_path, x):
    raw = tmp_path / "x.raw"
    raw.write_bytes(x.astype("<f8").tobytes())
    del f["particles/x"]
    f["particles"].create_dataset("x", shape=x.shape, dtype="<f8", external=[(str(raw), 0, x.nbytes)])
    return f"dataset /particles/x keeps its values in the external file {raw}"


@pytest.mark.parametrize("change", [_external_link, _soft_link, _second_name, _virtual, _external_storage],
                         ids=lambda c: c.__name__.strip("_"))
def test_links_and_datasets_reading_other_files_are_refused(sph2d, built, tmp_path, change):
    """/particles/x replaced by a link or a dataset whose values are elsewhere, the same
    numbers with their checksums: refused, naming the object and where it points."""
    path = _copy(built, "hydrostatic", tmp_path)
    with h5py.File(path, "r+") as f:
        x = f["particles/x"][...]
        needle = change(f, tmp_path, x)
    _refused(sph2d, path, tmp_path, needle, REASON)


def _link_to_fifo(f, fifo, x):
    del f["particles/x"]
    f["particles/x"] = h5py.ExternalLink(str(fifo), "/x")


def _virtual_from_fifo(f, fifo, x):
    del f["particles/x"]
    layout = h5py.VirtualLayout(shape=x.shape, dtype="f8")
    layout[:] = h5py.VirtualSource(str(fifo), "x", shape=x.shape)
    f["particles"].create_virtual_dataset("x", layout)


@pytest.mark.parametrize("change", [_link_to_fifo, _virtual_from_fifo], ids=["external_link", "virtual"])
def test_a_fifo_behind_a_link_is_refused_without_opening_it(sph2d, built, tmp_path, change):
    """HDF5 opens a link's file as soon as an object is opened through it, and a FIFO's open
    waits for a writer: sph2d must end promptly (the timeout only catches the hang)."""
    fifo = tmp_path / "fifo.h5"
    os.mkfifo(fifo)
    path = _copy(built, "hydrostatic", tmp_path)
    with h5py.File(path, "r+") as f:
        change(f, fifo, f["particles/x"][...])
    _refused(sph2d, path, tmp_path, "/particles/x", str(fifo), REASON)


def test_a_fifo_or_a_folder_as_the_case_file_is_refused(sph2d, tmp_path):
    fifo = tmp_path / "case.h5"
    os.mkfifo(fifo)
    _refused(sph2d, fifo, tmp_path, "is a FIFO, not an HDF5 file")
    folder = tmp_path / "folder.h5"
    folder.mkdir()
    _refused(sph2d, folder, tmp_path, "is a directory, not an HDF5 file")


def test_an_output_with_a_link_to_a_fifo_is_refused_by_info_and_resume(sph2d, built, tmp_path):
    """An output killed after its first frames (resumable), whose first frame is then replaced
    by an external link to a FIFO: `info` and `run --resume` refuse it, promptly."""
    case = _copy(built, "hydrostatic", tmp_path)
    with h5py.File(case, "r+") as f:
        f["parameters"].attrs["output_interval"] = 0.01
    out = tmp_path / "out.h5"
    restart = tmp_path / "out.restart.h5"
    p = subprocess.Popen([sph2d, "run", str(case), "-o", str(out), "--quiet"],
                         stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    try:
        while not restart.exists() and p.poll() is None:  # the first checkpoint
            time.sleep(0.05)
    finally:
        p.send_signal(signal.SIGKILL)
        p.wait()
    assert restart.exists(), "the run ended before its first checkpoint"
    fifo = tmp_path / "fifo.h5"
    os.mkfifo(fifo)
    with h5py.File(out, "r+") as f:
        del f["frames/000000"]
        f["frames/000000"] = h5py.ExternalLink(str(fifo), "/")
    needle = f"/frames/000000 is an external link to / in {fifo}"
    for args in (("info", str(out)), ("run", "--resume", str(out))):
        r = _run(sph2d, *args, timeout=60)
        assert r.returncode == 2, (args, r.returncode, r.stderr)
        assert str(out) in r.stderr and needle in r.stderr and REASON in r.stderr, r.stderr


# ------------------------------------------------------------------ strings

def test_an_empty_contact_id_is_refused_not_read_as_no_contact_law(sph2d, built, tmp_path):
    """With `id = ""` the contact law was dropped and the disc passed through the wall."""
    path = _copy(built, "cylinder_in_tank", tmp_path)
    with h5py.File(path, "r+") as f:
        assert "contact" in f["plugins"]
        _string_attr(f["plugins/contact"], "id", b"")
    _refused(sph2d, path, tmp_path, '/plugins/contact/id = "": a required string must not be empty')


@pytest.mark.parametrize("kind", ["pressure", "height"])
def test_an_empty_probe_name_is_refused(sph2d, built, tmp_path, kind):
    path = _copy(built, "hydrostatic", tmp_path)
    with h5py.File(path, "r+") as f:
        g = f["probes"][kind]
        names = list(g["name"][...])
        names[1] = b""
        _string_dataset(g, "name", names)
    _refused(sph2d, path, tmp_path, f'/probes/{kind}/name[1] = "": must not be empty')


@pytest.mark.parametrize("case,obj,name,raw,shown", [
    ("hydrostatic", "parameters", "integrator", b"verlet\0junk", r'"verlet\0junk"'),
    ("hydrostatic", "plugins/eos", "id", b"tait\0\0x", r'"tait\0\0x"'),
    ("hydrostatic", "/", "title", b"a tank\0\n", r'"a tank\0\n"'),
    ("cylinder_in_tank", "plugins/contact", "id", b"restitution\0penalty", r'"restitution\0penalty"'),
    ("cylinder_in_tank", "bodies/0", "motion", b"free\0imposed", r'"free\0imposed"'),
])
def test_a_string_with_a_nul_inside_is_refused(sph2d, built, tmp_path, case, obj, name, raw, shown):
    """Before, the text up to the NUL was taken ("verlet\\0junk" ran as verlet)."""
    path = _copy(built, case, tmp_path)
    with h5py.File(path, "r+") as f:
        _string_attr(f[obj], name, raw)
    field = f"/{name}" if obj == "/" else f"/{obj}/{name}"
    _refused(sph2d, path, tmp_path, f"{field} = {shown} holds a NUL character", NUL_REASON)


def test_a_probe_name_with_a_nul_inside_is_refused(sph2d, built, tmp_path):
    path = _copy(built, "hydrostatic", tmp_path)
    with h5py.File(path, "r+") as f:
        g = f["probes/pressure"]
        names = list(g["name"][...])
        names[2] = b"wall\0x"
        _string_dataset(g, "name", names)
    _refused(sph2d, path, tmp_path, r'/probes/pressure/name[2] = "wall\0x" holds a NUL character', NUL_REASON)


def test_nuls_after_the_text_are_padding(sph2d, built, tmp_path):
    path = _copy(built, "hydrostatic", tmp_path)
    with h5py.File(path, "r+") as f:
        _string_attr(f["parameters"], "integrator", b"verlet\0\0\0")
    r = _run(sph2d, "run", str(path), "-o", str(tmp_path / "out.h5"), "--quiet", "--max-steps", "3")
    assert r.returncode == 0, r.stderr
    with h5py.File(tmp_path / "out.h5", "r") as f:
        assert f["provenance/parameters"].attrs["integrator"] == b"verlet"


# ------------------------------------------------------------------ long values

def test_a_long_value_is_shown_elided_and_the_reason_kept(sph2d, built, tmp_path):
    path = _copy(built, "hydrostatic", tmp_path)
    with h5py.File(path, "r+") as f:
        _string_attr(f["parameters"], "integrator", b"x" * 3000)
    _refused(sph2d, path, tmp_path, '/parameters/integrator = "xxx',
             'xxx" (3000 bytes): must be one of symplectic/verlet')


def test_a_message_longer_than_its_record_keeps_its_end(sph2d, built, tmp_path):
    """A case 2,400 characters deep in folders: the message keeps the file's name, the field,
    the value and the reason, and says how much of the path it left out."""
    deep = tmp_path
    for _ in range(12):
        deep = deep / ("d" * 200)
    deep.mkdir(parents=True)
    path = deep / "case.h5"
    shutil.copy(built["hydrostatic"], path)
    with h5py.File(path, "r+") as f:
        _string_attr(f["parameters"], "integrator", b"leapfrog")
    for args in (("run", str(path), "-o", str(tmp_path / "out.h5"), "--max-steps", "5"), ("info", str(path))):
        r = _run(sph2d, *args)
        assert r.returncode == 2, r.stderr
        line = r.stderr.strip().splitlines()[-1]
        assert line.startswith(f"sph2d: {str(path)[:500]}"), line
        assert " bytes left out ...] " in line, line
        assert line.endswith('dd/case.h5: /parameters/integrator = "leapfrog": must be one of symplectic/verlet'), line
