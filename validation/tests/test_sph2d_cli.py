"""End-to-end tests of the sph2d command line: run, plugins, info, exit codes, signals."""

import re
import signal
import subprocess
import time
import xml.etree.ElementTree as ET

import h5py
import numpy as np
import pytest

from sphval import casefile
from sphval.analysis import text


def small_dam_break(dx=0.02, t_end=0.2, **overrides) -> casefile.Case:
    """A 0.2 m x 0.4 m column in a 0.8 m x 0.5 m tank (~300 particles)."""
    bx, by = casefile.tank_walls(0.8, 0.5, dx, layers=2)
    fx, fy = casefile.lattice(dx, dx, int(0.2 / dx), int(0.4 / dx), dx)
    x, y = np.concatenate([bx, fx]), np.concatenate([by, fy])
    kind = np.concatenate([np.full(bx.size, casefile.BOUNDARY), np.full(fx.size, casefile.FLUID)])
    c0 = 10 * np.sqrt(9.81 * 0.4)
    params = dict(h=1.414 * dx, dx=dx, domain_xmin=-0.1, domain_xmax=0.9, domain_ymin=-0.1,
                  domain_ymax=0.8, t_end=t_end, output_interval=0.05, probe_interval=0.01,
                  delta_sph=0.1, hydrostatic_init=1, hydrostatic_surface_y=0.4 + 0.5 * dx)
    params.update(overrides)
    return casefile.Case(
        x=x, y=y, rho=np.full(x.size, 1000.0), mass=np.full(x.size, 1000.0 * dx * dx), kind=kind,
        parameters=params, kernel=casefile.Plugin("wendland"),
        eos=casefile.Plugin("tait", {"c0": float(c0)}),
        rheology=casefile.Plugin("artificial", {"alpha": 0.02}),
        pressure_probes={"wall": (0.8, 0.05)}, height_gauges={"mid": (0.4, 0.02, 0.45)},
        title="small dam break")


def run(sph2d, *args, **kw):
    return subprocess.run([sph2d, *args], capture_output=True, text=True, timeout=kw.pop("timeout", 600), **kw)


@pytest.fixture()
def case_file(tmp_path):
    path = tmp_path / "case.h5"
    casefile.write(small_dam_break(), str(path))
    return path


def test_plugins_lists_the_eight_stock_plugins(sph2d):
    r = run(sph2d, "plugins")
    assert r.returncode == 0, r.stderr
    rows = {tuple(line.split()[:2]) for line in r.stdout.splitlines()[1:] if line.strip()}
    for kind, pid in [("kernel", "cubic"), ("kernel", "quadratic"), ("kernel", "wendland"),
                      ("kernel", "gaussian"), ("eos", "tait"), ("rheology", "artificial"),
                      ("contact", "restitution"), ("contact", "penalty")]:
        assert (kind, pid) in rows
    assert "refused" not in r.stdout
    v = run(sph2d, "plugins", "--verbose")
    assert "c0" in v.stdout and "required" in v.stdout


