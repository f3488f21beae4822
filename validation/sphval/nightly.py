"""`sphval nightly`: the suite, its report, and a comparison with the stored baselines.

A baseline (validation/baselines/<resolution>/) is what main gave: every metric row
(metrics.csv) and every analysed time series, thinned to BASELINE_ROWS rows (series/).  A
night regresses when
  - a run that completed in the baseline does not complete;
  - a metric row moved by more than BAND times its own tolerance without getting closer to
    zero (every metric is an error or a signed difference: closer to zero is better), or
    failed where the baseline passed, or became NaN, or is missing;
  - a series left its band: the RMS of its difference from the baseline's, on the baseline's
    samples, over the baseline's range, above SERIES_BAND.
A move beyond the band towards zero is reported as an improvement (update the baseline).
Each night appends its metric rows, with wall times and the git revision, to a history file;
the report draws every metric's value over its tolerance night after night.
"""

from __future__ import annotations

import datetime
import json
import math
import pathlib
import shutil
import subprocess
import time
from dataclasses import dataclass, field
from typing import Dict, List, Optional, Sequence, Tuple

import numpy as np
import pandas as pd

from sphval import known, metrics, run as runmod
from sphval.solver import REPO

BASELINES = REPO / "validation" / "baselines"
# A metric may move by a quarter of its tolerance before the night says so: the tolerance is
# the agreement published codes reach (docs/validation.md), so a quarter of it is a change a
# user of the report would want to know of, and well above what rounding does (the runs are
# bitwise reproducible on one build, and the two pair-loop builds agree to rounding).
BAND = 0.25
# A series may move by 5% of its range (RMS): a quarter of 0.2, the typical RMS tolerance of
# the curve metrics (0.15-0.30 of the reference's range).
SERIES_BAND = 0.05
BASELINE_ROWS = 200
KEY = ["case", "variant", "resolution", "quantity", "reference", "metric"]


def _revision() -> str:
    try:
        r = subprocess.run(["git", "-C", str(REPO), "rev-parse", "--short=12", "HEAD"], capture_output=True,
                           text=True, timeout=10)
        return r.stdout.strip() or "unknown"
    except (OSError, subprocess.SubprocessError):
        return "unknown"


def _label(r: runmod.Run) -> str:
    return r.variant or "-"


def _run_key(r: runmod.Run) -> str:
    """A run of the suite: case, resolution and variant (the convergence cases run twice)."""
    return f"{r.case}/{r.resolution}/{_label(r)}"


def _rows(runs: Sequence[runmod.Run]) -> pd.DataFrame:
    frames = []
    for r in runs:
        df = r.metrics.copy()
        df.insert(1, "variant", _label(r))
        frames.append(df)
    return pd.concat(frames, ignore_index=True) if frames else pd.DataFrame(columns=KEY)


def _numeric(df: pd.DataFrame) -> List[str]:
    """The series' value columns: numeric, after the first (its abscissa)."""
    return [c for c in df.columns[1:] if pd.api.types.is_numeric_dtype(df[c])]


# ------------------------------------------------------------------ baselines

def write_baseline(runs: Sequence[runmod.Run], directory) -> pathlib.Path:
    """Stores the runs' metrics, statuses and thinned series as the baseline in `directory`."""
    d = pathlib.Path(directory)
    if d.is_dir():
        shutil.rmtree(d)
    (d / "series").mkdir(parents=True)
    _rows(runs).to_csv(d / "metrics.csv", index=False)
    statuses = {_run_key(r): r.status for r in runs}
    for r in runs:
        for name, file in sorted(r.series_files.items()):
            s = r.series(name)
            if s is None or s.empty or not _numeric(s):
                continue
            step = max(1, math.ceil(len(s) / BASELINE_ROWS))
            out = d / "series" / _run_key(r)
            out.mkdir(parents=True, exist_ok=True)
            s.iloc[::step][[s.columns[0]] + _numeric(s)].to_csv(out / file, index=False, float_format="%.9g")
    info = dict(git_revision=_revision(), written_utc=f"{datetime.datetime.now(datetime.timezone.utc):%Y-%m-%dT%H:%MZ}",
                runs=statuses, band=BAND, series_band=SERIES_BAND)
    (d / "baseline.json").write_text(json.dumps(info, indent=1, sort_keys=True))
    return d


