"""`sphval verify-plugin`: does a plugin still reproduce the experiments?

Two parts.  The conformance checks of its kind, by `sph2d check-plugin` in a child process under
a time limit (a plugin that crashes, hangs or returns NaN is reported with what it did and
which check it was in; the harness goes on).  Then the validation cases with the plugin in
place of the default of its kind: plugin and default side by side against the experiments,
with each metric's change; a metric that passed with the default and fails with the plugin is
a failure of the verification.
"""

from __future__ import annotations

import csv
import io
import os
import pathlib
import signal
import subprocess
from dataclasses import dataclass, field
from typing import Dict, List, Optional, Sequence

import pandas as pd

from sphval import cases, known, metrics, run as runmod, solver, suite
from sphval.cases import common
from sphval.errors import InputError, SphvalError

# which suite cases a plugin of each kind takes part in: every case has a kernel, an EOS and a
# rheology; only the cylinder has solid-solid contact
CASES_OF_KIND = {"kernel": None, "eos": None, "rheology": None, "contact": ("cylinder_in_tank",)}
KEY = ["case", "variant", "resolution", "quantity", "reference", "metric"]


@dataclass
class Conformance:
    """What `sph2d check-plugin` did with the object."""

    path: str
    outcome: str            # passed, failed, refused, crashed, hung
    detail: str             # the loader's reason, the signal and check, ...
    rows: pd.DataFrame      # kind, id, check, value, tolerance, passed, detail
    exit_code: Optional[int] = None

    @property
    def ok(self) -> bool:
        return self.outcome == "passed"

    def plugins(self) -> Dict[str, str]:
        """{id: kind} of the plugins the checks ran on."""
        return dict(zip(self.rows["id"], self.rows["kind"])) if not self.rows.empty else {}


def _parse(stdout: str) -> pd.DataFrame:
    cols = ["kind", "id", "check", "value", "tolerance", "passed", "detail"]
    lines = [ln for ln in stdout.splitlines() if ln.strip()]
    if not lines or not lines[0].startswith("kind,"):
        return pd.DataFrame(columns=cols)
    rows = [r for r in csv.DictReader(io.StringIO("\n".join(lines))) if r.get("check")]
    df = pd.DataFrame(rows, columns=cols)
    df["passed"] = df["passed"].map({"1": "pass", "0": "FAIL"}).fillna("n/a")  # empty: not applicable
    return df


def _last_check(stderr: str) -> str:
    checks = [ln[len("check:"):].strip() for ln in stderr.splitlines() if ln.startswith("check:")]
    return checks[-1] if checks else "(loading)"


def case_parameters(kind: str) -> Dict[str, float]:
    """The standard parameters the cases give a plugin of `kind` (a case sets them, so a plugin
    may require them): the checks use the dam break on a wall's (an EOS: rho0 and c0) and the
    cylinder's (a contact law: restitution, friction; stiffness, damping, mu) at their defaults."""
    if kind == "eos":
        p, _ = cases.resolve(cases.get("dam_break_wall"), "default", {})
        return {"rho0": float(p["rho0"]), "c0": common.sound_speed(p, float(p["H"]))}
    if kind == "contact":
        cyl = cases.get("cylinder_in_tank")
        p, _ = cases.resolve(cyl, "default", {})
        return dict(cyl.contact_parameters(p))
    return {}


def _declared(path: str, plugin_id: Optional[str]) -> Dict[str, Dict[str, str]]:
    """{kind: parameter names} of the plugins in the object at `path`, as sph2d lists them."""
    try:
        found = solver.plugins(str(pathlib.Path(path).resolve().parent))
    except SphvalError:
        return {}
    own = [p for p in found if p.file and os.path.realpath(p.file) == os.path.realpath(path)
           and (plugin_id is None or p.id == plugin_id)]
    return {p.kind: p.params for p in own}


