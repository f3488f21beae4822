"""Semantic mutants of a case file, run through `sph2d run` and judged (docs/validation.md,
"Reliability").

A semantic mutant is valid HDF5 with valid checksums, written by sphval's own case writer
(casefile: HDF5's 1.10 format, every dataset one chunk with its Fletcher-32 checksum), but
wrong content: the damage a user's builder or an adversary can do that the checksums cannot
see.  The case is read into a tree of groups, attributes and datasets, one field of it is
changed (or one dataset replaced by a link, or a body's motion by an absurd series), and the
tree is written again.  Six classes of damage, dealt in shuffled rounds (each class the case
has fields for once a round) by a seeded generator, which also draws the field and the
damage, so that a run is repeatable:

- extreme: a numeric attribute, or one element of a numeric dataset, set to 0, -0, +-1e-300,
  +-1e-12, +-1e6, +-1e300, NaN or +-inf (an integer field: 0, -1, +-2^31, 2^62, +-2^63,
  2^64 - 1, or a float).  t_end is never raised to a finite value: a longer run is no damage;
- moved: a position moved far (+-1e3 m, +-1e6 m, or just outside the domain: a particle, a
  body's G, an outline vertex, a probe, a gauge, a domain bound, the hydrostatic surface) or
  a length scaled (h, dx, outline_inset by 1e-6 to 1e6);
- series: a free body made imposed, with a velocity series of absurd times or spacing (times
  [-1e300, 1e300], samples 1e-300 s apart, decreasing or repeated times, a series ending
  before t_end or starting after 0, velocities of 1e300);
- string: a string set empty, given an embedded NUL ("verlet\\0junk"), made very long (300 or
  4,000 characters) or an unknown choice;
- plugin: a plugin's id emptied, unknown, another kind's or another plugin of its kind; its
  `file` a FIFO, a directory, a truncated copy of the real plugin, a missing file or the case
  file itself;
- link: a dataset replaced by an HDF5 external link (to a copy in a file without checksums,
  or to a FIFO), a soft link (to another dataset of its group, or to nothing), external
  storage (its raw data in a file beside) or a virtual dataset.

Extra files a mutant names (a FIFO, a truncated plugin, an external file) are made in the
mutant's own folder, named relative to it, and sph2d runs there: the same seed gives the same
bytes.

The judge: each mutant runs `sph2d run case.h5 -o out.h5 --quiet --threads 1` in its folder
under a time limit (its process group is killed then) and 4 GB of address space.

- a signal, a timeout or an exit code other than 0, 2 or 3 is a failure.  At the time limit
  the run gets SIGTERM: one that stops between steps, having advanced its time, is "slow"
  (a case that asks for many steps, c0 = 1e6 m/s, say), allowed and counted apart; one
  that does not answer within TERM_GRACE, or is still at t = 0, is a timeout;
- exit 2 must name the mutated field in its message: the HDF5 path of the attribute (e.g.
  /parameters/cfl, /plugins/eos/c0, /particles/x/units) or of the dataset (/particles/x for
  an element of it; an index may follow), not followed by another name character
  (/parameters/h does not name /parameters/hydrostatic_init), or its group's path followed
  by a list of the group's fields holding it ("/bodies/0/cx, cy = 1, 2").  For a changed
  series, any of the body's series datasets; for a plugin's id changed to another plugin of
  its kind, any field of that plugin.  A message naming the group and the field only in
  words ("/parameters: parameter 'cfl'", "must be < domain_xmax") is a failure counted apart
  ("exit 2 naming the field in words") from one that does not name it at all;
- exit 0 must give an output whose status is "completed" and which is finite where the
  format does not allow NaN (docs/case-format.md, "Output file"): every frame's x, y, vx, vy,
  rho and p, every series (a probe's pressure and height may be NaN, a body's pressure
  integral where it has no outline, edis when energy_work = 0); an imposed body of constant
  velocity must report that velocity and move by it;
- exit 3 (an instability) is allowed once the run has started: one that ends the run at
  set-up, before the output is opened, is a failure ("exit 3 at set-up": the issue's "set-up
  failures must be exit 2 naming the parameter"); one in the first step is allowed and
  counted apart ("exit 3 in the first step": a set-up the solver may have had to refuse);
- a mutant the format refuses (docs/case-format.md) must end with exit 2: a non-finite
  number, a float in an integer field, a format_version other than 2; a string with an
  embedded NUL (but in a `units` attribute or the title, which the run does not read); an
  empty, unknown or over-long choice (integrator, delta_sph_variant, boundary_model, a body's motion or interpolation, a
  plugin id); a plugin file that is not a loadable plugin; a particle, G, fixed probe or gauge
  outside the domain, a gauge with y0 >= y1, a domain bound past the other, h outside 0.5 to 4
  dx; a series not strictly increasing, not covering [0, t_end] or faster than sound; a
  dataset in an external file, without checksums, or behind a dangling link.  Exit 0 or 3
  for one of those is a failure ("exit 0 refused by the format", "exit 3 refused by the
  format")."""

from __future__ import annotations

import collections
import concurrent.futures
import copy
import math
import os
import pathlib
import random
import re
import shutil
import signal
import stat
import subprocess
import tempfile
from dataclasses import dataclass, field
from typing import Callable, Dict, Iterator, List, Optional, Sequence, Tuple, Union

import h5py
import numpy as np

from sphval import casefile, solver
from sphval.errors import InputError

CLASSES = ("extreme", "moved", "series", "string", "plugin", "link")
CASE_NAME = "case.h5"  # a mutant's file in its folder
ADDRESS_SPACE = 4 << 30  # bytes: a mutant that allocates without bound must not take the machine down


# ---------------------------------------------------------------------------------------------
# A case file as a tree, read with h5py and written with sphval's own writer