def test_dam_break_runs_end_to_end(sph2d, case_file, tmp_path):
    out = tmp_path / "out.h5"
    r = run(sph2d, "run", str(case_file), "-o", str(out), "--threads", "2")
    assert r.returncode == 0, r.stderr
    with h5py.File(out, "r") as f:
        assert text(f.attrs["status"]) == "completed"
        frames = sorted(f["frames"])
        assert len(frames) >= 5
        times = [f["frames"][k].attrs["time"] for k in frames]
        assert times[0] == 0.0 and times[-1] >= 0.2 * (1 - 1e-9)
        last = f["frames"][frames[-1]]
        n = last["x"].shape[0]
        assert all(last[k].shape == (n,) for k in ("y", "vx", "vy", "rho", "p", "kind"))
        fluid = last["kind"][...] == 0
        # the column has collapsed: the front moved right of its initial 0.2 m
        assert last["x"][...][fluid].max() > 0.3
        d = f["series/diagnostics"]
        assert d["time"].shape[0] >= 20
        mass = d["mass"][...]
        assert np.all(mass == mass[0])
        assert f["series/probes/pressure"].shape == (d["time"].shape[0], 1)
        assert f["series/probes/height"].shape == (d["time"].shape[0], 1)
        prov = f["provenance"]
        abi = re.search(r"plugin ABI (\d+\.\d+)", run(sph2d, "--version").stdout).group(1)
        assert text(prov.attrs["sph2d_version"]) and text(prov.attrs["abi_version"]) == abi
        assert text(prov["plugins/eos"].attrs["id"]) == "tait"
        assert prov["plugins/eos"].attrs["gamma"] == 7.0  # the default, recorded
    xdmf = out.with_suffix(".xdmf")
    root = ET.parse(xdmf).getroot()
    refs = [e.text.strip() for e in root.iter() if e.tag.endswith("DataItem")]
    assert len(refs) >= 5 * len(frames)
    with h5py.File(out, "r") as f:
        for ref in refs:
            fname, dset = ref.split(":", 1)
            assert fname == out.name and dset in f


def test_existing_output_is_kept_without_overwrite(sph2d, case_file, tmp_path):
    out = tmp_path / "out.h5"
    out.write_bytes(b"precious")
    r = run(sph2d, "run", str(case_file), "-o", str(out))
    assert r.returncode == 2 and "exists" in r.stderr
    assert out.read_bytes() == b"precious"
    r = run(sph2d, "run", str(case_file), "-o", str(out), "--overwrite", "--quiet", "--max-steps", "5")
    assert r.returncode == 0, r.stderr


def test_bad_input_exit_2_names_the_field(sph2d, tmp_path):
    case = small_dam_break()
    case.mass[7] = -1.0
    path = tmp_path / "bad.h5"
    casefile.write(case, str(path))
    r = run(sph2d, "run", str(path), "-o", str(tmp_path / "o.h5"))
    assert r.returncode == 2
    assert "/particles/mass[7]" in r.stderr and "-1" in r.stderr
    assert not (tmp_path / "o.h5").exists()
    case = small_dam_break()
    case.eos.params["zzz"] = 1.0
    casefile.write(case, str(path))
    r = run(sph2d, "run", str(path), "-o", str(tmp_path / "o.h5"))
    assert r.returncode == 2 and "/plugins/eos/zzz: not a parameter of eos 'tait'" in r.stderr


def test_instability_exit_3_keeps_a_valid_file(sph2d, tmp_path):
    # a fixed step a hundred times the acoustic limit blows the column apart
    path = tmp_path / "unstable.h5"
    casefile.write(small_dam_break(dt_fixed=0.005, t_end=2.0), str(path))
    out = tmp_path / "out.h5"
    r = run(sph2d, "run", str(path), "-o", str(out), "--quiet")
    assert r.returncode == 3, r.stderr
    assert "instability at step" in r.stderr and "particle" in r.stderr
    with h5py.File(out, "r") as f:
        assert text(f.attrs["status"]) == "unstable"
        assert "instability" in text(f.attrs["message"])
        assert len(f["frames"]) >= 1
        f["frames/000000/x"][...]


@pytest.mark.parametrize("sig,code,status", [(signal.SIGINT, 130, "interrupted"),
                                             (signal.SIGTERM, 143, "interrupted")])
