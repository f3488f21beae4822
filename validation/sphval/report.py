"""The HTML report of run directories: summary, one section per case (figures, metrics, provenance), convergence.

The report is a folder (index.html, metrics.csv, convergence.csv, figures/*.png) that opens
from the file system: relative links only, inline CSS, no script and nothing from a network.
"""

from __future__ import annotations

import datetime
import html
import math
import os
import pathlib
import shutil
from typing import Callable, Dict, Iterable, List, Optional, Sequence

import pandas as pd

from sphval import __version__, cases, known, metrics, run as runmod, solver
from sphval.errors import InputError
from sphval.suite import CONVERGENCE_CASES

RES_ORDER = {r: k for k, r in enumerate(cases.RESOLUTION_NAMES)}
CSS = """
body{font-family:sans-serif;max-width:1150px;margin:1em auto;padding:0 1em;color:#222}
h1{font-size:1.5em}h2{border-bottom:2px solid #ccc;padding-bottom:.2em;margin-top:2em}h3{font-size:1.05em}
table{border-collapse:collapse;font-size:.82em;margin:.5em 0 1em}
td,th{border:1px solid #ccc;padding:.2em .45em;text-align:left;vertical-align:top}
th{background:#f2f2f2}td.num{text-align:right;font-family:monospace}
.pass{background:#e4f5e4;color:#155d15;font-weight:bold}.fail{background:#fbe3e3;color:#8b1111;font-weight:bold}
.known{background:#fdf0d5;color:#7a4b00;font-weight:bold}
.note{color:#666;font-size:.9em}figure{display:inline-block;margin:.4em;vertical-align:top;max-width:100%}
figure img{max-width:100%;border:1px solid #ddd}figcaption{font-size:.8em;color:#444;max-width:700px}
details{margin:.4em 0}summary{cursor:pointer}code{font-size:.95em}
"""


def _e(x) -> str:
    return html.escape(str(x))


def _num(v, digits: int = 4) -> str:
    try:
        f = float(v)
    except (TypeError, ValueError):
        return _e(v)
    if not math.isfinite(f):
        return "n/a"
    return f"{f:.{digits}g}"


def discover(root: Optional[pathlib.Path] = None) -> List[pathlib.Path]:
    root = root or runmod.runs_root()
    return sorted(p.parent for p in root.rglob("run.json")) if root.is_dir() else []


def _order(r: runmod.Run):
    variants = list(cases.get(r.case).VARIANTS)
    v = variants.index(r.variant) if r.variant in variants else len(variants)
    return (cases.NAMES.index(r.case), v, r.variant, RES_ORDER.get(r.resolution, 9))


def _headline(runs: List[runmod.Run]) -> List[runmod.Run]:
    """The run that stands for each case and variant in the summary: the default resolution,
    else the finest there is."""
    best: Dict[tuple, runmod.Run] = {}
    for r in runs:
        key = (r.case, r.variant)
        cur = best.get(key)
        rank = 10 if r.resolution == "default" else RES_ORDER.get(r.resolution, 0)
        if cur is None or rank > (10 if cur.resolution == "default" else RES_ORDER.get(cur.resolution, 0)):
            best[key] = r
    return sorted(best.values(), key=_order)


def _metrics_table(df: pd.DataFrame, with_case: bool = True, details: bool = True) -> str:
    cols = (["case"] if with_case else []) + ["resolution", "quantity", "reference", "metric", "value",
                                               "tolerance", "passed"]
    head = "".join(f"<th>{_e(c)}</th>" for c in cols) + ("<th>sim</th><th>ref</th><th>why this tolerance</th>"
                                                         if details else "")
    rows = []
    for _, r in df.iterrows():
        cells = []
        for c in cols:
            if c == "passed":
                ok, why = bool(r[c]), r.get("known", "")
                if why:  # a known failure (sphval.known): its reason in the cell's title
                    text = "pass (listed as a known failure)" if ok else "FAIL (known)"
                    cells.append(f'<td class="known" title="{_e(why)}">{_e(text)}</td>')
                else:
                    cells.append(f'<td class="{"pass" if ok else "fail"}">{"pass" if ok else "FAIL"}</td>')
            elif c in ("value", "tolerance"):
                cells.append(f'<td class="num">{_num(r[c])}</td>')
            else:
                cells.append(f"<td>{_e(r[c])}</td>")
        if details:
            cells.append(f'<td class="num">{_num(r.get("sim"))}</td><td class="num">{_num(r.get("ref"))}</td>')
            why = r.get("known", "")
            cells.append(f'<td class="note">{_e(r.get("note", ""))}'
                         + (f'<br><b>Known failure:</b> {_e(why)}' if why else "") + '</td>')
        rows.append("<tr>" + "".join(cells) + "</tr>")
    return f"<table><tr>{head}</tr>{''.join(rows)}</table>"


