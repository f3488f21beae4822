"""Writes sph2d case files (HDF5, format version 2: docs/case-format.md) from numpy arrays.

Format 2 is checksummed: HDF5's 1.10 file format (superblock and object headers carry
checksums), every dataset one chunk with its Fletcher-32 checksum, strings of fixed length
(a variable-length string is read through HDF5's global heap, which has none)."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Dict, List, Optional, Union

import h5py
import numpy as np

FORMAT_VERSION = 2
FLUID, BOUNDARY = 0, 1

ParamValue = Union[int, float, str]

PARTICLE_UNITS = {
    "x": "m",
    "y": "m",
    "vx": "m s-1",
    "vy": "m s-1",
    "rho": "kg m-3",
    "mass": "kg m-1",
    "kind": "1",
    "body": "1",
    "normal_x": "m",
    "normal_y": "m",
}


@dataclass
class Plugin:
    """A plugin chosen by a case: its id, an optional shared object, its parameters."""

    id: str
    params: Dict[str, ParamValue] = field(default_factory=dict)
    file: Optional[str] = None


@dataclass
class Body:
    """A rigid body (/bodies/<k>, docs/case-format.md): its particles are those whose
    Case.body is its index.  motion "free" (mass, inertia, initial velocity, fixed mask 1 x,
    2 y, 4 rotation, constant external load) or "imposed" (the velocity series t, vx, vy,
    omega of G, interpolated "linear" or "cubic", covering the run).  The outline (body
    frame: origin at G, axes turned by `angle` at t = 0) is a closed polygon around the
    particles along which the MLS pressure is integrated."""

    cx: float
    cy: float
    motion: str = "free"
    name: str = ""
    angle: float = 0.0
    vx: float = 0.0
    vy: float = 0.0
    omega: float = 0.0
    mass: float = 0.0
    inertia: float = 0.0
    fixed: int = 0
    force_x: float = 0.0
    force_y: float = 0.0
    torque: float = 0.0
    t: Optional[np.ndarray] = None
    series_vx: Optional[np.ndarray] = None
    series_vy: Optional[np.ndarray] = None
    series_omega: Optional[np.ndarray] = None
    interpolation: str = "linear"
    outline: Optional[np.ndarray] = None  # m x 2, body frame
    outline_support: float = 1.0
    outline_inset: float = 0.0  # m: the pressure samples sit this far outside the outline


FIXED_X, FIXED_Y, FIXED_ROTATION = 1, 2, 4


@dataclass
class Case:
    """Everything a case file holds.  Arrays are 1-D of the same length."""

    x: np.ndarray
    y: np.ndarray
    rho: np.ndarray
    mass: np.ndarray
    kind: np.ndarray
    parameters: Dict[str, ParamValue]
    kernel: Plugin
    eos: Plugin
    rheology: Plugin
    contact: Optional[Plugin] = None
    vx: Optional[np.ndarray] = None
    vy: Optional[np.ndarray] = None
    body: Optional[np.ndarray] = None  # per particle: its body's index, -1 none
    normal: Optional[np.ndarray] = None  # n x 2: a boundary particle's vector to its wall surface
    bodies: List[Body] = field(default_factory=list)
    # name -> (x, y), (x, y, support) or (x, y, support, body): support, the probe's reach in
    # kernel supports (1 if not given); body, the index of the body it rides on (x, y then in
    # that body's frame; -1 or absent: fixed)
    pressure_probes: Dict[str, tuple] = field(default_factory=dict)
    height_gauges: Dict[str, tuple] = field(default_factory=dict)  # name -> (x, y0, y1)
    title: str = ""

    @property
    def n(self) -> int:
        return int(np.asarray(self.x).size)


def write_attribute(group: h5py.Group, name: str, value: ParamValue) -> None:
    """A scalar attribute typed as the solver reads it: int64, float64 or UTF-8 string."""
    if isinstance(value, bool):
        value = int(value)
    if isinstance(value, (int, np.integer)):
        group.attrs.create(name, np.int64(value))
    elif isinstance(value, (float, np.floating)):
        group.attrs.create(name, np.float64(value))
    elif isinstance(value, str):
        raw = value.encode("utf-8")
        group.attrs.create(name, np.array(raw or b"\0", dtype=f"S{max(len(raw), 1)}"),
                           dtype=h5py.string_dtype("utf-8", max(len(raw), 1)))
    else:
        raise TypeError(f"parameter {name!r}: unsupported type {type(value).__name__}")


def create_file(path: str) -> h5py.File:
    """A new file in the 1.10 format.  Object headers of that format record creation times
    unless told not to: without them the same case gives the same bytes (the harness knows
    a run's inputs by their checksum)."""
    fapl = h5py.h5p.create(h5py.h5p.FILE_ACCESS)
    fapl.set_libver_bounds(h5py.h5f.LIBVER_V110, h5py.h5f.LIBVER_V110)
    fcpl = h5py.h5p.create(h5py.h5p.FILE_CREATE)
    fcpl.set_obj_track_times(False)
    return h5py.File(h5py.h5f.create(path.encode(), h5py.h5f.ACC_TRUNC, fcpl=fcpl, fapl=fapl))


def create_group(parent: h5py.Group, name: str) -> h5py.Group:
    gcpl = h5py.h5p.create(h5py.h5p.GROUP_CREATE)
    gcpl.set_obj_track_times(False)
    return h5py.Group(h5py.h5g.create(parent.id, name.encode(), gcpl=gcpl))


def write_dataset(group: h5py.Group, name: str, data) -> h5py.Dataset:
    """A 1-D dataset as one chunk with its Fletcher-32 checksum."""
    data = np.asarray(data)
    if data.size == 0:
        return group.create_dataset(name, data=data, maxshape=(None,), chunks=(1,), fletcher32=True,
                                    track_times=False)
    return group.create_dataset(name, data=data, chunks=data.shape, fletcher32=True, track_times=False)


def write_strings(group: h5py.Group, name: str, values: List[str]) -> h5py.Dataset:
    """Fixed-length UTF-8 strings, as wide as the longest."""
    raw = [v.encode("utf-8") for v in values]
    width = max([len(r) for r in raw] + [1])
    dtype = h5py.string_dtype("utf-8", width)  # numpy S with h5py's mark: stored as UTF-8
    data = np.array(raw, dtype=f"S{width}").astype(dtype)
    if data.size == 0:
        return group.create_dataset(name, shape=(0,), maxshape=(None,), chunks=(1,), dtype=dtype,
                                    fletcher32=True, track_times=False)
    return group.create_dataset(name, data=data, chunks=data.shape, fletcher32=True, track_times=False)


def write(case: Case, path: str) -> None:
    """Writes `case` to `path` (replacing it)."""
    n = case.n
    zeros = np.zeros(n)
    with create_file(path) as f:
        f.attrs.create("format_version", np.int64(FORMAT_VERSION))
        if case.title:
            write_attribute(f, "title", case.title)
        part = create_group(f, "particles")
        arrays = {
            "x": np.asarray(case.x, dtype=np.float64),
            "y": np.asarray(case.y, dtype=np.float64),
            "vx": zeros if case.vx is None else np.asarray(case.vx, dtype=np.float64),
            "vy": zeros if case.vy is None else np.asarray(case.vy, dtype=np.float64),
            "rho": np.asarray(case.rho, dtype=np.float64),
            "mass": np.asarray(case.mass, dtype=np.float64),
            "kind": np.asarray(case.kind, dtype=np.uint8),
        }
        if case.body is not None and np.any(np.asarray(case.body) >= 0):
            arrays["body"] = np.asarray(case.body, dtype=np.int32)
        if case.normal is not None:
            nrm = np.asarray(case.normal, dtype=np.float64).reshape(n, 2)
            arrays["normal_x"], arrays["normal_y"] = nrm[:, 0].copy(), nrm[:, 1].copy()
        for name, arr in arrays.items():
            ds = write_dataset(part, name, arr)
            write_attribute(ds, "units", PARTICLE_UNITS[name])
        prm = create_group(f, "parameters")
        for name, value in case.parameters.items():
            write_attribute(prm, name, value)
        plugins = create_group(f, "plugins")
        for kind in ("kernel", "eos", "rheology", "contact"):
            plugin = getattr(case, kind)
            if plugin is None:
                continue
            g = create_group(plugins, kind)
            write_attribute(g, "id", plugin.id)
            if plugin.file:
                write_attribute(g, "file", plugin.file)
            for name, value in plugin.params.items():
                write_attribute(g, name, value)
        if case.bodies:
            bg = create_group(f, "bodies")
            for k, b in enumerate(case.bodies):
                _write_body(create_group(bg, str(k)), b)
        if case.pressure_probes or case.height_gauges:
            pg = create_group(f, "probes")
            if case.pressure_probes:
                g = create_group(pg, "pressure")
                names = list(case.pressure_probes)
                write_dataset(g, "x", np.array([case.pressure_probes[k][0] for k in names], float))
                write_dataset(g, "y", np.array([case.pressure_probes[k][1] for k in names], float))
                write_strings(g, "name", names)
                if any(len(case.pressure_probes[k]) > 2 for k in names):
                    write_dataset(g, "support", np.array(
                        [case.pressure_probes[k][2] if len(case.pressure_probes[k]) > 2 else 1.0 for k in names],
                        float))
                if any(len(case.pressure_probes[k]) > 3 and case.pressure_probes[k][3] >= 0 for k in names):
                    write_dataset(g, "body", np.array(
                        [case.pressure_probes[k][3] if len(case.pressure_probes[k]) > 3 else -1 for k in names],
                        np.int32))
            if case.height_gauges:
                g = create_group(pg, "height")
                names = list(case.height_gauges)
                for i, key in enumerate(("x", "y0", "y1")):
                    write_dataset(g, key, np.array([case.height_gauges[k][i] for k in names], float))
                write_strings(g, "name", names)


def _write_body(g: h5py.Group, b: Body) -> None:
    if b.name:
        write_attribute(g, "name", b.name)
    write_attribute(g, "motion", b.motion)
    for name in ("cx", "cy", "angle"):
        write_attribute(g, name, float(getattr(b, name)))
    if b.motion == "free" or b.mass > 0:
        write_attribute(g, "mass", float(b.mass))
    if b.motion == "free" or b.inertia > 0:
        write_attribute(g, "inertia", float(b.inertia))
    if b.motion == "free":
        for name in ("vx", "vy", "omega", "force_x", "force_y", "torque"):
            write_attribute(g, name, float(getattr(b, name)))
        write_attribute(g, "fixed", int(b.fixed))
    else:
        write_attribute(g, "interpolation", b.interpolation)
        write_dataset(g, "t", np.asarray(b.t, dtype=np.float64))
        write_dataset(g, "vx", np.asarray(b.series_vx, dtype=np.float64))
        write_dataset(g, "vy", np.asarray(b.series_vy, dtype=np.float64))
        if b.series_omega is not None:
            write_dataset(g, "omega", np.asarray(b.series_omega, dtype=np.float64))
    if b.outline is not None:
        o = np.asarray(b.outline, dtype=np.float64).reshape(-1, 2)
        write_dataset(g, "outline_x", o[:, 0].copy())
        write_dataset(g, "outline_y", o[:, 1].copy())
        write_attribute(g, "outline_support", float(b.outline_support))
        write_attribute(g, "outline_inset", float(b.outline_inset))


def lattice(x0: float, y0: float, nx: int, ny: int, dx: float) -> tuple:
    """Points (x0 + i dx, y0 + j dx), i < nx, j < ny, rows of constant y."""
    i, j = np.meshgrid(np.arange(nx), np.arange(ny))
    return (x0 + dx * i.ravel(), y0 + dx * j.ravel())


def tank_walls(width: float, height: float, dx: float, layers: int) -> tuple:
    """Dynamic boundary particles of a tank: the floor y = 0 from x = 0 to `width` and the
    walls x = 0 and x = `width` up to `height`, `layers` deep (outwards), spacing dx.  Each
    wall layer runs down to its own floor row, so each corner is a full layers x layers square
    (a corner with a staircase hole lets fluid through gap-free walls, Adami's at h = 2 dx)."""
    xs, ys = [], []
    nbx = int(round(width / dx))
    nby = int(round(height / dx))
    for layer in range(layers):
        off = layer * dx
        xs.append(np.arange(-layer, nbx + layer + 1) * dx)
        ys.append(np.full(nbx + 2 * layer + 1, -off))
        wall_y = np.arange(1 - layer, nby + 1) * dx  # down to this layer's floor row: full corners
        xs += [np.full(wall_y.size, -off), np.full(wall_y.size, width + off)]
        ys += [wall_y, wall_y]
    return np.concatenate(xs), np.concatenate(ys)
