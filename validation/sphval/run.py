"""Running a case into a directory (build, sph2d, analysis, metrics), skipped when its inputs are unchanged.

A run directory holds: case.h5, out.h5 (+ out.xdmf), solver.log, inputs.json (what the
solver's result depends on, hashed), one CSV per analysed series, metrics.csv and run.json
(parameters, status, provenance, metric details: everything the report needs).
"""

from __future__ import annotations

import hashlib
import json
import math
import os
import pathlib
import subprocess
import traceback
from dataclasses import dataclass, field
from typing import Dict, List, Mapping, Optional, Sequence

import numpy as np
import pandas as pd

from sphval import analysis, cases, casefile, metrics, solver
from sphval.errors import InputError, SphvalError
from sphval.solver import REPO

FINAL = ("completed", "unstable", "failed")  # a status worth keeping: the same inputs give it again
EXIT_STATUS = {0: "completed", 1: "failed", 2: "failed", 3: "unstable", 130: "interrupted", 143: "interrupted"}


def runs_root() -> pathlib.Path:
    """Where run directories go by default: $SPHVAL_RUNS or <repo>/runs."""
    env = os.environ.get("SPHVAL_RUNS")
    return pathlib.Path(env) if env else REPO / "runs"


def _jsonable(v):
    if isinstance(v, (np.integer,)):
        return int(v)
    if isinstance(v, (np.floating,)):
        return float(v)
    if isinstance(v, (bytes,)):
        return v.decode()
    if isinstance(v, dict):
        return {k: _jsonable(x) for k, x in v.items()}
    if isinstance(v, (list, tuple)):
        return [_jsonable(x) for x in v]
    if isinstance(v, float) and not math.isfinite(v):
        return None
    return v


@dataclass
class Run:
    """A run directory's content."""

    dir: pathlib.Path
    case: str
    resolution: str
    variant: str
    sets: Dict[str, str]
    plugins: Dict[str, str]
    params: Dict[str, object]
    plugin_params: Dict[str, Dict[str, object]]
    status: str = "not run"
    message: str = ""
    exit_code: Optional[int] = None
    skipped: bool = False
    provenance: Dict[str, object] = field(default_factory=dict)
    metric_rows: List[Dict[str, object]] = field(default_factory=list)
    series_files: Dict[str, str] = field(default_factory=dict)

    @property
    def module(self):
        return cases.get(self.case)

    @property
    def out_h5(self) -> str:
        return str(self.dir / "out.h5")

    @property
    def resolution_text(self) -> str:
        m = self.module
        return f"{m.RESOLUTION_PARAM.replace('_over_', '/')} = {self.params.get(m.RESOLUTION_PARAM)}"

    @property
    def ok(self) -> bool:
        return self.status == "completed"

    def series(self, name: str) -> Optional[pd.DataFrame]:
        f = self.series_files.get(name)
        if f is None or not (self.dir / f).is_file():
            return None
        return pd.read_csv(self.dir / f)

    @property
    def metrics(self) -> pd.DataFrame:
        return metrics.to_frame(self.metric_rows)

    def save(self) -> None:
        data = dict(case=self.case, resolution=self.resolution, variant=self.variant, sets=self.sets,
                    plugins=self.plugins, params=self.params, plugin_params=self.plugin_params,
                    status=self.status, message=self.message, exit_code=self.exit_code, skipped=self.skipped,
                    provenance=self.provenance, metrics=self.metric_rows, series=self.series_files)
        tmp = self.dir / "run.json.tmp"
        tmp.write_text(json.dumps(_jsonable(data), indent=1, sort_keys=True))
        tmp.replace(self.dir / "run.json")


def load(run_dir) -> Run:
    """The Run of a directory `execute` wrote (InputError when it is not one)."""
    d = pathlib.Path(run_dir)
    path = d / "run.json"
    if not path.is_file():
        raise InputError(f"{d} is not a run directory (no run.json): make one with `sphval run`")
    data = json.loads(path.read_text())
    rows = [{k: (float("nan") if v is None and k in ("value", "tolerance", "sim", "ref") else v)
             for k, v in r.items()} for r in data.get("metrics", [])]
    return Run(dir=d, case=data["case"], resolution=data["resolution"], variant=data.get("variant", ""),
               sets=data.get("sets", {}), plugins=data.get("plugins", {}), params=data.get("params", {}),
               plugin_params=data.get("plugin_params", {}), status=data.get("status", "not run"),
               message=data.get("message", ""), exit_code=data.get("exit_code"), skipped=data.get("skipped", False),
               provenance=data.get("provenance", {}), metric_rows=rows, series_files=data.get("series", {}))