def _provenance(r: runmod.Run) -> str:
    p = r.provenance
    items = [("run directory", str(r.dir)), ("status", f"{r.status}" + (f": {r.message}" if r.message else "")),
             ("sph2d", f"{p.get('sph2d_version', '?')} (git {p.get('git_revision', '?')}, ABI {p.get('abi_version', '?')})"),
             ("harness", f"sphval {__version__} (git {p.get('harness_revision', '?')})"),
             ("plugins", "; ".join(f"{k}: {v.get('id')} {v.get('version')}" + (f" ({v.get('file')})" if v.get("file") else "")
                                   for k, v in sorted(p.get("plugins", {}).items()))),
             ("particles", f"{p.get('particles', '?')} ({p.get('fluid_particles', '?')} fluid)"),
             ("steps", p.get("steps", "?")), ("wall time", f"{_num(p.get('wall_time_s'), 3)} s on "
                                                            f"{p.get('threads', '?')} threads, pair loop "
                                                            f"{p.get('pair_loop', '?')}"),
             ("started", p.get("started_utc", "?")),
             ("sph2d re-run", "no: inputs unchanged" if r.skipped else "yes")]
    if r.sets:
        items.append(("--set", " ".join(f"{k}={v}" for k, v in r.sets.items())))
    if r.plugins:
        items.append(("--plugin", " ".join(f"{k}={v}" for k, v in r.plugins.items())))
    if r.plugin_params:
        items.append(("plugin parameters", "; ".join(f"{k}.{n}={v}" for k, d in r.plugin_params.items()
                                                     for n, v in d.items())))
    rows = "".join(f"<tr><th>{_e(k)}</th><td>{_e(v)}</td></tr>" for k, v in items)
    case = cases.get(r.case)
    prow = "".join(f"<tr><td>{_e(k)}</td><td class='num'>{_e(v)}</td><td>{_e(case.PARAMETERS[k].unit) if k in case.PARAMETERS else ''}</td></tr>"
                   for k, v in r.params.items())
    title = f"{r.case} {r.variant} {r.resolution}".replace("  ", " ")
    return (f"<details><summary>Provenance: {_e(title)} ({_e(r.resolution_text)}, {_e(r.status)})</summary>"
            f"<table>{rows}</table><table><tr><th>parameter</th><th>value</th><th>unit</th></tr>{prow}</table></details>")


def convergence_table(runs: Sequence[runmod.Run]) -> pd.DataFrame:
    """Each metric of the convergence cases at coarse, default and fine, and the observed
    order of its sequence (metrics.observed_order; the resolutions double each time)."""
    rows = []
    groups: Dict[tuple, Dict[str, runmod.Run]] = {}
    for r in runs:
        if r.case in CONVERGENCE_CASES and r.ok:
            groups.setdefault((r.case, r.variant), {})[r.resolution] = r
    for (case, variant), by_res in sorted(groups.items(), key=lambda kv: _order(next(iter(kv[1].values())))):
        mod = cases.get(case)
        res_values = [mod.RESOLUTIONS[k] for k in cases.RESOLUTION_NAMES]
        ratio = res_values[1] / res_values[0]
        table: Dict[tuple, Dict[str, float]] = {}
        for res, r in by_res.items():
            for _, m in r.metrics.iterrows():
                table.setdefault((m["quantity"], m["reference"], m["metric"]), {})[res] = float(m["value"])
        for (q, ref, met), vals in table.items():
            seq = [vals.get(k, float("nan")) for k in cases.RESOLUTION_NAMES]
            rows.append(dict(case=case, quantity=q, reference=ref, metric=met, coarse=seq[0], default=seq[1],
                             fine=seq[2], observed_order=metrics.observed_order(seq, ratio)))
    return pd.DataFrame(rows, columns=["case", "quantity", "reference", "metric", "coarse", "default", "fine",
                                       "observed_order"])