def test_signal_stops_cleanly(sph2d, tmp_path, sig, code, status):
    path = tmp_path / "long.h5"
    casefile.write(small_dam_break(t_end=100.0), str(path))
    out = tmp_path / "out.h5"
    p = subprocess.Popen([sph2d, "run", str(path), "-o", str(out), "--quiet"],
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    deadline = time.time() + 60
    while time.time() < deadline:  # wait for a few frames to be written
        time.sleep(0.2)
        try:
            with h5py.File(out, "r", locking=False) as f:
                if len(f["frames"]) >= 2:
                    break
        except (OSError, KeyError):
            pass
    p.send_signal(sig)
    _, err = p.communicate(timeout=60)
    assert p.returncode == code, err
    with h5py.File(out, "r") as f:
        assert text(f.attrs["status"]) == status
        assert len(f["frames"]) >= 2


def test_info_summarises_case_and_output(sph2d, case_file, tmp_path):
    r = run(sph2d, "info", str(case_file))
    assert r.returncode == 0, r.stderr
    assert "wendland" in r.stdout and "tait" in r.stdout
    out = tmp_path / "out.h5"
    assert run(sph2d, "run", str(case_file), "-o", str(out), "--quiet", "--max-steps", "3").returncode == 0
    r = run(sph2d, "info", str(out))
    assert r.returncode == 0 and "completed" in r.stdout
    r = run(sph2d, "info", str(tmp_path / "missing.h5"))
    assert r.returncode != 0 and "missing.h5" in r.stderr


@pytest.mark.parametrize("args", [["--bogus"], ["run", "--bogus"], ["run"], ["plugins", "--x"],
                                  ["info"], ["frobnicate"], ["run", "a.h5"]])
def test_bad_usage_exit_2(sph2d, args):
    r = run(sph2d, *args)
    assert r.returncode == 2
    assert "usage" in r.stderr


@pytest.mark.parametrize("cmd", [[], ["run"], ["plugins"], ["info"]])
def test_help_and_version(sph2d, cmd):
    r = run(sph2d, *cmd, "--help")
    assert r.returncode == 0 and "usage" in r.stdout
    r = run(sph2d, *cmd, "--version")
    assert r.returncode == 0 and "sph2d" in r.stdout


def test_case_files_are_checksummed_and_format_1_is_converted(sph2d, case_file, tmp_path):
    """sphval writes case format 2 (superblock 3, every dataset checksummed, fixed-length
    strings); a file as format 1 wrote it is refused with the way out, which works."""
    with open(case_file, "rb") as fh:
        assert fh.read(9)[8] == 3
    with h5py.File(case_file, "r") as f:
        assert f.attrs["format_version"] == 2
        for name in ("x", "kind"):
            assert f["particles"][name].fletcher32
        assert f["plugins/eos"].attrs.get_id("id").get_type().is_variable_str() is False
    old = tmp_path / "format1.h5"
    with h5py.File(case_file, "r") as src, h5py.File(old, "w") as dst:  # h5py's defaults
        for g in src:
            src.copy(src[g], dst, name=g)
        dst.attrs["format_version"] = 1
        dst.attrs["title"] = "written as format 1 did"  # a variable-length string
        x = src["particles/x"][...]
        del dst["particles/x"]
        dst["particles"].create_dataset("x", data=x)  # contiguous, no checksum
    r = run(sph2d, "run", str(old), "-o", str(tmp_path / "o.h5"), "--quiet")
    assert r.returncode == 2 and "written without checksums" in r.stderr, r.stderr
    assert f"sph2d convert {old} NEW.h5" in r.stderr
    assert not (tmp_path / "o.h5").exists()
    new = tmp_path / "format2.h5"
    r = run(sph2d, "convert", str(old), str(new))
    assert r.returncode == 0, r.stderr
    r = run(sph2d, "run", str(new), "-o", str(tmp_path / "o.h5"), "--quiet", "--max-steps", "3")
    assert r.returncode == 0, r.stderr
    with h5py.File(new, "r") as f:
        assert text(f.attrs["title"]) == "written as format 1 did"
        assert np.array_equal(f["particles/x"][...], x) and f["particles/x"].fletcher32
    r = run(sph2d, "convert", str(new))
    assert r.returncode == 2 and "usage: sph2d convert" in r.stderr
