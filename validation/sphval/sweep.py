"""Parameter sweeps of one case: the Cartesian product of --sweep KEY=V1,V2,... options, run
on an executor (sphval.executor), and their report.

A swept KEY is a case parameter, a plugin parameter KIND.NAME (as --set takes them), or
`resolution` (the case's resolution names: a convergence study).  The runs go to
runs/sweeps/<case>-<keys>[-<resolution>][-<hash of the --set and --plugin options>]/<point>/,
one directory per point, so no two concurrent runs share one; the report (index.html,
sweep.csv, figures/) to <that folder>/report unless --out says otherwise.  The report draws,
for each metric of the case, its value against the first swept key (one line per value of
the other keys) with its tolerance, and tabulates the runs with links to their directories.
"""

from __future__ import annotations

import hashlib
import itertools
import json
import os
import pathlib
import re
import shutil
from dataclasses import dataclass
from typing import Dict, List, Mapping, Optional, Sequence, Tuple

import pandas as pd

from sphval import cases, executor as executors, metrics, run as runmod
from sphval.errors import InputError
from sphval.params import unknown
from sphval.report import CSS, _e, _figure, _num
from sphval.solver import PLUGIN_KINDS

RESOLUTION = "resolution"


@dataclass(frozen=True)
class Axis:
    """One --sweep option: a key and its values, as given."""

    key: str
    values: Tuple[str, ...]


@dataclass(frozen=True)
class Point:
    """One run of a sweep: the swept values, and the resolution, --set overrides and
    directory of its run."""

    values: Dict[str, str]
    resolution: str
    sets: Dict[str, str]
    dir: pathlib.Path

    @property
    def label(self) -> str:
        return ", ".join(f"{k}={v}" for k, v in self.values.items())


# ---------------------------------------------------------------- the command line


def _check_key(item: str, key: str, values: Sequence[str], case) -> None:
    """InputError naming the --sweep item when its key is no parameter of the case (plugin
    parameters' names are checked once the plugins are known: plan())."""
    if key == RESOLUTION:
        for v in values:
            if v not in case.RESOLUTIONS:
                raise InputError(f"--sweep {item}: {unknown(v, case.RESOLUTIONS, 'resolution')}")
    elif "." in key:
        kind, _, name = key.partition(".")
        if kind not in PLUGIN_KINDS or not name:
            raise InputError(f"--sweep {item}: a plugin parameter is KIND.NAME with KIND one of "
                             f"{', '.join(PLUGIN_KINDS)}")
    elif key not in case.PARAMETERS:
        raise InputError(f"--sweep {item}: {unknown(key, [*case.PARAMETERS, RESOLUTION], case.NAME + ' parameter')}")


def parse(items: Sequence[str], case_name: str, sets: Optional[Mapping[str, str]] = None) -> List[Axis]:
    """The axes of --sweep KEY=V1,V2,... options; InputError naming the item for one without
    '=', without values, with an empty or repeated value, of an unknown key, a key swept
    twice or also given by --set."""
    case = cases.get(case_name)
    axes: List[Axis] = []
    for item in items:
        key, sep, text = item.partition("=")
        key = key.strip()
        if not sep or not key:
            raise InputError(f"--sweep {item!r}: expected KEY=V1,V2,...")
        values = [v.strip() for v in text.split(",")]
        if not text.strip():
            raise InputError(f"--sweep {item!r}: no values after '='")
        if not all(values):
            raise InputError(f"--sweep {item!r}: an empty value in the list")
        twice = sorted({v for v in values if values.count(v) > 1})
        if twice:
            raise InputError(f"--sweep {item!r}: {', '.join(twice)} given twice")
        _check_key(item, key, values, case)
        if any(a.key == key for a in axes):
            raise InputError(f"--sweep {item}: {key} is swept by an earlier --sweep")
        if key in (sets or {}):
            raise InputError(f"--sweep {item}: {key} is also given by --set {key}={sets[key]}")
        axes.append(Axis(key, tuple(values)))
    return axes


