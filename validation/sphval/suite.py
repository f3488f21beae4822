"""The validation suite: every case and variant at the default resolution, plus the convergence runs."""

from __future__ import annotations

import time
from typing import Dict, Iterable, List, Optional, Tuple

from sphval import cases, run as runmod
from sphval.errors import InputError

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
              force: bool = False, resolution: str = "default", sets: Optional[Dict[str, str]] = None,
              plugins: Optional[Dict[str, str]] = None) -> List[runmod.Run]:
    """Every entry of the suite, in report order.  `sets` and `plugins` (--set, --plugin) apply
    to every entry on top of its variant's overrides (a plugin under test, an injected change);
    the runs then keep the entry's variant label, so that they compare with the suite's."""
    extra, plugins = dict(sets or {}), dict(plugins or {})
    plan = [(c, lab, {**over, **extra}, res) for c, lab, over in entries(only)
            for res in resolutions(c, convergence, resolution)]
    # every case is built (and so checked) before the first one runs
    for c, _, over, res in plan:
        runmod.prepare(c, res, over, plugins)
    runs = []
    for k, (c, lab, over, res) in enumerate(plan, 1):
        t0 = time.time()
        print(f"== suite {k}/{len(plan)}: {c} {lab} {res}", flush=True)
        try:
            r = runmod.execute(c, res, over, plugins, threads=threads, progress=progress, force=force)
        except InputError as e:  # cannot happen after prepare(); named for the report all the same
            raise InputError(f"suite entry {c} {lab} {res}: {e}") from None
        if extra or plugins:
            r.variant = lab
            r.save()
        passed = int(r.metrics["passed"].sum())
        print(f"   {r.status}{' (not run again)' if r.skipped else ''}, {passed}/{len(r.metrics)} metrics pass, "
              f"{time.time() - t0:.0f} s", flush=True)
        runs.append(r)
    return runs