@dataclass
class Comparison:
    """What a night found against its baseline."""

    baseline: Dict[str, object]
    metrics: pd.DataFrame  # KEY + baseline, value, tolerance, band, verdict
    series: pd.DataFrame   # case, resolution, variant, file, column, nrmse, band, verdict
    runs: List[Tuple[str, str, str]] = field(default_factory=list)  # (run, baseline status, status) changed

    def regressions(self) -> List[str]:
        out = [f"{run}: {now} (baseline: {then})" for run, then, now in self.runs]
        for _, m in self.metrics[self.metrics["verdict"].str.startswith("regressed")].iterrows():
            out.append(f"{m['case']} {m['variant']} {m['resolution']} {m['quantity']} vs {m['reference']}, {m['metric']}: "
                       f"{_fmt(m['baseline'])} -> {_fmt(m['value'])} ({m['verdict']}, band {_fmt(m['band'])})")
        for _, s in self.series[self.series["verdict"] == "regressed"].iterrows():
            out.append(f"{s['case']} {s['variant']} {s['resolution']} series {s['file']}:{s['column']} moved by "
                       f"{_fmt(s['nrmse'])} of its range (band {SERIES_BAND:g})")
        return out

    def improvements(self) -> List[str]:
        imp = self.metrics[self.metrics["verdict"] == "improved"]
        return [f"{m['case']} {m['variant']} {m['resolution']} {m['quantity']} vs {m['reference']}, {m['metric']}: "
                f"{_fmt(m['baseline'])} -> {_fmt(m['value'])}" for _, m in imp.iterrows()]


def _fmt(v) -> str:
    try:
        f = float(v)
    except (TypeError, ValueError):
        return str(v)
    return f"{f:.4g}" if math.isfinite(f) else str(f)


def _verdict(base: float, value: float, tol: float, base_passed: bool, passed: bool) -> str:
    if not math.isfinite(value):
        return "unchanged" if not math.isfinite(base) else "regressed: NaN"
    if base_passed and not passed:
        return "regressed: fails"
    if not math.isfinite(base):
        return "new"
    band = BAND * tol
    if abs(value - base) <= band:
        return "unchanged"
    return "improved" if abs(value) < abs(base) else "regressed"


def compare(runs: Sequence[runmod.Run], directory) -> Comparison:
    """The runs against the baseline in `directory` (missing: InputError from the caller)."""
    d = pathlib.Path(directory)
    info = json.loads((d / "baseline.json").read_text())
    base = pd.read_csv(d / "metrics.csv", keep_default_na=False, na_values=[""])
    base["variant"] = base["variant"].astype(str)
    now = _rows(runs)
    done = {_run_key(r) for r in runs}
    base = base[[f"{c}/{res}/{v}" in done for c, res, v in zip(base["case"], base["resolution"], base["variant"])]]
    merged = base.merge(now, on=KEY, how="outer", suffixes=("_base", ""), indicator=True)
    tolerance = merged["tolerance"].fillna(merged["tolerance_base"])  # tonight's, or the baseline's
    verdicts = []
    for (_, m), tol in zip(merged.iterrows(), tolerance):
        if m["_merge"] == "left_only":
            verdicts.append("regressed: missing")
        elif m["_merge"] == "right_only":
            verdicts.append("new")
        else:
            verdicts.append(_verdict(float(m["value_base"]), float(m["value"]), float(tol),
                                     bool(m["passed_base"]), bool(m["passed"])))
    out = merged[KEY].copy()
    out["baseline"] = merged["value_base"]
    out["value"] = merged["value"]
    out["tolerance"] = tolerance
    out["band"] = BAND * tolerance
    out["verdict"] = verdicts
    changed = [(_run_key(r), info["runs"][_run_key(r)], r.status) for r in runs
               if info["runs"].get(_run_key(r)) == "completed" and r.status != "completed"]
    return Comparison(info, out, _compare_series(runs, d / "series"), changed)


def _at(x: np.ndarray, xn: np.ndarray, yn: np.ndarray) -> np.ndarray:
    """yn(xn) at x: the samples themselves where x holds sample times of xn (the baseline's
    thinned rows of the same times: NaN stays NaN), else linear between finite samples."""
    j = np.clip(np.searchsorted(xn, x), 1, len(xn) - 1)
    j = np.where(np.abs(xn[j - 1] - x) < np.abs(xn[j] - x), j - 1, j)  # the nearest sample
    if np.allclose(xn[j], x, rtol=1e-8, atol=1e-12):
        return yn[j]
    m = np.isfinite(yn)
    return np.interp(x, xn[m], yn[m]) if m.sum() > 1 else np.full_like(x, np.nan)