def _safe(text: str) -> str:
    """A file name for `text`: anything but letters, digits and . _ + - becomes _."""
    return re.sub(r"[^A-Za-z0-9._+-]", "_", text)


def _slug(name: Sequence[str]) -> str:
    """A short file name for a metric (quantity, reference, metric)."""
    return re.sub(r"_+", "_", _safe("_".join(name))).strip("_")[:60]


def root_dir(case_name: str, resolution: str, sets: Mapping[str, str], plugins: Mapping[str, str],
             axes: Sequence[Axis]) -> pathlib.Path:
    """runs/sweeps/<case>-<keys>, then the resolution unless it is swept, and a hash of the
    --set and --plugin options when there are some."""
    keys = [a.key for a in axes]
    name = "-".join([case_name, *keys] + ([] if RESOLUTION in keys else [resolution]))
    if sets or plugins:
        blob = json.dumps([sorted(sets.items()), sorted(plugins.items())])
        name += "-" + hashlib.sha256(blob.encode()).hexdigest()[:8]
    return runmod.runs_root() / "sweeps" / _safe(name)


def plan(case_name: str, resolution: str, sets: Mapping[str, str], plugins: Mapping[str, str],
         axes: Sequence[Axis], root: pathlib.Path) -> List[Point]:
    """Every point of the product of the axes, each built and checked (InputError naming the
    point), none the same run as another (values such as 0.02 and 2e-2)."""
    keys = [a.key for a in axes]
    points: List[Point] = []
    seen: Dict[str, str] = {}
    for combo in itertools.product(*(a.values for a in axes)):
        values = dict(zip(keys, combo))
        res = values.get(RESOLUTION, resolution)
        psets = {**sets, **{k: v for k, v in values.items() if k != RESOLUTION}}
        point = Point(values, res, psets, root / _safe("-".join(f"{k}_{v}" for k, v in values.items())))
        try:
            _, params, plugin_params, _, _ = runmod.prepare(case_name, res, psets, plugins)
        except InputError as e:
            raise InputError(f"--sweep point {point.label}: {e}") from None
        same = json.dumps([res, params, plugin_params], sort_keys=True, default=str)
        if same in seen:
            raise InputError(f"--sweep points {seen[same]} and {point.label} are the same run")
        seen[same] = point.label
        points.append(point)
    return points


def run(case_name: str, items: Sequence[str], resolution: str = "default",
        sets: Optional[Mapping[str, str]] = None, plugins: Optional[Mapping[str, str]] = None,
        threads: Optional[int] = None, executor: executors.ExecutorArg = None, workers: Optional[int] = None,
        force: bool = False, out=None) -> Tuple[List[runmod.Run], str]:
    """Runs the sweep of --sweep `items` (every point checked before the first one is
    submitted) and writes its report; (the Runs in the points' order, the report's
    index.html)."""
    sets, plugins = dict(sets or {}), dict(plugins or {})
    axes = parse(items, case_name, sets)
    threads = executors.threads_per_run(threads)
    executors.check(executor, workers, threads)
    root = root_dir(case_name, resolution, sets, plugins, axes)
    points = plan(case_name, resolution, sets, plugins, axes, root)
    jobs = [executors.Job(case_name, p.resolution, p.sets, plugins, threads, str(p.dir), force, label=p.label)
            for p in points]
    with executors.using(executor, workers, threads) as (ex, description):
        print(f"== sweep of {case_name} over {', '.join(a.key for a in axes)}: {len(jobs)} runs on "
              f"{description}, {threads} sph2d thread{'s' if threads > 1 else ''} each", flush=True)
        runs = executors.run_all(jobs, ex, title="sweep")
    return runs, write(case_name, axes, points, runs, out or root / "report")


# ---------------------------------------------------------------- the report


def x_value(r: runmod.Run, key: str):
    """The value of a swept key in a run: its parameter (for `resolution`, the case's
    resolution parameter, H/dx or the like)."""
    if key == RESOLUTION:
        return r.params.get(r.module.RESOLUTION_PARAM)
    if "." in key:
        kind, _, name = key.partition(".")
        return r.plugin_params.get(kind, {}).get(name)
    return r.params.get(key)