def conformance(path: str, sets: Optional[Dict[str, str]] = None, plugin_id: Optional[str] = None,
                timeout: float = 60.0) -> Conformance:
    """Runs the conformance checks of the object at `path` in a child process, with the
    standard parameters the cases would give it (case_parameters) that it declares, then `sets`."""
    if not os.path.isfile(path):
        raise InputError(f"{path}: no such plugin file")
    given: Dict[str, str] = {}
    for kind, names in _declared(path, plugin_id).items():
        given.update({k: repr(v) for k, v in case_parameters(kind).items() if k in names})
    sets = {**given, **(sets or {})}
    cmd = [solver.executable(), "check-plugin", os.path.abspath(path)]
    if plugin_id:
        cmd += ["--id", plugin_id]
    for k, v in (sets or {}).items():
        cmd += ["--set", f"{k}={v}"]
    try:
        p = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout, errors="replace",
                           start_new_session=True)
    except subprocess.TimeoutExpired as e:
        out = e.stdout.decode(errors="replace") if isinstance(e.stdout, bytes) else (e.stdout or "")
        err = e.stderr.decode(errors="replace") if isinstance(e.stderr, bytes) else (e.stderr or "")
        return Conformance(path, "hung", f"no answer within {timeout:g} s, in check {_last_check(err)}",
                           _parse(out))
    rows = _parse(p.stdout)
    if p.returncode < 0:
        name = signal.Signals(-p.returncode).name if -p.returncode in signal.valid_signals() else str(-p.returncode)
        return Conformance(path, "crashed", f"killed by {name} in check {_last_check(p.stderr)}", rows, p.returncode)
    message = " ".join(ln for ln in p.stderr.splitlines() if not ln.startswith("check:")).strip()
    if p.returncode == 0 and not rows.empty and (rows["passed"] != "FAIL").all():
        return Conformance(path, "passed", "", rows, 0)
    if p.returncode == 4 or (not rows.empty and (rows["passed"] == "FAIL").any()):
        bad = rows[rows["passed"] == "FAIL"]
        return Conformance(path, "failed", f"{len(bad)} check(s) failed: " + ", ".join(bad["check"]), rows,
                           p.returncode)
    return Conformance(path, "refused", message or f"sph2d check-plugin exited with {p.returncode}", rows,
                       p.returncode)


# ------------------------------------------------------------------ the cases, side by side

@dataclass
class CaseComparison:
    kind: str
    spec: str                        # what --plugin was given: FILE@ID
    default_runs: List[runmod.Run] = field(default_factory=list)
    plugin_runs: List[runmod.Run] = field(default_factory=list)

    def table(self) -> pd.DataFrame:
        """Every metric row with both values, the change and the verdict."""
        def rows(runs):
            frames = [r.metrics.assign(variant=r.variant or "-") for r in runs]
            return pd.concat(frames, ignore_index=True) if frames else pd.DataFrame(columns=KEY + ["value"])
        a, b = rows(self.default_runs), rows(self.plugin_runs)
        m = a.merge(b, on=KEY, how="outer", suffixes=("_default", "_plugin"))
        m["tolerance"] = m["tolerance_default"].fillna(m["tolerance_plugin"])
        m["delta"] = m["value_plugin"] - m["value_default"]
        pd_ = m["passed_default"].eq(True)  # NaN (no such row) counts as not passing
        pp = m["passed_plugin"].eq(True)
        m["verdict"] = ["newly failing" if d and not p else ("newly passing" if p and not d else
                                                              ("pass" if p else "fails with both"))
                        for d, p in zip(pd_, pp)]
        return m[KEY + ["tolerance", "value_default", "passed_default", "value_plugin", "passed_plugin", "delta",
                        "verdict"]]

    def newly_failing(self) -> pd.DataFrame:
        t = self.table()
        return t[t["verdict"] == "newly failing"]


def run_cases(kind: str, spec: str, only: Optional[Sequence[str]], resolution: str, threads: Optional[int],
              sets: Dict[str, str], progress: bool = False) -> CaseComparison:
    """The suite's cases of `kind` with the default plugin and with `spec` in its place."""
    names = list(only) if only else list(CASES_OF_KIND[kind] or cases.NAMES)
    plugin_sets = {f"{kind}.{k}": v for k, v in sets.items()}
    cmp = CaseComparison(kind, spec)
    cmp.default_runs = suite.run_suite(threads=threads, only=names, progress=progress, resolution=resolution)
    cmp.plugin_runs = suite.run_suite(threads=threads, only=names, progress=progress, resolution=resolution,
                                      sets=plugin_sets, plugins={kind: spec})
    return cmp


# ------------------------------------------------------------------ the report

def _table_html(df: pd.DataFrame, flag_col: str, bad: Sequence[str]) -> str:
    from sphval.report import _e, _num

    head = "".join(f"<th>{_e(c)}</th>" for c in df.columns)
    body = []
    for _, r in df.iterrows():
        cells = []
        for c in df.columns:
            v = r[c]
            if c == flag_col or c.startswith("passed"):
                text = {True: "pass", False: "FAIL"}.get(v, v) if not isinstance(v, str) else v
                cls = "fail" if str(text) in bad or text == "FAIL" else ("pass" if text == "pass" else "note")
                cells.append(f"<td class='{cls}'>{_e(text)}</td>")
            elif isinstance(v, float):
                cells.append(f"<td class='num'>{_num(v)}</td>")
            else:
                cells.append(f"<td>{_e(v)}</td>")
        body.append("<tr>" + "".join(cells) + "</tr>")
    return f"<table><tr>{head}</tr>{''.join(body)}</table>"