def _series_nrmse(base: pd.DataFrame, now: pd.DataFrame, column: str) -> float:
    x0, xb = now.columns[0], base.columns[0]
    b = base[column].to_numpy(float)
    if column not in now.columns:
        return math.inf
    yn = now[column].to_numpy(float)
    xn = now[x0].to_numpy(float) if pd.api.types.is_numeric_dtype(now[x0]) else None
    if xn is not None and len(xn) > 1 and np.all(np.diff(xn) > 0):
        # on the baseline's samples within tonight's span (the sample times follow the time
        # step, so the last ones differ by a step); a series that ends early leaves its band
        x = base[xb].to_numpy(float)
        span = 1e-8 * max(abs(xn[0]), abs(xn[-1]), 1e-300)  # the baseline's rounding
        inside = (x >= xn[0] - span) & (x <= xn[-1] + span)
        if inside.sum() < 0.95 * len(x):
            return math.inf
        b = np.where(inside, b, np.nan)
        y = np.where(inside, _at(x, xn, yn), np.nan)
    else:  # not a function of its first column (a list of events): the rows the baseline kept
        y = yn[::max(1, math.ceil(len(yn) / BASELINE_ROWS))]
        if len(y) != len(b):
            return math.inf
    if not np.array_equal(np.isfinite(b), np.isfinite(y)):  # a value appeared or vanished
        return math.inf
    ok = np.isfinite(b)
    if not ok.any():
        return 0.0
    scale = float(np.ptp(b[ok])) or float(np.max(np.abs(b[ok]))) or 1.0
    return float(np.sqrt(np.mean((y[ok] - b[ok]) ** 2)) / scale)


def _compare_series(runs: Sequence[runmod.Run], root: pathlib.Path) -> pd.DataFrame:
    rows = []
    for r in runs:
        d = root / _run_key(r)
        if not d.is_dir() or not r.ok:
            continue
        files = {f: n for n, f in r.series_files.items()}
        for f in sorted(d.glob("*.csv")):
            base = pd.read_csv(f)
            now = r.series(files[f.name]) if f.name in files else None
            for c in _numeric(base):
                e = math.inf if now is None else _series_nrmse(base, now, c)
                rows.append(dict(case=r.case, resolution=r.resolution, variant=_label(r), file=f.name, column=c, nrmse=e, band=SERIES_BAND,
                                 verdict="regressed" if not e <= SERIES_BAND else "unchanged"))
    return pd.DataFrame(rows, columns=["case", "resolution", "variant", "file", "column", "nrmse", "band", "verdict"])


# ------------------------------------------------------------------ history and trend

def append_history(runs: Sequence[runmod.Run], path, revision: str, wall_s: float) -> pd.DataFrame:
    """Appends one row per metric of tonight's runs to the history CSV; returns the whole history."""
    p = pathlib.Path(path)
    df = known.annotate(_rows(runs))
    walls = {(r.case, r.resolution, _label(r)): r.provenance.get("wall_time_s") for r in runs}
    df["run_wall_s"] = [walls.get(k) for k in zip(df["case"], df["resolution"], df["variant"])]
    df.insert(0, "git_revision", revision)
    df.insert(0, "night_utc", f"{datetime.datetime.now(datetime.timezone.utc):%Y-%m-%dT%H:%M:%SZ}")
    df["nightly_wall_s"] = wall_s
    cols = ["night_utc", "git_revision"] + KEY + ["value", "tolerance", "passed", "known", "run_wall_s",
                                                  "nightly_wall_s"]
    df = df[cols]
    p.parent.mkdir(parents=True, exist_ok=True)
    df.to_csv(p, mode="a", header=not p.is_file(), index=False)
    return pd.read_csv(p, keep_default_na=False, na_values=[""])