@dataclass
class Dataset:
    """A 1-D dataset: numbers as a numpy array, strings as a list of str."""

    data: Union[np.ndarray, List[str]]
    attrs: Dict[str, object] = field(default_factory=dict)


@dataclass
class Group:
    attrs: Dict[str, object] = field(default_factory=dict)
    members: Dict[str, object] = field(default_factory=dict)  # name -> Group, Dataset or a Special


@dataclass
class Special:
    """A dataset written other than as one checksummed chunk: "soft" (a soft link to `target`),
    "external" (an external link to `target` in the mutant's folder, object /data),
    "storage" (external storage: the raw data in the file `target`) or "virtual" (a virtual
    dataset over /data in the file `target`)."""

    kind: str
    target: str
    data: Optional[np.ndarray] = None
    attrs: Dict[str, object] = field(default_factory=dict)


def _value(attrs: h5py.AttributeManager, name: str):
    """An attribute as the tree keeps it: str for a string, else the numpy value in its type."""
    v = attrs[name]
    if isinstance(v, (bytes, np.bytes_)):
        return bytes(v).decode("utf-8", "surrogateescape")
    if isinstance(v, str):
        return v
    return v


def read_tree(path: str) -> Group:
    """The groups, attributes and datasets of a case file (hard links only)."""

    def walk(g: h5py.Group) -> Group:
        node = Group({k: _value(g.attrs, k) for k in g.attrs})
        for name in g:
            link = g.get(name, getlink=True)
            if not isinstance(link, h5py.HardLink):
                raise InputError(f"{path}: {g.name}/{name} is a {type(link).__name__}: a case to mutate holds "
                                 "hard links only")
            obj = g[name]
            if isinstance(obj, h5py.Group):
                node.members[name] = walk(obj)
            else:
                data = obj[()]
                if obj.dtype.kind == "S":
                    data = [bytes(b).decode("utf-8", "surrogateescape") for b in data]
                node.members[name] = Dataset(data, {k: _value(obj.attrs, k) for k in obj.attrs})
        return node

    with h5py.File(path, "r") as f:
        return walk(f)


def _write_attrs(obj, attrs: Dict[str, object]) -> None:
    for name, value in attrs.items():
        if isinstance(value, str):
            casefile.write_attribute(obj, name, value)
        else:  # a number keeps its HDF5 type (a mutant may change it on purpose)
            obj.attrs.create(name, value)


def _write_special(parent: h5py.Group, name: str, s: Special) -> None:
    if s.kind == "soft":
        parent[name] = h5py.SoftLink(s.target)
    elif s.kind == "external":
        parent[name] = h5py.ExternalLink(s.target, "/data")
    elif s.kind == "storage":  # the raw bytes are the mutant's extra file: nothing written here
        ds = parent.create_dataset(name, shape=s.data.shape, dtype=s.data.dtype, track_times=False,
                                   external=[(s.target, 0, s.data.nbytes)])
        _write_attrs(ds, s.attrs)
    elif s.kind == "virtual":  # through the low-level calls: h5py's would record a creation time
        space = h5py.h5s.create_simple(s.data.shape)
        dcpl = h5py.h5p.create(h5py.h5p.DATASET_CREATE)
        dcpl.set_obj_track_times(False)
        dcpl.set_virtual(space, s.target.encode(), b"/data", space)
        dsid = h5py.h5d.create(parent.id, name.encode(), h5py.h5t.py_create(s.data.dtype), space, dcpl=dcpl)
        _write_attrs(h5py.Dataset(dsid), s.attrs)
    else:
        raise ValueError(f"unknown special dataset {s.kind!r}")


def write_tree(tree: Group, path: str) -> None:
    """Writes the tree with casefile's writer: the 1.10 format, no creation times, every
    dataset one chunk with its Fletcher-32 checksum, fixed-length UTF-8 strings."""

    def walk(g: h5py.Group, node: Group) -> None:
        _write_attrs(g, node.attrs)
        for name, m in node.members.items():
            if isinstance(m, Group):
                walk(casefile.create_group(g, name), m)
            elif isinstance(m, Special):
                _write_special(g, name, m)
            elif isinstance(m.data, list):
                _write_attrs(casefile.write_strings(g, name, m.data), m.attrs)
            else:
                _write_attrs(casefile.write_dataset(g, name, m.data), m.attrs)

    with casefile.create_file(path) as f:
        walk(f, tree)


def node_at(tree: Group, path: str):
    node = tree
    for part in path.strip("/").split("/"):
        if part:
            node = node.members[part]
    return node


def _split(path: str) -> Tuple[str, str]:
    head, _, name = path.rpartition("/")
    return head or "/", name


# ---------------------------------------------------------------------------------------------
# The fields of a case

@dataclass(frozen=True)
class Field:
    """An attribute or a dataset of the tree.  path: its HDF5 path (an attribute's is its
    object's path, then its name); kind "f" float, "i" integer, "s" string."""

    path: str
    is_attr: bool
    kind: str
    size: int = 1

    @property
    def name(self) -> str:
        return _split(self.path)[1]


def _kind(value) -> str:
    if isinstance(value, (str, list)):
        return "s"
    dt = np.asarray(value).dtype
    return "i" if dt.kind in "iub" else "f" if dt.kind == "f" else "?"


def fields(tree: Group) -> List[Field]:
    """Every attribute and dataset, in the tree's order."""
    out: List[Field] = []

    def walk(node, path: str) -> None:
        for name, value in node.attrs.items():
            out.append(Field(f"{path.rstrip('/')}/{name}", True, _kind(value)))
        if isinstance(node, Group):
            for name, m in node.members.items():
                sub = f"{path.rstrip('/')}/{name}"
                if isinstance(m, Dataset):
                    out.append(Field(sub, False, _kind(m.data), len(m.data)))
                walk(m, sub)

    walk(tree, "/")
    return out