def _resolution_name(case) -> str:
    """The case's resolution parameter as it reads: H/dx for H_over_dx."""
    return case.RESOLUTION_PARAM.replace("_over_", "/")


def x_label(case, key: str) -> str:
    """The axis label of a swept key, with its unit."""
    if key == RESOLUTION:
        return f"{_resolution_name(case)} (resolution)"
    unit = case.PARAMETERS[key].unit if key in case.PARAMETERS else ""
    return f"{key} ({unit})" if unit not in ("", "1") else key


def _numeric(values) -> bool:
    return all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in values)


def table(axes: Sequence[Axis], points: Sequence[Point], runs: Sequence[runmod.Run]) -> pd.DataFrame:
    """sweep.csv: a row per metric of each run, after the swept values (and, for a resolution
    sweep, the resolution parameter's value), the run's directory and status."""
    rows = []
    for p, r in zip(points, runs):
        head = dict(p.values)
        if RESOLUTION in p.values:
            head[r.module.RESOLUTION_PARAM] = x_value(r, RESOLUTION)
        head.update(run_dir=str(r.dir), status=r.status)
        for m in r.metric_rows:
            rows.append({**head, **{c: m.get(c) for c in metrics.COLUMNS}})
    return pd.DataFrame(rows)


def _series(axes: Sequence[Axis], points: Sequence[Point], runs: Sequence[runmod.Run]):
    """{(quantity, reference, metric): {label of the other keys' values: [(x, value, tolerance,
    passed)]}} over the completed runs, x the first key's value."""
    key = axes[0].key
    out: Dict[tuple, Dict[str, list]] = {}
    for p, r in zip(points, runs):
        if not r.ok:
            continue
        group = ", ".join(f"{k}={v}" for k, v in list(p.values.items())[1:])
        for m in r.metric_rows:
            line = out.setdefault((m["quantity"], m["reference"], m["metric"]), {}).setdefault(group, [])
            line.append((x_value(r, key), float(m["value"]), float(m["tolerance"]), bool(m["passed"])))
    return out


def _figure_of(case, axis: Axis, name: tuple, lines: Dict[str, list], path: str) -> str:
    """The figure of one metric against the first key: one line per group, the tolerance
    dashed (both signs when a value is negative), failing points crossed."""
    from sphval import figures  # matplotlib only when drawing

    quantity, reference, metric = name
    fig, ax = figures.new(f"{quantity}: {metric}", x_label(case, axis.key), f"{metric} (vs {reference})")
    xs_all = [x for pts in lines.values() for x, *_ in pts]
    numeric = _numeric(xs_all)
    where = (lambda x: x) if numeric else (lambda x: [str(v) for v in axis.values].index(str(x)))
    tol: Dict[float, float] = {}
    negative = False
    for k, (group, pts) in enumerate(lines.items()):
        pts = sorted(pts, key=lambda t: where(t[0]))
        xs = [where(x) for x, *_ in pts]
        ax.plot(xs, [v for _, v, _, _ in pts], "o-", ms=4, color=figures.SIM_COLOURS[k % len(figures.SIM_COLOURS)],
                label=group or "sph2d")
        bad = [(where(x), v) for x, v, _, ok in pts if not ok]
        if bad:
            ax.plot(*zip(*bad), "x", ms=9, mew=1.5, color="C3", label="fails its tolerance" if k == 0 else None)
        tol.update({where(x): t for x, _, t, _ in pts})
        negative = negative or any(v < 0 for _, v, _, _ in pts)
    tx = sorted(tol)
    for sign in ((1, -1) if negative else (1,)):
        ax.plot(tx, [sign * tol[x] for x in tx], "k--", lw=1.0, label="tolerance" if sign == 1 else None)
    if axis.key == RESOLUTION and numeric and min(xs_all) > 0:
        ax.set_xscale("log", base=2)  # the resolutions double: evenly spaced
        ax.set_xticks(sorted(set(xs_all)), [f"{x:g}" for x in sorted(set(xs_all))])
    elif not numeric:
        ax.set_xticks(range(len(axis.values)), list(axis.values))
    return figures.save(fig, path)