def trend_figures(history: pd.DataFrame, outdir) -> List[Tuple[str, str]]:
    """One figure per case: |value| / tolerance of each metric row, night after night."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    out = []
    nights = list(dict.fromkeys(history["night_utc"]))
    for case, h in history.groupby("case", sort=False):
        fig, ax = plt.subplots(figsize=(8, 3.6))
        for key, g in h.groupby(["resolution", "variant", "quantity", "reference", "metric"], sort=False):
            x = [nights.index(n) for n in g["night_utc"]]
            y = np.abs(g["value"].to_numpy(float)) / g["tolerance"].to_numpy(float)
            ax.plot(x, y, marker="o", ms=3, lw=1, ls="-" if key[0] == "default" else ":")
        ax.axhline(1.0, color="k", lw=1, ls="--")
        ax.set_xticks(range(len(nights)))
        revs = dict(zip(history["night_utc"], history["git_revision"]))
        ax.set_xticklabels([f"{n[:10]}\n{revs[n][:7]}" for n in nights], fontsize=7)
        ax.set_ylabel("|metric| / tolerance")
        ax.set_title(f"{case}: every metric row, night after night (above 1: fails)", fontsize=9)
        fig.tight_layout()
        path = pathlib.Path(outdir) / f"trend_{case}.png"
        fig.savefig(path, dpi=90)
        plt.close(fig)
        out.append((str(path), f"{case}: each metric row's |value| over its tolerance per night (git revision "
                               "under the date), dotted at another resolution than the default (the convergence "
                               "runs); the dashed line is the tolerance."))
    return out


def summary_html(cmp: Optional[Comparison], regressions: List[str], passing_known: pd.DataFrame) -> str:
    """The nightly section of the report: what regressed, what improved, the known failures that pass."""
    from sphval.report import _e

    parts = ["<h2 id='nightly'>Nightly comparison</h2>"]
    if cmp is None:
        parts.append("<p>No baseline to compare with (write one with <code>sphval nightly --update-baseline</code>).</p>")
        return "".join(parts)
    parts.append(f"<p class='note'>Baseline of git {_e(cmp.baseline.get('git_revision'))}, written "
                 f"{_e(cmp.baseline.get('written_utc'))}; a metric regresses when it moves by more than {BAND:g} "
                 f"of its tolerance away from zero or starts to fail, a series when it moves by more than "
                 f"{SERIES_BAND:g} of its range (RMS).</p>")
    for title, items in (("Regressions", regressions), ("Improvements (update the baseline)", cmp.improvements())):
        parts.append(f"<h3>{title}: {len(items)}</h3>")
        if items:
            parts.append("<ul>" + "".join(f"<li>{_e(i)}</li>" for i in items) + "</ul>")
    if not passing_known.empty:
        parts.append("<h3>Known failures that pass now</h3><ul>" + "".join(
            f"<li>{_e(r['case'])} {_e(r['quantity'])} vs {_e(r['reference'])}, {_e(r['metric'])}</li>"
            for _, r in passing_known.iterrows()) + "</ul>")
    return "".join(parts)


def headline(regressions: List[str], cmp: Optional[Comparison], slowest: str, wall_s: float) -> str:
    """The report's first line."""
    if cmp is None:
        what = "no baseline to compare with"
    elif regressions:
        what = f"{len(regressions)} regression{'s' if len(regressions) > 1 else ''}: " + "; ".join(regressions[:5]) \
            + (" ..." if len(regressions) > 5 else "")
    else:
        what = f"no regression against the baseline of git {cmp.baseline.get('git_revision')}"
    return f"Nightly {datetime.date.today():%Y-%m-%d}: {what}. {wall_s:.0f} s in all; slowest run {slowest}."


def run(runs_fn, resolution: str, baseline_dir=None, history=None, out_dir=None, update_baseline: bool = False) -> int:
    """The nightly: runs_fn() gives the suite's runs; then the comparison, history, report."""
    from sphval import report

    t0 = time.time()
    runs = runs_fn()
    wall = time.time() - t0
    bdir = pathlib.Path(baseline_dir) if baseline_dir else BASELINES / resolution
    hist_path = pathlib.Path(history) if history else runmod.runs_root() / "nightly" / "history.csv"
    out = pathlib.Path(out_dir) if out_dir else REPO / "reports" / "nightly"
    slow = max(runs, key=lambda r: r.provenance.get("wall_time_s") or 0.0)
    slowest = f"{slow.case} {slow.variant} ({_fmt(slow.provenance.get('wall_time_s'))} s of solver)".replace("  ", " ")
    if update_baseline:
        write_baseline(runs, bdir)
        print(f"baseline written: {bdir}")
    cmp = compare(runs, bdir) if (bdir / "baseline.json").is_file() else None
    regressions = cmp.regressions() if cmp else []
    hist = append_history(runs, hist_path, _revision(), wall)
    line = headline(regressions, cmp, slowest, time.time() - t0)
    figdir = out / "figures"
    index = report.write([r.dir for r in runs], out, banner=line, alarm=bool(regressions),
                         extra=lambda: summary_html(cmp, regressions, known.passing_known(_rows(runs)))
                         + "<h2 id='trend'>Trend</h2>" + "".join(
                             report._figure(p, c, out) for p, c in trend_figures(hist, figdir)))
    if cmp is not None:
        cmp.metrics.to_csv(out / "nightly_metrics.csv", index=False)
        cmp.series.to_csv(out / "nightly_series.csv", index=False)
    print(line)
    for item in regressions:
        print(f"  regressed: {item}")
    print(f"report: {index}; history: {hist_path}")
    return 1 if regressions else 0
