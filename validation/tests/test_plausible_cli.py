"""Valid HDF5, wrong physics: case files edited with h5py (the checksums stay valid) that would
step forever or end with non-finite results are refused at set-up with exit 2, naming the
field and the value the file holds (docs/case-format.md, the start's plausibility)."""

import subprocess

import h5py
import numpy as np
import pytest

from runs import build_case




@pytest.fixture(scope="module")
def cases(tmp_path_factory):
    """The dry cylinder (a free body with an outline, walls only) and the wedge (an imposed
    series over water at rest from a hydrostatic start), built once."""
    d = tmp_path_factory.mktemp("plausible")
    return {"cylinder_in_tank": build_case(d, "cylinder_in_tank"), "wedge": build_case(d, "wedge")}


def _attr(path, value):
    def edit(f):
        group, name = path.rsplit("/", 1)
        f[group].attrs[name] = value
    return edit


def _raise_vertex(f):
    d = f["/bodies/0/outline_y"]
    v = d[...]
    v[3] += 1e6
    d[...] = v


def _far_times(f):
    d = f["/bodies/0/t"]
    d[...] = np.linspace(-1e300, 1e300, d.shape[0])


EDITS = [
    # an EOS whose state is NaN at every particle (exit 0 before, p = NaN in every frame)
    ("cylinder_in_tank", _attr("/plugins/eos/c0", 1e300), "/plugins/eos/rho0, c0, gamma, p0 = 1000, 1e+300, 7, 0 (tait)"),
    # runs that would never end
    ("cylinder_in_tank", _attr("/parameters/cfl", 1e-300), "/parameters/cfl = 1e-300"),
    ("cylinder_in_tank", _attr("/parameters/dt_fixed", 1e-300), "/parameters/dt_fixed = 1e-300 s"),
    ("cylinder_in_tank", _attr("/parameters/dt_fixed", 1e-12), "/parameters/dt_fixed = 1e-12 s"),
    ("wedge", _attr("/plugins/eos/c0", 1e300), "c0 = 1e+300 m/s of /plugins/eos"),
    ("cylinder_in_tank", _raise_vertex, "/bodies/0/outline_x[3] = "),
    # the field the user must change, not the kernel or the body's particles
    ("cylinder_in_tank", _attr("/parameters/h", 1e-300), "/parameters/h, dx = 1e-300, "),
    ("cylinder_in_tank", _attr("/bodies/0/vx", 1e300), "/bodies/0/vx, vy, omega = 1e+300, "),
    ("cylinder_in_tank", _attr("/bodies/0/omega", 1e6), "/bodies/0/vx, vy, omega = 1, 0, 1000000 (disc)"),
    ("wedge", _far_times, "/bodies/0/t[0] = -1e+300"),
    ("wedge", _attr("/parameters/hydrostatic_surface_y", 1e6), "/parameters/hydrostatic_surface_y = 1000000"),
]


@pytest.mark.parametrize("case,edit,want", EDITS, ids=[f"{c}-{w}" for c, _, w in EDITS])
def test_implausible_case_is_exit_2_naming_the_field(sph2d, tmp_path, cases, case, edit, want):
    path = tmp_path / "edited.h5"
    path.write_bytes(cases[case].read_bytes())
    with h5py.File(path, "r+") as f:
        edit(f)
    # the limit only keeps a regression from hanging the suite: a refusal takes a second
    r = subprocess.run([sph2d, "run", str(path), "-o", str(tmp_path / "out.h5"), "--quiet", "--no-restart"],
                       capture_output=True, text=True, timeout=120)
    assert r.returncode == 2, r.stderr
    assert str(path) in r.stderr and want in r.stderr, r.stderr