def _runs_html(axes: Sequence[Axis], points: Sequence[Point], runs: Sequence[runmod.Run], out: pathlib.Path) -> str:
    """The table of the runs: swept values, status, metrics passed, links to the directory and
    its metrics.csv."""
    keys = [a.key for a in axes]
    head = "".join(f"<th>{_e(k)}</th>" for k in keys) + ("<th>status</th><th>metrics passed</th>"
                                                        "<th>sph2d wall time</th><th>run directory</th><th>message</th>")
    rows = []
    for p, r in zip(points, runs):
        df = r.metrics
        ok = r.ok and not df.empty and bool(df["passed"].all())
        rel = os.path.relpath(r.dir, out).replace(os.sep, "/")
        cells = "".join(f"<td>{_e(p.values[k])}" + (f" ({_e(_resolution_name(r.module))} = {_e(x_value(r, k))})"
                                                     if k == RESOLUTION else "") + "</td>" for k in keys)
        rows.append(f"<tr>{cells}<td class='{'pass' if ok else 'fail'}'>{_e(r.status)}</td>"
                    f"<td class='num'>{int(df['passed'].sum())}/{len(df)}</td>"
                    f"<td class='num'>{_num(r.provenance.get('wall_time_s'), 3)} s</td>"
                    f"<td><a href='{_e(rel)}/'>{_e(r.dir.name)}</a> (<a href='{_e(rel)}/metrics.csv'>metrics.csv</a>)"
                    f"</td><td>{_e(r.message)}</td></tr>")
    return f"<table><tr>{head}</tr>{''.join(rows)}</table>"


def write(case_name: str, axes: Sequence[Axis], points: Sequence[Point], runs: Sequence[runmod.Run],
          out_dir) -> str:
    """Writes the sweep's report into `out_dir` (index.html, sweep.csv, figures/*.png);
    returns the path of index.html."""
    case = cases.get(case_name)
    out = pathlib.Path(out_dir)
    figdir = out / "figures"
    if figdir.is_dir():
        shutil.rmtree(figdir)  # no figure of an earlier sweep survives
    figdir.mkdir(parents=True, exist_ok=True)
    table(axes, points, runs).to_csv(out / "sweep.csv", index=False)
    keys = ", ".join(a.key for a in axes)
    base = runs[0] if runs else None
    parts = [f"<!DOCTYPE html><html lang='en'><head><meta charset='utf-8'><title>sph2d sweep: {_e(case_name)} "
             f"over {_e(keys)}</title><style>{CSS}</style></head><body>",
             f"<h1>{_e(case.TITLE)}: sweep over {_e(keys)}</h1>",
             f"<p>{len(runs)} runs of <code>{_e(case_name)}</code>, the product of "
             + "; ".join(f"<code>{_e(a.key)}</code> = {_e(', '.join(a.values))}" for a in axes)
             + (f", {_e(base.provenance.get('threads', '?'))} sph2d threads each" if base else "")
             + ". <a href='sweep.csv'>sweep.csv</a> holds every metric of every run.</p>",
             "<h2>Runs</h2>", _runs_html(axes, points, runs, out), "<h2>Metrics</h2>"]
    series = _series(axes, points, runs)
    if not series:
        parts.append("<p class='fail'>No run completed: nothing to draw.</p>")
    for k, (name, lines) in enumerate(series.items()):
        path = _figure_of(case, axes[0], name, lines, str(figdir / f"m{k:02d}_{_slug(name)}.png"))
        caption = (f"{name[0]}, {name[2]} against {name[1]}, for each {x_label(case, axes[0].key)}; dashed: "
                   "the tolerance (a metric passes when |value| <= tolerance), crosses: runs that fail it.")
        parts.append(_figure(path, caption, out))
    parts.append("</body></html>")
    index = out / "index.html"
    index.write_text("\n".join(parts), encoding="utf-8")
    return str(index)