CHOICES = {"integrator": ("symplectic", "verlet"), "delta_sph_variant": ("molteni", "fourtakas", "antuono"),
           "boundary_model": ("dynamic", "adami", "mdbc"), "motion": ("free", "imposed"),
           "interpolation": ("linear", "cubic")}


def _choices(path: str, plugin_ids: Dict[str, Tuple[str, ...]]) -> Optional[Tuple[str, ...]]:
    """The values a string field may take, None for free text."""
    parts = path.strip("/").split("/")
    if len(parts) == 3 and parts[0] == "plugins" and parts[2] == "id":
        return plugin_ids.get(parts[1], ())
    if len(parts) == 2 and parts[0] == "parameters" and parts[1] not in ("motion", "interpolation"):
        return CHOICES.get(parts[1])
    if len(parts) == 3 and parts[0] == "bodies" and parts[2] in ("motion", "interpolation"):
        return CHOICES[parts[2]]
    return None


def _read(path: str) -> bool:
    """Whether the run reads the field (a `units` attribute and the title are informative)."""
    return _split(path)[1] != "units" and path != "/title"


# ---------------------------------------------------------------------------------------------
# Mutations

@dataclass
class Extra:
    """A file beside the mutant: "bytes" (payload), "fifo", "dir", or "h5" (a file in h5py's
    default format, without checksums, holding payload as /data)."""

    name: str
    kind: str
    payload: object = None


@dataclass
class Mutation:
    cls: str
    path: str  # the field changed
    detail: str  # what was done to it
    refuse: bool  # the format refuses it: only exit 2 is right
    blame: Tuple[str, ...]  # the paths an exit 2 may name
    edit: Callable[[Group], None] = field(repr=False, compare=False, default=lambda t: None)
    extras: List[Extra] = field(default_factory=list)
    # an imposed body of constant velocity: its index, (vx, vy, omega) and (cx, cy, angle) at t = 0
    constant_velocity: Optional[Tuple[int, Tuple[float, float, float], Tuple[float, float, float]]] = None

    @property
    def label(self) -> str:
        return f"{self.path} {self.detail.lstrip()}"


@dataclass
class Context:
    """What a mutation needs beyond the tree: the plugin ids and files sph2d finds."""

    plugin_ids: Dict[str, Tuple[str, ...]]  # kind -> ids
    plugin_files: Dict[Tuple[str, str], str]  # (kind, id) -> shared object

    @classmethod
    def from_solver(cls) -> "Context":
        specs = solver.plugins()
        ids: Dict[str, List[str]] = collections.defaultdict(list)
        for p in specs:
            ids[p.kind].append(p.id)
        return cls({k: tuple(sorted(v)) for k, v in ids.items()},
                   {(p.kind, p.id): p.file for p in specs if p.file})


def _param(tree: Group, name: str, default: float = 0.0) -> float:
    v = node_at(tree, "/parameters").attrs.get(name, default)
    return float(v)


def _domain(tree: Group) -> Tuple[float, float, float, float]:
    return tuple(_param(tree, f"domain_{k}") for k in ("xmin", "xmax", "ymin", "ymax"))


def _fmt(v) -> str:
    if isinstance(v, str):
        return repr(v) if len(v) <= 40 else f"{v[:12]!r}...{v[-8:]!r} ({len(v)} characters)"
    return repr(v.item() if hasattr(v, "item") else v)


def set_attr(path: str, value) -> Callable[[Group], None]:
    """The edit setting the attribute at path (a str, or a numpy value in its HDF5 type)."""
    owner, name = _split(path)

    def edit(tree: Group) -> None:
        node_at(tree, owner).attrs[name] = value

    return edit


def _widened(arr: np.ndarray, value) -> np.ndarray:
    """arr in a type that holds value too, as a builder would store it (2^63 in a uint8
    dataset: a wider integer type; a float in an integer one: float64)."""
    if isinstance(value, float):
        return arr.astype(np.result_type(arr.dtype, np.float64))
    lo, hi = min(int(arr.min(initial=0)), value), max(int(arr.max(initial=0)), value)
    for dt in (arr.dtype, np.dtype(np.int64), np.dtype(np.uint64)):
        if np.iinfo(dt).min <= lo and hi <= np.iinfo(dt).max:
            return arr.astype(dt)
    raise ValueError(f"no integer type holds {lo} and {hi}")


def _set_element(path: str, index: int, value) -> Callable[[Group], None]:
    def edit(tree: Group) -> None:
        ds = node_at(tree, path)
        if isinstance(ds.data, list):
            ds.data = list(ds.data)
            ds.data[index] = value
            return
        arr = ds.data if ds.data.dtype.kind == "f" else _widened(ds.data, value)
        arr = arr.copy()
        arr[index] = value
        ds.data = arr

    return edit


def _current(tree: Group, f: Field, index: int = 0):
    if f.is_attr:
        owner, name = _split(f.path)
        return node_at(tree, owner).attrs[name]
    return node_at(tree, f.path).data[index]


FLOAT_EXTREMES = (0.0, -0.0, 1e-300, -1e-300, 1e-12, -1e-12, 1e6, -1e6, 1e300, -1e300,
                  math.nan, math.inf, -math.inf)
INT_EXTREMES = (0, -1, 2 ** 31, -2 ** 31 - 1, 2 ** 62, 2 ** 63 - 1, -2 ** 63, 2 ** 64 - 1)


def _int_value(v: int):
    return np.uint64(v) if v >= 2 ** 63 else np.int64(v)


def _where(f: Field, rng: random.Random) -> Tuple[Optional[int], str]:
    """An element of a dataset field (None for an attribute) and its label."""
    if f.is_attr:
        return None, ""
    i = rng.randrange(f.size)
    return i, f"[{i}]"