def _figures_side_by_side(cmp: CaseComparison, out: pathlib.Path) -> str:
    from sphval.report import _e, _figure

    parts = []
    for name in dict.fromkeys(r.case for r in cmp.default_runs):
        mod = cases.get(name)
        cols = []
        for label, runs in (("default", cmp.default_runs), ("plugin", cmp.plugin_runs)):
            d = out / "figures" / label
            d.mkdir(parents=True, exist_ok=True)
            try:
                cols.append(mod.figures_for([r for r in runs if r.case == name], str(d)))
            except Exception as e:  # a broken figure must not lose the rest of the report
                cols.append([])
                parts.append(f"<p class='fail'>{_e(name)} {label} figures failed: {_e(e)}</p>")
        parts.append(f"<h3>{_e(mod.TITLE)}</h3><table><tr><th>default {cmp.kind}</th><th>{_e(cmp.spec)}</th></tr>")
        for a, b in zip(*cols):
            parts.append(f"<tr><td>{_figure(a[0], a[1], out)}</td><td>{_figure(b[0], b[1], out)}</td></tr>")
        parts.append("</table>")
    return "".join(parts)


def write_report(conf: Conformance, cmp: Optional[CaseComparison], out_dir, verdict: str) -> str:
    from sphval.report import CSS, _e

    out = pathlib.Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    conf.rows.to_csv(out / "conformance.csv", index=False)
    parts = [f"<!DOCTYPE html><html lang='en'><head><meta charset='utf-8'><title>sph2d plugin verification</title>"
             f"<style>{CSS}</style></head><body>",
             f"<p class='{'pass' if verdict.startswith('verified') else 'fail'}'>{_e(verdict)}</p>",
             f"<h1>Plugin verification: <code>{_e(conf.path)}</code></h1>",
             f"<h2>Conformance: {_e(conf.outcome)}</h2>"]
    if conf.detail:
        parts.append(f"<p class='{'pass' if conf.ok else 'fail'}'>{_e(conf.detail)}</p>")
    if not conf.rows.empty:
        parts.append(_table_html(conf.rows, "passed", ("FAIL",)))
    if cmp is not None:
        t = cmp.table()
        t.to_csv(out / "cases.csv", index=False)
        n_new = int((t["verdict"] == "newly failing").sum())
        parts.append(f"<h2>Validation cases: {cmp.kind} {_e(cmp.spec)} against the default</h2>"
                     f"<p>{n_new} metric(s) fail with the plugin that pass with the default; delta = plugin - "
                     f"default. Known failures of the default are marked in the suite's report.</p>")
        parts.append(_table_html(known.annotate(t), "verdict", ("newly failing",)))
        parts.append(_figures_side_by_side(cmp, out))
    parts.append("</body></html>")
    index = out / "index.html"
    index.write_text("\n".join(parts), encoding="utf-8")
    return str(index)


def verify(path: str, only: Optional[Sequence[str]], resolution: str, out_dir, threads: Optional[int] = None,
           sets: Optional[Dict[str, str]] = None, plugin_id: Optional[str] = None, timeout: float = 60.0,
           with_cases: bool = True, progress: bool = False):
    """The whole verification; returns (exit code, verdict line, report path)."""
    sets = dict(sets or {})
    conf = conformance(path, sets, plugin_id, timeout)
    cmp = None
    if conf.outcome in ("passed", "failed") and with_cases:
        found = conf.plugins()
        if len(found) != 1:
            raise InputError(f"{path} holds {len(found)} plugins ({', '.join(found)}): choose one with --id")
        pid, kind = next(iter(found.items()))
        for name in only or ():
            if CASES_OF_KIND[kind] and name not in CASES_OF_KIND[kind]:
                raise InputError(f"--cases {name}: a {kind} plugin takes part in {', '.join(CASES_OF_KIND[kind])} only")
        cmp = run_cases(kind, f"{os.path.abspath(path)}@{pid}", only, resolution, threads, sets, progress)
    problems = []
    if not conf.ok:
        problems.append(f"conformance {conf.outcome}" + (f" ({conf.detail})" if conf.detail else ""))
    if cmp is not None:
        new = cmp.newly_failing()
        if not new.empty:
            problems.append(f"{len(new)} metric(s) fail that pass with the default: " + "; ".join(
                f"{r['case']} {r['quantity']} vs {r['reference']} {r['metric']}" for _, r in new.head(5).iterrows()))
    verdict = ("verified: " + ("every conformance check passes" + (", and no metric fails that passes with the "
                                                                    "default" if cmp is not None else ""))
               if not problems else "NOT verified: " + "; ".join(problems))
    index = write_report(conf, cmp, out_dir, verdict)
    return (0 if not problems else 1), verdict, index
