"""Helpers the tests share: a case built as `sphval build` writes it, and an output file read
whole (importable from the tests: pytest puts this folder on sys.path)."""

import subprocess
import sys

import numpy as np


def build_case(folder, case, *sets, name=None, resolution="coarse"):
    """`sphval build CASE --resolution R --set S ...` into folder/name (CASE.h5 by default);
    returns the path."""
    path = folder / (name or f"{case}.h5")
    args = [sys.executable, "-m", "sphval", "build", case, "--resolution", resolution, "-o", str(path)]
    for s in sets:
        args += ["--set", s]
    r = subprocess.run(args, capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    return path


def read_output(path):
    """Every frame and series of an output file, read whole, and its status:
    ({frame: (time, step, {field: array})}, {"group/name": array}, status)."""
    import h5py

    with h5py.File(path, "r") as f:
        frames = {name: (float(g.attrs["time"]), int(g.attrs["step"]),
                         {k: g[k][...] for k in ("x", "y", "vx", "vy", "rho", "p", "kind")})
                  for name, g in sorted(f["frames"].items())}
        series = {f"{grp}/{k}": f["series"][grp][k][...] for grp in ("diagnostics", "probes", "bodies")
                  for k in f["series"][grp] if k != "name" and f["series"][grp][k].ndim >= 1}
        status = f.attrs["status"]
    return frames, series, status.decode() if isinstance(status, bytes) else str(status)


def assert_same_run(a, b):
    """Two read_output results hold the same frames and series, bit for bit."""
    fa, sa, _ = a
    fb, sb, _ = b
    assert sorted(fa) == sorted(fb)
    for name, (t, step, fields) in fa.items():
        assert (t, step) == fb[name][:2], name
        for k, v in fields.items():
            assert np.array_equal(v, fb[name][2][k]), (name, k)
    assert sorted(sa) == sorted(sb)
    for k, v in sa.items():
        assert v.shape == sb[k].shape, k
        assert np.array_equal(v, sb[k], equal_nan=v.dtype.kind == "f"), k