def _extreme(tree: Group, rng: random.Random, ctx: Context) -> Optional[Mutation]:
    cands = [f for f in fields(tree) if f.kind in "fi" and f.size > 0]
    f = rng.choice(cands)
    i, at = _where(f, rng)
    old = _current(tree, f, i or 0)
    if f.kind == "f":
        values = [v for v in FLOAT_EXTREMES
                  if not (f.path == "/parameters/t_end" and math.isfinite(v) and v > float(old))]
        v = rng.choice(values)
        value, refuse = np.float64(v), not math.isfinite(v)
    elif rng.random() < 0.15:  # a float where the format wants an integer
        v = rng.choice((1.5, math.nan))
        value, refuse = np.float64(v), True
    else:
        negative = not f.is_attr and int(np.min(node_at(tree, f.path).data)) < 0
        v = rng.choice([v for v in INT_EXTREMES if not (negative and v >= 2 ** 63)])  # no type holds both
        value, refuse = _int_value(v), f.path == "/format_version" and v != 2
    edit = set_attr(f.path, value) if f.is_attr else _set_element(f.path, i, value.item())
    return Mutation("extreme", f.path, f"{at} = {_fmt(value)} (was {_fmt(old)})", refuse, (f.path,), edit)


POSITIONS_X = ("/particles/x", "/probes/pressure/x", "/probes/height/x", "cx", "outline_x")
POSITIONS_Y = ("/particles/y", "/probes/pressure/y", "/probes/height/y0", "/probes/height/y1", "cy", "outline_y",
               "/parameters/hydrostatic_surface_y")
DOMAIN = tuple(f"/parameters/domain_{k}" for k in ("xmin", "xmax", "ymin", "ymax"))
LENGTHS = ("/parameters/h", "/parameters/dx", "outline_inset")


def _is(f: Field, names: Sequence[str]) -> bool:
    return f.path in names or (f.path.startswith("/bodies/") and f.name in names)


def _inside_checked(tree: Group, f: Field, i: Optional[int]) -> bool:
    """Whether the format checks this position against the domain (a riding probe's is in
    its body's frame, an outline's is not checked)."""
    if f.path in ("/particles/x", "/particles/y") or f.path.startswith("/probes/height/"):
        return True
    if f.path.startswith("/bodies/"):
        return f.name in ("cx", "cy")
    if f.path.startswith("/probes/pressure/"):
        g = node_at(tree, "/probes/pressure")
        body = g.members.get("body")
        return body is None or int(body.data[i]) < 0
    return False


def _moved(tree: Group, rng: random.Random, ctx: Context) -> Optional[Mutation]:
    cands = [f for f in fields(tree) if f.kind == "f" and f.size > 0 and
             _is(f, POSITIONS_X + POSITIONS_Y + DOMAIN + LENGTHS)]
    f = rng.choice(cands)
    i, at = _where(f, rng)
    old = float(_current(tree, f, i or 0))
    xmin, xmax, ymin, ymax = _domain(tree)
    dx = _param(tree, "dx")
    h = _param(tree, "h")
    refuse = False
    if _is(f, LENGTHS):
        factor = rng.choice((1e-6, 1e-3, 1e3, 1e6))
        new = old * factor if old else factor * dx
        how = f"scaled by {factor:g}" if old else f"= {new:g}"
        if f.name in ("h", "dx"):
            ratio = (new if f.name == "h" else h) / (new if f.name == "dx" else dx)
            refuse = not 0.5 <= ratio <= 4.0
    else:
        lo, hi = (xmin, xmax) if _is(f, POSITIONS_X) or f.path in DOMAIN[:2] else (ymin, ymax)
        step = rng.choice((1e6, -1e6, 1e3, -1e3, "outside"))
        if f.name == "outline_y" and rng.random() < 0.5:
            step = 1e6  # the issue's: one vertex of a body raised by 1e6 m
        if step == "outside":
            new = hi + 2 * dx if rng.random() < 0.5 else lo - 2 * dx
            how = f"= {new:g}, just outside the domain [{lo:g}, {hi:g}]"
        else:
            new = old + step
            how = f"moved by {step:+g} m"
        if _inside_checked(tree, f, i):
            refuse = not lo <= new <= hi
        if f.path in DOMAIN:
            bounds = dict(zip(DOMAIN, (xmin, xmax, ymin, ymax)))
            bounds[f.path] = new
            refuse = not (bounds[DOMAIN[0]] < bounds[DOMAIN[1]] and bounds[DOMAIN[2]] < bounds[DOMAIN[3]])
        if f.path in ("/probes/height/y0", "/probes/height/y1"):
            g = node_at(tree, "/probes/height")
            y0 = new if f.name == "y0" else float(g.members["y0"].data[i])
            y1 = new if f.name == "y1" else float(g.members["y1"].data[i])
            refuse = refuse or not y0 < y1
    value = np.float64(new)
    edit = set_attr(f.path, value) if f.is_attr else _set_element(f.path, i, float(value))
    return Mutation("moved", f.path, f"{at} {how} (was {old:g})", refuse, (f.path,), edit)


FREE_ONLY = ("vx", "vy", "omega", "fixed", "force_x", "force_y", "torque")


def _free_bodies(tree: Group) -> List[str]:
    bodies = tree.members.get("bodies")
    if not isinstance(bodies, Group):
        return []
    return [k for k, b in bodies.members.items() if isinstance(b, Group) and b.attrs.get("motion") == "free"]


