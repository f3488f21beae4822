"""The validation suite: every case and variant at the default resolution, plus the convergence runs."""

from __future__ import annotations

from typing import Dict, Iterable, List, Optional, Tuple

from sphval import cases, executor as executors, run as runmod

CONVERGENCE_CASES = ("dam_break", "dam_break_wall")


def entries(only: Optional[Iterable[str]] = None) -> List[Tuple[str, str, dict]]:
    """(case, variant label, --set overrides) of the suite, in report order."""
    names = list(only) if only else list(cases.NAMES)
    for n in names:
        cases.get(n)  # refuses an unknown name before anything runs
    out = []
    for n in names:
        for label, sets in cases.get(n).VARIANTS.items():
            out.append((n, label, {k: str(v) for k, v in sets.items()}))
    return out


def resolutions(case: str, convergence: bool, resolution: str = "default") -> List[str]:
    """The suite's resolution; with it, for the convergence cases at the default resolution,
    the coarse runs (cheap: the convergence table then has two columns) and, with
    `convergence`, the fine ones (nightly)."""
    if case not in CONVERGENCE_CASES or resolution != "default":
        return [resolution]
    return ["coarse", "default"] + (["fine"] if convergence else [])


def run_suite(threads: Optional[int] = None, convergence: bool = False, only=None, progress: bool = True,
              force: bool = False, resolution: str = "default", executor: executors.ExecutorArg = None,
              workers: Optional[int] = None, sets: Optional[Dict[str, str]] = None,
              plugins: Optional[Dict[str, str]] = None) -> List[runmod.Run]:
    """Runs the suite's entries (every case and variant at `resolution`, with the convergence
    runs) on `executor` (a spec of executor.executor, default the local pool of `workers`
    processes, or an Executor of the caller's) at `threads` sph2d threads per run (default
    executor.DEFAULT_THREADS) and returns their Runs in report order.  Every entry is built
    (and so checked) before the first one is submitted.  `sets` and `plugins` (--set,
    --plugin) apply to every entry on top of its variant's overrides (a plugin under test, an
    injected change); the runs then keep the entry's variant label, so that they compare with
    the suite's.  `progress` is kept for callers: runs that go at once print no sph2d progress
    (each run's solver.log holds it)."""
    del progress
    threads = executors.threads_per_run(threads)
    executors.check(executor, workers, threads)
    extra, plugins = dict(sets or {}), dict(plugins or {})
    plan = [(c, lab, {**over, **extra}, res) for c, lab, over in entries(only)
            for res in resolutions(c, convergence, resolution)]
    for c, _, over, res in plan:
        runmod.prepare(c, res, over, plugins)
    jobs = [executors.Job(c, res, over, plugins, threads, str(runmod.default_dir(c, res, over, plugins)), force,
                          label=" ".join(filter(None, (c, lab, res)))) for c, lab, over, res in plan]
    with executors.using(executor, workers, threads) as (ex, description):
        print(f"== suite: {len(jobs)} runs on {description}, {threads} sph2d thread{'s' if threads > 1 else ''} "
              "each", flush=True)
        runs = executors.run_all(jobs, ex, title="suite")
    if extra or plugins:
        for r, (_, lab, _, _) in zip(runs, plan):
            r.variant = lab
            r.save()
    return runs