def parse_plugins(items: Optional[Sequence[str]]) -> Dict[str, str]:
    """--plugin KIND=ID_OR_PATH options as {kind: id or path}."""
    out: Dict[str, str] = {}
    for item in items or ():
        kind, sep, value = item.partition("=")
        if not sep or not kind or not value:
            raise InputError(f"--plugin {item!r}: expected KIND=ID_OR_PATH")
        if kind not in solver.PLUGIN_KINDS:
            raise InputError(f"--plugin {item}: unknown plugin kind {kind!r}; known: {', '.join(solver.PLUGIN_KINDS)}")
        out[kind] = value
    return out


def plugin_specs(params: Mapping[str, object], plugins: Mapping[str, str]) -> Dict[str, solver.PluginSpec]:
    """The plugins a case will use, as sph2d lists them: the --plugin overrides, else the
    case's kernel parameter and the stock EOS and rheology."""
    specs = {kind: solver.find_plugin(kind, v) for kind, v in plugins.items()}
    defaults = {"kernel": str(params.get("kernel", "wendland")), "eos": "tait", "rheology": "artificial"}
    for kind, pid in defaults.items():
        if kind not in specs:
            try:
                specs[kind] = solver.find_plugin(kind, pid)
            except InputError as e:
                raise InputError(f"parameter {kind}: {e}" if kind == "kernel" else str(e)) from None
    return specs


def prepare(case_name: str, resolution: str = "default", sets: Optional[Mapping[str, str]] = None,
            plugins: Optional[Mapping[str, str]] = None):
    """(case module, params, plugin_params, plugin specs, casefile.Case) for a case, all
    checked (InputError otherwise).  Needs sph2d for the plugin list."""
    case = cases.get(case_name)
    sets = dict(sets or {})
    plugins = dict(plugins or {})
    params, raw_plugin_params = cases.resolve(case, resolution, sets)
    specs = plugin_specs(params, plugins)
    plugin_params = cases.plugin_values(raw_plugin_params, specs)
    built = case.build(params, plugins={k: specs[k] for k in plugins}, plugin_params=plugin_params)
    return case, params, plugin_params, specs, built


def default_dir(case_name: str, resolution: str, sets: Mapping[str, str], plugins: Mapping[str, str]) -> pathlib.Path:
    """runs/<case>/<resolution>, with the variant's label (or a hash of the overrides) appended."""
    case = cases.get(case_name)
    name = resolution
    if sets or plugins:
        label = cases.variant_label(case, sets) if not plugins else ""
        if not label:
            blob = json.dumps([sorted(sets.items()), sorted(plugins.items())])
            label = "custom-" + hashlib.sha256(blob.encode()).hexdigest()[:8]
        if label != cases.variant_label(case, {}):
            name += "-" + label.replace("=", "_").replace("/", "_")
    return runs_root() / case_name / name


def _git_revision() -> str:
    try:
        r = subprocess.run(["git", "-C", str(REPO), "describe", "--always", "--dirty", "--abbrev=12"],
                           capture_output=True, text=True, timeout=10)
        return r.stdout.strip() or "unknown"
    except (OSError, subprocess.SubprocessError):
        return "unknown"


def _inputs(case_path: pathlib.Path, specs: Mapping[str, solver.PluginSpec]) -> Dict[str, object]:
    plugin_sums = {}
    for kind, s in sorted(specs.items()):
        plugin_sums[kind] = dict(id=s.id, version=s.version,
                                 sha256=solver.sha256_file(s.file) if s.file and os.path.isfile(s.file) else "")
    return dict(case_sha256=solver.sha256_file(str(case_path)), sph2d_version=solver.version(),
                solver=solver.solver_files(), plugins=plugin_sums)


def _digest(inputs: Mapping[str, object]) -> str:
    return hashlib.sha256(json.dumps(inputs, sort_keys=True).encode()).hexdigest()