def _series(tree: Group, rng: random.Random, ctx: Context) -> Optional[Mutation]:
    bodies = _free_bodies(tree)
    if not bodies:
        return None
    k = rng.choice(bodies)
    base = f"/bodies/{k}"
    b = node_at(tree, base)
    v0 = tuple(float(b.attrs.get(n, 0.0)) for n in ("vx", "vy", "omega"))
    t_end = _param(tree, "t_end")
    variant = rng.choice(("wide", "spacing", "decreasing", "repeated", "short", "late", "fast"))
    interp = "linear"
    constant = True
    if variant == "wide":
        interp = rng.choice(("linear", "cubic"))
        t = np.array([-1e300, 1e300]) if interp == "linear" else np.array([-1e300, 0.0, 1e300])
        how = f"times [-1e300, 1e300] ({interp})"
    elif variant == "spacing":
        interp = "cubic"
        t = np.array([0.0, 1e-300, 2e-300, 3e-300, 2 * t_end])
        constant = False
        how = "samples 1e-300 s apart (cubic)"
    elif variant == "decreasing":
        t = np.array([2 * t_end, t_end, 0.0])
        how = "decreasing times"
    elif variant == "repeated":
        t = np.array([0.0, 0.5 * t_end, 0.5 * t_end, 2 * t_end])
        how = "a repeated time"
    elif variant == "short":
        t = np.array([0.0, 0.5 * t_end])
        how = f"ending at t_end/2 = {0.5 * t_end:g} s"
    elif variant == "late":
        t = np.array([1e-12 + 0.25 * t_end, 2 * t_end])
        how = "starting after t = 0"
    else:
        t = np.array([0.0, 2 * t_end])
        how = "velocities of 1e300 m/s"
    n = t.size
    wobble = np.array([0.0, 1e-3, -1e-3, 1e-3, 0.0])[:n] if not constant else np.zeros(n)
    vx = np.full(n, 1e300) if variant == "fast" else v0[0] + wobble
    vy, omega = v0[1] + wobble, np.full(n, v0[2])
    refuse = variant in ("decreasing", "repeated", "short", "late", "fast")

    def edit(tree: Group) -> None:
        body = node_at(tree, base)
        for name in FREE_ONLY:
            body.attrs.pop(name, None)
        body.attrs["motion"] = "imposed"
        body.attrs["interpolation"] = interp
        for name, data in (("t", t), ("vx", vx), ("vy", vy), ("omega", omega)):
            body.members[name] = Dataset(np.asarray(data, dtype=np.float64))

    blame = tuple(f"{base}/{n}" for n in ("t", "vx", "vy", "omega", "interpolation"))
    return Mutation("series", f"{base}/t", how, refuse, blame, edit,
                    constant_velocity=(int(k), v0, tuple(float(b.attrs.get(n, 0.0)) for n in ("cx", "cy", "angle")))
                    if constant and variant == "wide" else None)


def _string(tree: Group, rng: random.Random, ctx: Context) -> Optional[Mutation]:
    cands = [f for f in fields(tree) if f.kind == "s"]
    # the units attributes, which nothing reads, are many: a tenth of the weight each
    f = rng.choices(cands, weights=[1.0 if _read(c.path) else 0.1 for c in cands])[0]
    i, at = _where(f, rng)
    old = _current(tree, f, i or 0)
    choices = _choices(f.path, ctx.plugin_ids)
    variant = rng.choice(("empty", "nul", "long", "unknown"))
    if variant == "empty":
        new = ""
    elif variant == "nul":
        new = old + "\0junk"
    elif variant == "long":
        new = (old or "x") + "x" * rng.choice((300, 4000))
    else:
        options = [s for s in ("bogus", old.upper(), old[:-1], " " + old) if s != old and s.strip(" ") != ""]
        new = rng.choice(options) if options else "bogus"
    if variant == "nul":
        refuse = _read(f.path)
    else:
        refuse = choices is not None and new not in choices
    edit = set_attr(f.path, new) if f.is_attr else _set_element(f.path, i, new)
    return Mutation("string", f.path, f"{at} = {_fmt(new)} (was {_fmt(old)})", refuse, (f.path,), edit)