def _convergence_html(conv: pd.DataFrame, runs: Sequence[runmod.Run]) -> str:
    if conv.empty:
        return "<p>No completed runs of the convergence cases.</p>"
    have = {r.resolution for r in runs if r.case in CONVERGENCE_CASES and r.ok}
    note = ""
    if "fine" not in have:
        note = ("<p class='note'>The fine runs are not in this report (they take long: "
                "<code>sphval report-suite --convergence</code>, nightly); the observed order needs all three.</p>")
    head = "".join(f"<th>{c}</th>" for c in conv.columns)
    body = "".join("<tr>" + "".join(
        f"<td class='num'>{_num(v)}</td>" if c in ("coarse", "default", "fine", "observed_order") else f"<td>{_e(v)}</td>"
        for c, v in r.items()) + "</tr>" for _, r in conv.iterrows())
    res = "; ".join(f"{m.NAME}: " + ", ".join(f"{k} {m.RESOLUTION_PARAM.replace('_over_', '/')} = {v}"
                                              for k, v in m.RESOLUTIONS.items()) for m in map(cases.get, CONVERGENCE_CASES))
    return (f"<p>Metric values at each resolution ({_e(res)}) and the observed order "
            "p = ln(|f<sub>c</sub> - f<sub>d</sub>| / |f<sub>d</sub> - f<sub>f</sub>|) / ln 2 of the sequence "
            "(n/a: fewer than three resolutions, or differences of changing sign: no asymptotic range). "
            "A metric against an experiment converges to the model's error, not to zero.</p>"
            f"{note}<table><tr>{head}</tr>{body}</table>")


def _snapshot_name(r: runmod.Run) -> str:
    """Unique per run directory (runs/<case>/<name>): variants and custom runs do not collide."""
    safe = "".join(c if c.isalnum() or c in "-_" else "_" for c in r.dir.name)
    return f"{r.case}_{safe}_snapshots.png"


def write(run_dirs: Optional[Iterable] = None, out_dir="reports/latest", banner: Optional[str] = None,
          extra: Optional[Callable[[], str]] = None, alarm: bool = False) -> str:
    """Writes the report of `run_dirs` (every run directory under runs/ when None) into
    `out_dir`; returns the path of index.html.  `banner` is the report's first line (the
    nightly's verdict, drawn red when `alarm`); `extra()` gives HTML placed after the summary, called once the figure
    folder is ready."""
    dirs = list(run_dirs) if run_dirs is not None else discover()
    if not dirs:
        raise InputError("no run directories to report on (run `sphval run CASE` or `sphval report-suite`)")
    runs = sorted((runmod.load(d) for d in dirs), key=_order)
    out = pathlib.Path(out_dir)
    figdir = out / "figures"
    if figdir.is_dir():
        shutil.rmtree(figdir)  # no stale figure from an earlier report survives
    figdir.mkdir(parents=True, exist_ok=True)

    headline = _headline(runs)
    summary = known.annotate(metrics.to_frame([m for r in headline for m in r.metric_rows]))
    summary[metrics.COLUMNS + ["known"]].to_csv(out / "metrics.csv", index=False)
    conv = convergence_table(runs)
    conv.to_csv(out / "convergence.csv", index=False)

    n_pass = int(summary["passed"].astype(bool).sum())
    parts = [f"<!DOCTYPE html><html lang='en'><head><meta charset='utf-8'><title>sph2d validation report</title>"
             f"<style>{CSS}</style></head><body>",
             f"<p class='{'fail' if alarm else 'pass'}'>{_e(banner)}</p>" if banner else "",
             "<h1>sph2d validation report</h1>",
             f"<p class='note'>Generated {datetime.datetime.now(datetime.timezone.utc):%Y-%m-%d %H:%M UTC} by sphval "
             f"{__version__}; solver {_e(_solver_version())}. Every case against its published curves; "
             "<a href='metrics.csv'>metrics.csv</a>, <a href='convergence.csv'>convergence.csv</a>.</p>",
             "<h2 id='summary'>Summary</h2>",
             f"<p><b>{n_pass} of {len(summary)} metrics pass</b>; {_known_summary(summary)} "
             + " ".join(f"<a href='#{_e(r.case)}'>{_e(r.case)}</a>" for r in _unique_cases(runs)) + "</p>",
             _status_list(headline),
             _metrics_table(summary, details=False)]
    if extra is not None:
        parts.append(extra())

    for case_name in [c for c in cases.NAMES if any(r.case == c for r in runs)]:
        mod = cases.get(case_name)
        crun = [r for r in runs if r.case == case_name]
        parts.append(f"<h2 id='{_e(case_name)}'>{_e(mod.TITLE)} <span class='note'>({_e(case_name)})</span></h2>")
        parts.append(f"<p>{_e(mod.SUMMARY)}</p>")
        bad = [r for r in crun if not r.ok]
        for r in bad:
            parts.append(f"<p class='fail'>Run {_e(r.variant)} {_e(r.resolution)} {_e(r.status)}: {_e(r.message)}</p>")
        try:
            figs = mod.figures_for(crun, str(figdir))
        except Exception as e:  # a broken figure must not lose the rest of the report
            figs = []
            parts.append(f"<p class='fail'>figures failed: {_e(type(e).__name__)}: {_e(e)}</p>")
        for path, caption in figs:
            parts.append(_figure(path, caption, out))
        for r in _headline(crun):
            if not r.ok:
                continue
            try:
                path = mod.snapshot_figure(r, str(figdir))
            except Exception as e:
                path = None
                parts.append(f"<p class='fail'>snapshot failed: {_e(type(e).__name__)}: {_e(e)}</p>")
            if path:
                target = figdir / _snapshot_name(r)
                os.replace(path, target)
                parts.append(_figure(str(target), f"Particles at {len(mod.SNAPSHOTS(r.params))} instants "
                                     f"({r.variant + ', ' if r.variant else ''}{r.resolution_text}), "
                                     "fluid coloured by pressure, walls grey.", out))
        parts.append("<h3>Metrics</h3>")
        parts.append(_metrics_table(known.annotate(metrics.to_frame([m for r in crun for m in r.metric_rows])),
                                    with_case=False))
        parts.append(_known_list(mod))
        if mod.REFERENCES:
            parts.append("<h3>References</h3><ul>" + "".join(
                f"<li>[{_e(ref.kind)}] <code>reference_data/{_e(ref.file)}</code>: {_e(ref.publication)}"
                f"{' — ' + _e(ref.note) if ref.note else ''}</li>" for ref in mod.REFERENCES) + "</ul>")
        parts.append("<h3>Provenance</h3>" + "".join(_provenance(r) for r in crun))

    parts.append("<h2 id='convergence'>Convergence</h2>")
    parts.append(_convergence_html(conv, runs))
    parts.append("</body></html>")
    index = out / "index.html"
    index.write_text("\n".join(parts), encoding="utf-8")
    return str(index)