def execute(case_name: str, resolution: str = "default", sets: Optional[Mapping[str, str]] = None,
            plugins: Optional[Mapping[str, str]] = None, threads: Optional[int] = None,
            out_dir=None, progress: bool = True, force: bool = False) -> Run:
    """Builds the case, runs sph2d unless the same inputs already ran in `out_dir`, analyses
    and writes the metrics.  Bad input raises InputError before anything runs; a failing
    solver or analysis gives a Run whose status says so (never an exception)."""
    sets = dict(sets or {})
    plugins = dict(plugins or {})
    case, params, plugin_params, specs, built = prepare(case_name, resolution, sets, plugins)
    d = pathlib.Path(out_dir) if out_dir else default_dir(case_name, resolution, sets, plugins)
    d.mkdir(parents=True, exist_ok=True)
    variant = cases.variant_label(case, sets) if not plugins else ""
    if not variant and (sets or plugins):
        variant = "custom"
    run = Run(dir=d, case=case_name, resolution=resolution, variant=variant, sets=sets, plugins=plugins,
              params=dict(params), plugin_params=plugin_params)

    tmp = d / "case.h5.new"
    casefile.write(built, str(tmp))
    tmp.replace(d / "case.h5")
    inputs = _inputs(d / "case.h5", specs)
    digest = _digest(inputs)
    previous = None
    if (d / "inputs.json").is_file() and (d / "run.json").is_file() and (d / "out.h5").is_file():
        try:
            old = json.loads((d / "inputs.json").read_text())
            prev = load(d)
            if old.get("digest") == digest and prev.status in FINAL:
                previous = prev
        except (ValueError, KeyError, SphvalError):
            previous = None

    label = f"[{case_name} {variant + ' ' if variant else ''}{resolution}] "
    if previous is not None and not force:
        run.skipped = True
        run.exit_code = previous.exit_code
        run.status, run.message = previous.status, previous.message
        if progress:
            print(f"{label}inputs unchanged since the last run in {d}: sph2d not run again", flush=True)
    else:
        for stale in ("inputs.json", "out.h5", "out.xdmf", "out.restart.h5"):  # nothing of an older run may pass for this one
            (d / stale).unlink(missing_ok=True)
        if progress:
            print(f"{label}running sph2d on {built.n} particles -> {d}", flush=True)
        code, tail = solver.run(str(d / "case.h5"), str(d / "out.h5"), threads=threads, progress=progress,
                                label=label, log_path=str(d / "solver.log"))
        run.exit_code = code
        run.status = EXIT_STATUS.get(code, "failed")
        run.message = _message(d / "out.h5", tail) if code != 0 else ""
        if code == 2 and not (d / "out.h5").is_file():
            run.message = "sph2d refused the case: " + run.message
        if run.status in FINAL:
            (d / "inputs.json").write_text(json.dumps(dict(digest=digest, **inputs), indent=1, sort_keys=True))

    run.provenance = _provenance(run, built, specs)
    _analyse(run, case, params)
    run.save()
    return run


def _message(out_h5: pathlib.Path, tail: str) -> str:
    """The solver's own message: /message of the output, else its last stderr line."""
    try:
        info = analysis.status(str(out_h5))
        if info.get("message"):
            return str(info["message"])
    except (OSError, KeyError):
        pass
    lines = [ln for ln in tail.splitlines() if ln.strip()]
    return lines[-1] if lines else "sph2d failed without a message"


def _provenance(run: Run, built: casefile.Case, specs: Mapping[str, solver.PluginSpec]) -> Dict[str, object]:
    prov: Dict[str, object] = dict(harness_revision=_git_revision(), particles=int(built.n),
                                   fluid_particles=int(np.sum(np.asarray(built.kind) == casefile.FLUID)),
                                   plugins={k: dict(id=s.id, version=s.version, file=s.file)
                                            for k, s in specs.items()})
    out = run.dir / "out.h5"
    if out.is_file():
        try:
            info = analysis.status(str(out))
            for k in ("sph2d_version", "git_revision", "abi_version", "threads", "pair_loop", "wall_time_s",
                      "steps", "started_utc", "frames"):
                if k in info:
                    prov[k] = info[k]
            if info.get("plugins"):
                prov["plugins"] = {k: dict(id=v.get("id"), version=v.get("version"), file=v.get("file", ""))
                                   for k, v in info["plugins"].items()}
        except (OSError, KeyError):
            pass
    return prov


def _analyse(run: Run, case, params) -> None:
    if not run.ok:
        run.metric_rows = metrics.failed_rows(run.case, run.resolution, f"{run.status}: {run.message}")
        metrics.write_csv(run.metric_rows, str(run.dir / "metrics.csv"))
        return
    try:
        series = case.analyse(run.out_h5, params)
        run.series_files = {}
        for name, df in series.items():
            fname = f"{name}.csv"
            df.to_csv(run.dir / fname, index=False)
            run.series_files[name] = fname
        run.metric_rows = case.metrics(series, params, run.resolution)
    except Exception as e:  # the harness reports a broken analysis, it does not die of it
        run.status = "analysis failed"
        run.message = f"{type(e).__name__}: {e}"
        (run.dir / "analysis_error.txt").write_text(traceback.format_exc())
        run.metric_rows = metrics.failed_rows(run.case, run.resolution, run.message)
    metrics.write_csv(run.metric_rows, str(run.dir / "metrics.csv"))

