"""Reading sph2d outputs (probes, diagnostics, frames) and measuring fields: front, water column height.

Everything here is vectorised numpy over one frame or one series; nothing steps physics.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Dict, Iterator, List, Optional

import h5py
import numpy as np
import pandas as pd


def text(v) -> str:
    """A string attribute or element as str: sph2d writes fixed-length UTF-8, which h5py
    returns as bytes."""
    if isinstance(v, np.ndarray) and v.shape == ():
        v = v[()]
    return v.decode("utf-8") if isinstance(v, (bytes, np.bytes_)) else str(v)


def value(v):
    """An attribute as a Python scalar: strings decoded, numpy scalars unwrapped."""
    if isinstance(v, (bytes, np.bytes_, str)):
        return text(v)
    return v.item() if hasattr(v, "item") else v


def _names(ds) -> List[str]:
    return [text(n) for n in ds[...]]


def status(out_h5: str) -> Dict[str, object]:
    """/status, /message and /provenance of an output file."""
    with h5py.File(out_h5, "r") as f:
        prov = f.get("provenance")
        info: Dict[str, object] = {"status": text(f.attrs.get("status", "")),
                                   "message": text(f.attrs.get("message", ""))}
        if prov is not None:
            for k, v in prov.attrs.items():
                info[k] = value(v)
            plugins = {}
            for kind, g in prov.get("plugins", {}).items():
                plugins[kind] = {k: value(v) for k, v in g.attrs.items()}
            info["plugins"] = plugins
        info["frames"] = len(f["frames"]) if "frames" in f else 0
    return info


@dataclass
class Probes:
    """The probe series of a run: pressures (Pa) and water heights (m, from y0) by name."""

    time: np.ndarray
    pressure: pd.DataFrame
    height: pd.DataFrame
    height_y0: Dict[str, float]


def probes(out_h5: str) -> Probes:
    with h5py.File(out_h5, "r") as f:
        g = f["series/probes"]
        t = g["time"][...]
        pn, hn = _names(g["pressure_name"]), _names(g["height_name"])
        p = pd.DataFrame(g["pressure"][...].reshape(t.size, len(pn)), columns=pn)
        h = pd.DataFrame(g["height"][...].reshape(t.size, len(hn)), columns=hn)
        y0 = dict(zip(hn, (float(v) for v in g["height_y0"][...])))
    return Probes(t, p, h, y0)


def water_height(reading: np.ndarray, y0: float) -> np.ndarray:
    """A gauge's reading (height of the surface above y0, 0 when dry at y0) as the water
    height above the floor: y0 + reading where wet, 0 where dry (a film thinner than y0 is
    not seen), NaN kept."""
    reading = np.asarray(reading, dtype=float)
    return np.where(reading > 0, reading + y0, np.where(np.isnan(reading), np.nan, 0.0))


def bodies(out_h5: str) -> Dict[str, pd.DataFrame]:
    """/series/bodies by body name (or its index when unnamed): one frame per body with
    the sample time and every field (x, y, angle, vx, vy, omega, fx, fy, torque and the
    outline's fx_pressure, fy_pressure, torque_pressure)."""
    with h5py.File(out_h5, "r") as f:
        g = f["series/bodies"]
        names = _names(g["name"])
        t = f["series/diagnostics/time"][...]
        cols = [k for k in g if k != "name"]
        data = {k: g[k][...].reshape(t.size, len(names)) for k in cols}
    out = {}
    for j, n in enumerate(names):
        out[n or str(j)] = pd.DataFrame({"time": t, **{k: data[k][:, j] for k in cols}})
    return out


def diagnostics(out_h5: str) -> pd.DataFrame:
    with h5py.File(out_h5, "r") as f:
        g = f["series/diagnostics"]
        return pd.DataFrame({k: g[k][...] for k in g})


@dataclass
class Frame:
    time: float
    x: np.ndarray
    y: np.ndarray
    vx: np.ndarray
    vy: np.ndarray
    rho: np.ndarray
    p: np.ndarray
    kind: np.ndarray


def frames(out_h5: str, fields=("x", "y", "p", "kind")) -> Iterator[Frame]:
    """The frames in time order (only the requested fields are read; the others are None)."""
    with h5py.File(out_h5, "r") as f:
        if "frames" not in f:
            return
        for name in sorted(f["frames"]):
            g = f["frames"][name]
            data = {k: (g[k][...] if k in fields else None) for k in ("x", "y", "vx", "vy", "rho", "p", "kind")}
            yield Frame(float(g.attrs["time"]), **data)


def frame_times(out_h5: str) -> np.ndarray:
    with h5py.File(out_h5, "r") as f:
        if "frames" not in f:
            return np.zeros(0)
        return np.array([f["frames"][k].attrs["time"] for k in sorted(f["frames"])], dtype=float)


def frame_at(out_h5: str, t: float, fields=("x", "y", "p", "kind")) -> Optional[Frame]:
    """The frame nearest to time t (None without frames)."""
    times = frame_times(out_h5)
    if times.size == 0:
        return None
    k = int(np.argmin(np.abs(times - t)))
    with h5py.File(out_h5, "r") as f:
        g = f["frames"][sorted(f["frames"])[k]]
        data = {key: (g[key][...] if key in fields else None) for key in ("x", "y", "vx", "vy", "rho", "p", "kind")}
        return Frame(float(g.attrs["time"]), **data)


# ---------------------------------------------------------------- fields


def front_position(x: np.ndarray, dx: float, x_start: float = 0.0, bin_width: float = 2.0) -> float:
    """The surge front: the right edge of the fluid that is still connected to the body.

    The fluid particles' abscissae are binned in bins `bin_width` dx wide starting at
    `x_start` (the back wall); the body is the run of occupied bins from the first one, the
    first empty bin ends it (a gap of at least bin_width dx: a droplet or a detached jet
    ahead of it is not the front), and the front is the furthest particle of that run plus
    dx/2 (a particle stands for a dx-wide cell).  Returns NaN without fluid."""
    x = np.asarray(x, dtype=float)
    if x.size == 0:
        return float("nan")
    w = bin_width * dx
    idx = np.floor((x - x_start) / w).astype(np.int64)
    idx = idx[idx >= 0]
    if idx.size == 0:
        return float("nan")
    occupied = np.zeros(int(idx.max()) + 2, dtype=bool)
    occupied[idx] = True
    first_empty = int(np.argmin(occupied[idx.min():])) + int(idx.min())  # occupied[-1] is False
    keep = (x - x_start) < first_empty * w
    return float(x[keep].max() + 0.5 * dx)


def column_height(x: np.ndarray, y: np.ndarray, dx: float, x0: float, x1: float, y_floor: float = 0.0,
                  gap: float = 2.0) -> float:
    """Height of the water standing on the floor in the strip x0 <= x < x1: the top of the
    stack of particles rising from the floor without a vertical gap larger than `gap` dx
    (a splash above it is not counted), plus dx/2.  0 when the strip is dry."""
    sel = (x >= x0) & (x < x1)
    ys = np.sort(np.asarray(y, dtype=float)[sel])
    if ys.size == 0 or ys[0] - y_floor > gap * dx:
        return 0.0
    breaks = np.nonzero(np.diff(ys) > gap * dx)[0]
    top = ys[breaks[0]] if breaks.size else ys[-1]
    return float(top + 0.5 * dx - y_floor)