def _plugin(tree: Group, rng: random.Random, ctx: Context) -> Optional[Mutation]:
    plugins = node_at(tree, "/plugins")
    kind = rng.choice(sorted(plugins.members))
    base = f"/plugins/{kind}"
    pid = plugins.members[kind].attrs.get("id", "")
    variant = rng.choice(("id empty", "id unknown", "id of another kind", "id of another plugin",
                          "file fifo", "file directory", "file truncated", "file missing", "file case"))
    others = [i for i in ctx.plugin_ids.get(kind, ()) if i != pid]
    foreign = sorted({i for k, ids in ctx.plugin_ids.items() if k != kind for i in ids} -
                     set(ctx.plugin_ids.get(kind, ())))
    real = ctx.plugin_files.get((kind, pid))
    if (variant == "id of another plugin" and not others) or (variant == "id of another kind" and not foreign):
        variant = "id unknown"
    if variant == "file truncated" and not real:
        variant = "file missing"
    extras: List[Extra] = []
    blame: Tuple[str, ...] = (f"{base}/id",)
    refuse = True
    if variant.startswith("id"):
        path = f"{base}/id"
        new = {"id empty": "", "id unknown": "nosuch"}.get(variant) or rng.choice(
            others if variant == "id of another plugin" else foreign)
        if variant == "id of another plugin":  # a working plugin, whose parameters may differ
            refuse = False
            blame = tuple(f"{base}/{n}" for n in sorted(set(plugins.members[kind].attrs) | {"id", "file"}))
        edit = set_attr(path, new)
        detail = f"= {new!r} (was {pid!r})"
    else:
        path = f"{base}/file"
        blame = (path,)
        name = f"{kind}.so"
        if variant == "file fifo":
            extras.append(Extra(name, "fifo"))
        elif variant == "file directory":
            extras.append(Extra(name, "dir"))
        elif variant == "file truncated":
            data = pathlib.Path(real).read_bytes()
            cut = rng.randint(min(1000, len(data) // 2), len(data) // 2)
            extras.append(Extra(name, "bytes", data[:cut]))
        elif variant == "file missing":
            name = "missing.so"
        else:
            name = CASE_NAME
        edit = set_attr(path, name)
        detail = f"= {name!r}: {variant[5:]}" + (f" ({len(extras[0].payload)} bytes of {real})"
                                                  if variant == "file truncated" else "")
    return Mutation("plugin", path, detail, refuse, blame, edit, extras)


def _datasets(tree: Group) -> List[Field]:
    return [f for f in fields(tree) if not f.is_attr]


def _link(tree: Group, rng: random.Random, ctx: Context) -> Optional[Mutation]:
    f = rng.choice(_datasets(tree))
    ds = node_at(tree, f.path)
    variant = rng.choice(("external", "external fifo", "soft", "soft dangling", "storage", "virtual"))
    data = ds.data
    if isinstance(data, list):  # strings: their bytes, as the writer stores them
        width = max([len(s.encode("utf-8")) for s in data] + [1])
        data = np.array([s.encode("utf-8") for s in data], dtype=f"S{width}")
    group, name = _split(f.path)
    siblings = [n for n, m in node_at(tree, group).members.items() if isinstance(m, Dataset) and n != name]
    if variant == "soft" and not siblings:
        variant = "soft dangling"
    refuse = variant != "soft"
    extras: List[Extra] = []
    if variant == "external":
        special, detail = Special("external", "external.h5"), "an external link to a copy in a file without checksums"
        extras.append(Extra("external.h5", "h5", data))
    elif variant == "external fifo":
        special, detail = Special("external", "external.fifo"), "an external link to a FIFO"
        extras.append(Extra("external.fifo", "fifo"))
    elif variant == "soft":
        other = f"{group.rstrip('/')}/{rng.choice(siblings)}"
        special, detail = Special("soft", other), f"a soft link to {other}"
    elif variant == "soft dangling":
        special, detail = Special("soft", f"{group.rstrip('/')}/nothing"), "a soft link to nothing"
    elif variant == "storage":
        special = Special("storage", "external.raw", np.asarray(data), dict(ds.attrs))
        detail = "external storage (its raw data in external.raw)"
        extras.append(Extra("external.raw", "bytes", np.ascontiguousarray(data).tobytes()))
    else:
        special = Special("virtual", "source.h5", np.asarray(data), dict(ds.attrs))
        detail = "a virtual dataset over source.h5"
        extras.append(Extra("source.h5", "h5", data))

    def edit(tree: Group) -> None:
        node_at(tree, group).members[name] = special

    return Mutation("link", f.path, f"replaced by {detail}", refuse, (f.path,), edit, extras)


MAKERS = {"extreme": _extreme, "moved": _moved, "series": _series, "string": _string, "plugin": _plugin,
          "link": _link}


def applicable(tree: Group) -> Tuple[str, ...]:
    """The classes this case has fields for (a series needs a free body)."""
    return tuple(c for c in CLASSES if c != "series" or _free_bodies(tree))


def mutations(tree: Group, rng: random.Random, ctx: Context) -> Iterator[Mutation]:
    """Seeded mutations of the tree (which is not changed), the classes dealt in shuffled
    rounds: every class the case has fields for comes once in each round."""
    while True:
        deck = list(applicable(tree))
        rng.shuffle(deck)
        for cls in deck:
            yield MAKERS[cls](tree, rng, ctx)


def write_mutant(tree: Group, m: Mutation, folder: pathlib.Path) -> pathlib.Path:
    """The mutant in `folder` (created), with its extra files; returns the case file."""
    folder.mkdir(parents=True, exist_ok=True)
    t = copy.deepcopy(tree)
    m.edit(t)
    path = folder / CASE_NAME
    write_tree(t, str(path))
    for e in m.extras:
        p = folder / e.name
        if e.kind == "fifo":
            os.mkfifo(p)
        elif e.kind == "dir":
            p.mkdir()
        elif e.kind == "bytes":
            p.write_bytes(e.payload)
        else:  # h5py's defaults: superblock 0, a contiguous dataset, no checksum
            with h5py.File(p, "w") as f:
                f.create_dataset("data", data=e.payload)
    return path


# ---------------------------------------------------------------------------------------------
# The judge

@dataclass
class Outcome:
    index: int
    cls: str
    label: str  # the mutation
    result: str  # "exit N", "signal N", "slow" or "timeout"
    outcome: str  # the row of the summary: the result, or the failure's name
    ok: bool
    message: str = ""  # sph2d's, or what the judge found in the output


def names(message: str, path: str) -> bool:
    """Whether message names the HDF5 path: the path itself (not as the start of a longer
    name: /parameters/h does not name /parameters/hydrostatic_init), or its group's path
    followed by a list of that group's fields holding its name ("/bodies/0/cx, cy = 1, 2",
    "/particles/vx[3] = 0, vy[3] = 1e6")."""
    if re.search(re.escape(path) + r"(?![\w])", message):
        return True
    parent, name = _split(path)
    if parent == "/":
        return False
    item = r"[A-Za-z_]\w*(?:\[\d+\])?(?: = [^,:]*)?"
    for m in re.finditer(re.escape(parent) + r"/(" + item + r"(?:, " + item + r")*)", message):
        if name in re.findall(r"(?:^|, )([A-Za-z_]\w*)", m.group(1)):
            return True
    return False


def names_in_words(message: str, path: str) -> bool:
    """Whether message names the field's group by its path and the field by its bare name
    ("/parameters: parameter 'cfl'", "/parameters/domain_xmin = 1: must be < domain_xmax"):
    not enough for `names`, counted apart to show how near the message is."""
    parent, name = _split(path)
    return (parent != "/" and re.search(re.escape(parent) + r"(?![\w])", message) is not None and
            re.search(r"(?<![\w])" + re.escape(name) + r"(?![\w])", message) is not None)


def _allowed_nan(group: str, name: str, col: int, energy_work: int, outlined: Sequence[bool]) -> bool:
    if group == "probes" and name in ("pressure", "height"):
        return True
    if group == "bodies" and name in ("fx_pressure", "fy_pressure", "torque_pressure"):
        return not outlined[col] if col < len(outlined) else True
    return group == "diagnostics" and name == "edis" and energy_work == 0


def check_output(path: pathlib.Path, tree: Group, m: Mutation) -> Optional[Tuple[str, str]]:
    """None when the output of a completed run is whole and finite where the format wants it
    (and, for an imposed body of constant velocity, reports that velocity); else the failure
    and where."""
    bodies = tree.members.get("bodies")
    outlined = [isinstance(bodies.members[str(k)], Group) and "outline_x" in bodies.members[str(k)].members
                for k in range(len(bodies.members))] if isinstance(bodies, Group) else []
    try:
        with h5py.File(path, "r") as f:
            status = f.attrs.get("status", b"")
            status = status.decode() if isinstance(status, bytes) else str(status)
            if status != "completed":
                return "exit 0 not completed", f"status {status!r}"
            for name in sorted(f["frames"]):
                g = f["frames"][name]
                for k in ("x", "y", "vx", "vy", "rho", "p"):
                    if not np.all(np.isfinite(g[k][...])):
                        return "exit 0 non-finite", f"/frames/{name}/{k}"
            energy_work = int(f["provenance/parameters"].attrs.get("energy_work", 0))
            for group in ("diagnostics", "bodies", "probes"):
                for name, ds in f["series"][group].items():
                    if ds.dtype.kind != "f":
                        continue
                    a = ds[...]
                    a = a.reshape(a.shape[0], -1) if a.ndim == 2 else a.reshape(-1, 1)  # samples x columns
                    for col in range(a.shape[1]):
                        v = a[:, col]
                        bad = np.isinf(v) | (np.isnan(v) & (not _allowed_nan(group, name, col, energy_work,
                                                                              outlined)))
                        if bad.any():
                            return "exit 0 non-finite", f"/series/{group}/{name}[{int(np.argmax(bad))}, {col}]"
            if m.constant_velocity:  # it moves as v t and reports v at every sample
                k, v, start = m.constant_velocity
                t = f["series/diagnostics/time"][...]
                series = f["series/bodies"]
                for name, want in zip(("vx", "vy", "omega"), v):
                    got = series[name][:, k]
                    if not np.allclose(got, want, rtol=1e-9, atol=1e-12):
                        worst = got[int(np.argmax(np.abs(got - want)))]
                        return "exit 0 wrong result", f"/series/bodies/{name} = {worst:g}, imposed {want:g}"
                for name, x0, want in zip(("x", "y", "angle"), start, v):
                    got, exact = series[name][:, k], x0 + want * t
                    if not np.allclose(got, exact, rtol=0, atol=1e-9 * max(1.0, abs(x0))):
                        i = int(np.argmax(np.abs(got - exact)))
                        return ("exit 0 wrong result", f"/series/bodies/{name} = {got[i]:.9g} at t = {t[i]:g} s, "
                                f"{exact[i]:.9g} at the imposed velocity")
    except (OSError, KeyError) as e:
        return "exit 0 output unreadable", str(e)
    return None


# seconds a run stopped at the time limit with SIGTERM has to say where it was
TERM_GRACE = 10.0


def run_one(exe: str, folder: pathlib.Path, timeout: float) -> Tuple[str, str]:
    """Runs the mutant in its folder, in a process group of its own (killed whole at the time
    limit) with ADDRESS_SPACE bytes of address space: ("exit N" | "signal N" | "slow" | "timeout",
    stderr)."""
    env = dict(os.environ, OMP_WAIT_POLICY="passive", OMP_NUM_THREADS="1")
    cmd = [exe, "run", CASE_NAME, "-o", "out.h5", "--quiet", "--threads", "1"]
    if os.environ.get("SPH2D_SANITIZE") != "1":  # ASan reserves terabytes of address space
        cmd = ["sh", "-c", f'ulimit -v {ADDRESS_SPACE >> 10} && exec "$@"', "sh"] + cmd
    p = subprocess.Popen(cmd, cwd=folder, stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL,
                         stderr=subprocess.PIPE, text=True, errors="replace", env=env, start_new_session=True)
    try:
        _, err = p.communicate(timeout=timeout)
    except subprocess.TimeoutExpired:
        # SIGTERM first: sph2d stops between steps and says where it was.  A run that answers
        # having advanced its time is slow (a case that asks for many steps), not hung; one
        # that does not answer, or never left t = 0, is hung
        os.killpg(p.pid, signal.SIGTERM)
        try:
            _, err = p.communicate(timeout=TERM_GRACE)
        except subprocess.TimeoutExpired:
            os.killpg(p.pid, signal.SIGKILL)
            _, err = p.communicate()
            return "timeout", f"no end within {timeout:g} s, nor {TERM_GRACE:g} s after SIGTERM; " + err
        at = re.search(r"interrupted at step (\d+), t = (\S+) s", err)
        if p.returncode == 143 and at and int(at.group(1)) > 0 and float(at.group(2)) > 0.0:
            return "slow", f"still stepping after {timeout:g} s: " + err
        return "timeout", f"no end within {timeout:g} s; " + err
    return (f"signal {-p.returncode}" if p.returncode < 0 else f"exit {p.returncode}"), err


def _steps(out: pathlib.Path) -> int:
    try:
        with h5py.File(out, "r") as f:
            return int(f["provenance"].attrs.get("steps", -1))
    except (OSError, KeyError):
        return -1


def judge(result: str, message: str, m: Mutation, out: pathlib.Path, tree: Group) -> Tuple[str, bool, str]:
    """The outcome of the mutant's run, whether it is right, and what the judge found."""
    if result == "exit 2":
        if any(names(message, p) for p in m.blame):
            return "exit 2", True, ""
        if any(names_in_words(message, p) for p in m.blame):
            return "exit 2 naming the field in words", False, ""
        return "exit 2 not naming the field", False, ""
    if result == "exit 3":
        if m.refuse:
            return "exit 3 refused by the format", False, ""
        if not out.exists():
            return "exit 3 at set-up", False, ""
        # allowed, but counted apart: an instability in the first step may be a set-up the
        # solver should have refused
        return ("exit 3 in the first step" if 0 <= _steps(out) <= 1 else "exit 3"), True, ""
    if result == "slow":
        # what the format refuses must be refused at set-up, not run however slowly
        return ("slow, refused by the format", False, "") if m.refuse else ("slow", True, "")
    if result == "exit 0":
        if m.refuse:
            return "exit 0 refused by the format", False, ""
        bad = check_output(out, tree, m)
        return ("exit 0", True, "") if bad is None else (bad[0], False, bad[1])
    return result, False, ""


def _last_line(text: str) -> str:
    lines = [ln for ln in text.splitlines() if ln.strip()]
    return lines[-1] if lines else ""


def _keep(folder: pathlib.Path, dest: pathlib.Path) -> None:
    """Copies a mutant's folder (a FIFO as a new FIFO: copying it would block)."""
    dest.mkdir(parents=True, exist_ok=True)
    for p in folder.iterdir():
        q = dest / p.name
        mode = p.lstat().st_mode
        if stat.S_ISFIFO(mode):
            os.mkfifo(q)
        elif stat.S_ISDIR(mode):
            q.mkdir(exist_ok=True)
        else:
            shutil.copy2(p, q)


@dataclass
class Summary:
    count: int
    seed: int
    case: str = ""
    outcomes: List[Outcome] = field(default_factory=list)

    @property
    def failures(self) -> List[Outcome]:
        return [o for o in self.outcomes if not o.ok]

    def table(self) -> Dict[str, Dict[str, int]]:
        """class -> outcome -> count."""
        t: Dict[str, Dict[str, int]] = {}
        for o in self.outcomes:
            t.setdefault(o.cls, collections.Counter())[o.outcome] += 1
        return {c: dict(sorted(t[c].items())) for c in CLASSES if c in t}

    def failure_groups(self) -> Dict[Tuple[str, str, str], List[Outcome]]:
        """The failures by class, outcome and field changed."""
        groups: Dict[Tuple[str, str, str], List[Outcome]] = {}
        for o in self.failures:
            groups.setdefault((o.cls, o.outcome, o.label.split(" ", 1)[0]), []).append(o)
        return dict(sorted(groups.items(), key=lambda kv: (CLASSES.index(kv[0][0]), kv[0][1:])))

    def text(self, every: bool = False) -> str:
        """The table by class and outcome, then the failures: grouped by class, outcome and
        field with one example each (every one of them with `every`)."""
        total = collections.Counter(o.outcome for o in self.outcomes)
        lines = [f"{self.count} semantic mutants of {self.case} (seed {self.seed}): " +
                 ", ".join(f"{k}: {v}" for k, v in sorted(total.items()))]
        for cls, row in self.table().items():
            lines.append(f"  {cls:8s} " + ", ".join(f"{k}: {v}" for k, v in row.items()))
        if every:
            for o in self.failures:
                lines.append(f"  FAILED mutant {o.index} ({o.cls}: {o.label}): {o.outcome}: {_last_line(o.message)}")
        else:
            for (cls, outcome, path), group in self.failure_groups().items():
                o = group[0]
                lines.append(f"  FAILED {cls}, {outcome}, {path}: {len(group)}, e.g. mutant {o.index} ({o.label}): "
                             f"{_last_line(o.message)}")
        return "\n".join(lines)


def check(case_path: str, count: int = 500, seed: int = 1, workers: int = 2, timeout: float = 30.0,
          keep: Optional[str] = None) -> Summary:
    """Runs `count` semantic mutants of case_path and judges each; the folders of those that
    failed are copied into `keep` (when given) as mutant-<index>-<class>/."""
    tree = read_tree(case_path)
    ctx = Context.from_solver()
    rng = random.Random(seed)
    exe = solver.executable()
    summary = Summary(count, seed, case_path)
    with tempfile.TemporaryDirectory(prefix="sphval-semantic-") as tmp:
        def one(i: int, m: Mutation, folder: pathlib.Path) -> Outcome:
            result, err = run_one(exe, folder, timeout)
            outcome, ok, found = judge(result, err, m, folder / "out.h5", tree)
            o = Outcome(i, m.cls, m.label, result, outcome, ok, found or err.strip())
            if not o.ok and keep:
                _keep(folder, pathlib.Path(keep) / f"mutant-{i}-{m.cls}")
            shutil.rmtree(folder, ignore_errors=True)
            return o

        with concurrent.futures.ThreadPoolExecutor(max_workers=max(1, workers)) as pool:
            pending: collections.deque = collections.deque()
            deal = mutations(tree, rng, ctx)
            for i in range(count):
                m = next(deal)
                folder = pathlib.Path(tmp) / f"m{i}"
                write_mutant(tree, m, folder)  # in this thread: the generator's order is the seed's
                pending.append(pool.submit(one, i, m, folder))
                while len(pending) > 2 * workers:  # a few mutants on disk at a time
                    summary.outcomes.append(pending.popleft().result())
            summary.outcomes += [j.result() for j in pending]
    return summary