def _known_summary(summary: pd.DataFrame) -> str:
    listed = summary["known"] != ""
    failing = ~summary["passed"].astype(bool)
    text = (f"{int((failing & listed).sum())} failing rows are known failures (each with its reason and "
            f"evidence in its case's section), {int((failing & ~listed).sum())} are not.")
    now = int((~failing & listed).sum())
    if now:
        text += f" {now} known failure{'s' if now > 1 else ''} now pass{'' if now > 1 else 'es'}: the list should lose it."
    return _e(text)


def _known_list(mod) -> str:
    rows = getattr(mod, "KNOWN_FAILURES", ())
    if not rows:
        return ""
    body = "".join(f"<tr><td>{_e(k.resolution)}</td><td>{_e(k.quantity)}</td><td>{_e(k.reference)}</td>"
                   f"<td>{_e(k.metric)}</td><td>{_e(k.reason)}</td><td class='note'>{_e(k.evidence)}</td></tr>"
                   for k in rows)
    return ("<h3>Known failures</h3><p class='note'>Rows that fail for the reason given, shown failing above; "
            "listed beside the case's tolerances (its KNOWN_FAILURES).</p><table><tr><th>resolution</th>"
            "<th>quantity</th><th>reference</th><th>metric</th><th>reason</th><th>evidence</th></tr>"
            f"{body}</table>")


def _unique_cases(runs):
    seen, out = set(), []
    for r in runs:
        if r.case not in seen:
            seen.add(r.case)
            out.append(r)
    return out


def _status_list(headline: List[runmod.Run]) -> str:
    rows = []
    for r in headline:
        df = r.metrics
        ok = r.ok and bool(df["passed"].all()) and not df.empty
        verdict = "pass" if ok else ("FAIL" if r.ok else r.status.upper())
        rows.append(f"<tr><td>{_e(r.case)}</td><td>{_e(r.variant)}</td><td>{_e(r.resolution)} ({_e(r.resolution_text)})</td>"
                    f"<td class='{'pass' if ok else 'fail'}'>{_e(verdict)}</td>"
                    f"<td class='num'>{int(df['passed'].sum())}/{len(df)}</td>"
                    f"<td class='num'>{_num(r.provenance.get('wall_time_s'), 3)} s</td><td>{_e(r.message)}</td></tr>")
    return ("<table><tr><th>case</th><th>variant</th><th>resolution</th><th>verdict</th><th>metrics passed</th>"
            "<th>solver wall time</th><th>solver message</th></tr>" + "".join(rows) + "</table>")


def _figure(path: str, caption: str, out: pathlib.Path) -> str:
    rel = os.path.relpath(path, out).replace(os.sep, "/")
    return f"<figure><img src='{_e(rel)}' alt='{_e(caption)}'><figcaption>{_e(caption)}</figcaption></figure>"


def _solver_version() -> str:
    try:
        return solver.version()
    except Exception:  # the report can be written on a machine without the solver
        return "unknown"
