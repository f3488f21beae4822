"""The `sphval` command line: list, build, run, report, report-suite, nightly, verify-plugin, mutate."""

from __future__ import annotations

import argparse
import sys
import time
from typing import List, Optional

from sphval import __version__, cases, casefile, executor as executors
from sphval.errors import InputError, SphvalError
from sphval.params import describe, parse_sets
from sphval.solver import REPO


class _Parser(argparse.ArgumentParser):
    """argparse, but a usage error is exit 2 with our one-line style (argparse's own code)."""

    def error(self, message):  # noqa: D401
        self.print_usage(sys.stderr)
        raise InputError(message)


def _case_options(p: argparse.ArgumentParser, resolution_default: Optional[str] = "default") -> None:
    """The case, -r, --set and --plugin.  resolution_default None: -r left None unless given
    (the command tells 'not given' from 'default')."""
    p.add_argument("case", help="case name (see `sphval list`)")
    p.add_argument("-r", "--resolution", default=resolution_default, choices=cases.RESOLUTION_NAMES,
                   help=f"resolution (default: {resolution_default or 'default'})")
    p.add_argument("-s", "--set", action="append", default=[], metavar="KEY=VALUE",
                   help="override a case parameter (or a plugin parameter as KIND.NAME=VALUE); repeatable")
    p.add_argument("-p", "--plugin", action="append", default=[], metavar="KIND=ID_OR_PATH",
                   help="use another plugin of KIND (kernel, eos, rheology, contact): an id, or a .so file")


def _executor_options(p: argparse.ArgumentParser) -> None:
    """--executor and --workers: where the runs of a suite or a sweep go."""
    p.add_argument("--executor", metavar="SPEC", default=None,
                   help="where the runs go: local (a pool of processes, the default) or dask://HOST:PORT (a Dask "
                   "scheduler whose workers share this install and file system)")
    p.add_argument("--workers", type=int, metavar="N",
                   help="runs at once in the local pool (default: the cores over the threads per run)")


def _parser() -> argparse.ArgumentParser:
    p = _Parser(prog="sphval", description="Validation harness of sph2d: cases against published experiments.")
    p.add_argument("--version", action="version", version=f"sphval {__version__}")
    sub = p.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)

    sub.add_parser("list", help="the cases, their parameters, resolutions and references")

    b = sub.add_parser("build", help="write a case file")
    _case_options(b)
    b.add_argument("-o", "--output", required=True, metavar="CASE.h5", help="case file to write")

    r = sub.add_parser("run", help="build, run sph2d, analyse: a run directory (or a sweep of runs and its report)")
    _case_options(r, resolution_default=None)
    r.add_argument("-t", "--threads", type=int, metavar="N",
                   help=f"sph2d threads (default: all cores; with --sweep, {executors.DEFAULT_THREADS} per run)")
    r.add_argument("-o", "--out", metavar="DIR", help="run directory (default: runs/<case>/<resolution>...); "
                   "with --sweep, the sweep report's folder (default: runs/sweeps/<case>-<keys>.../report)")
    r.add_argument("--sweep", action="append", default=[], metavar="KEY=V1,V2,...",
                   help="run the case for each value of KEY (a parameter, KIND.NAME of a plugin, or resolution); "
                   "repeated: every combination")
    _executor_options(r)
    r.add_argument("--force", action="store_true", help="run sph2d even when the inputs are unchanged")
    r.add_argument("-q", "--quiet", action="store_true", help="no sph2d progress")

    rp = sub.add_parser("report", help="the HTML report of run directories")
    rp.add_argument("runs", nargs="*", metavar="RUN_DIR", help="run directories (default: every one under runs/)")
    rp.add_argument("-o", "--out", default=str(REPO / "reports" / "latest"), metavar="DIR",
                    help="report folder (default: <repo>/reports/latest)")

    s = sub.add_parser("report-suite", help="run every case (default resolution) and write the report")
    s.add_argument("-t", "--threads", type=int, metavar="N",
                   help=f"sph2d threads per run (default: {executors.DEFAULT_THREADS})")
    s.add_argument("-o", "--out", default=str(REPO / "reports" / "latest"), metavar="DIR",
                   help="report folder (default: <repo>/reports/latest)")
    s.add_argument("-r", "--resolution", default="default", choices=cases.RESOLUTION_NAMES,
                   help="the suite's resolution (default: %(default)s; coarse: the CI check)")
    s.add_argument("--convergence", action="store_true",
                   help="also run the coarse and fine resolutions of the convergence cases (nightly: long)")
    s.add_argument("--cases", nargs="+", metavar="CASE", help="only these cases")
    s.add_argument("--force", action="store_true", help="run sph2d even when the inputs are unchanged")
    s.add_argument("-q", "--quiet", action="store_true",
                   help="kept for scripts: the suite's runs go at once and print no sph2d progress (see their solver.log)")
    _executor_options(s)
    s.add_argument("--strict", action="store_true", help="exit 1 when a metric fails or a run does not complete")

    n = sub.add_parser("nightly", help="the suite, its report, and a comparison with the stored baselines")
    n.add_argument("-r", "--resolution", default="default", choices=cases.RESOLUTION_NAMES,
                   help="the suite's resolution (default: %(default)s)")
    n.add_argument("--cases", nargs="+", metavar="CASE", help="only these cases")
    n.add_argument("-t", "--threads", type=int, metavar="N",
                   help=f"sph2d threads per run (default: {executors.DEFAULT_THREADS})")
    _executor_options(n)
    n.add_argument("-s", "--set", action="append", default=[], metavar="KEY=VALUE",
                   help="override a parameter in every run (a change to test); repeatable")
    n.add_argument("--baseline", metavar="DIR", help="the baseline (default: validation/baselines/<resolution>)")
    n.add_argument("--update-baseline", action="store_true", help="store tonight's runs as the baseline first")
    n.add_argument("--history", metavar="FILE", help="the history CSV (default: runs/nightly/history.csv)")
    n.add_argument("-o", "--out", default=str(REPO / "reports" / "nightly"), metavar="DIR",
                   help="report folder (default: <repo>/reports/nightly)")
    n.add_argument("--force", action="store_true", help="run sph2d even when the inputs are unchanged")
    n.add_argument("-q", "--quiet", action="store_true", help="no sph2d progress")

    v = sub.add_parser("verify-plugin", help="a plugin's conformance checks, then the cases with it against the default")
    v.add_argument("plugin", metavar="PATH.so", help="the plugin's shared object")
    v.add_argument("--id", help="the plugin of the object to verify, when it holds several")
    v.add_argument("--cases", nargs="+", metavar="CASE", help="only these cases (default: every case of its kind)")
    v.add_argument("-r", "--resolution", default="default", choices=cases.RESOLUTION_NAMES,
                   help="the cases' resolution (default: %(default)s)")
    v.add_argument("-s", "--set", action="append", default=[], metavar="NAME=VALUE",
                   help="a parameter of the plugin, for the checks and the cases; repeatable")
    v.add_argument("-t", "--threads", type=int, metavar="N", help="sph2d threads per run (default: all cores)")
    v.add_argument("--timeout", type=float, default=60.0, help="seconds for the conformance checks (default: %(default)s)")
    v.add_argument("--no-cases", action="store_true", help="the conformance checks only")
    v.add_argument("-o", "--out", default=str(REPO / "reports" / "verify"), metavar="DIR",
                   help="report folder (default: <repo>/reports/verify)")
    v.add_argument("-q", "--quiet", action="store_true", help="no sph2d progress")

    m = sub.add_parser("mutate", help="run damaged copies of a case file: none may crash or hang sph2d")
    m.add_argument("case_file", metavar="CASE.h5", help="the case file to damage")
    m.add_argument("--semantic", action="store_true",
                   help="damage the content, not the bytes: valid HDF5 with valid checksums, wrong fields, each run "
                        "judged (exit 2 must name the field, exit 0 must be finite)")
    m.add_argument("--every", action="store_true", help="--semantic: list every failure, not one of each kind")
    m.add_argument("-n", "--count", type=int, default=500, help="mutants (default: %(default)s)")
    m.add_argument("--seed", type=int, default=1, help="the generator's seed (default: %(default)s)")
    m.add_argument("-j", "--workers", type=int, default=2, help="runs at once (default: %(default)s)")
    m.add_argument("--timeout", type=float, default=30.0, help="seconds per run (default: %(default)s)")
    m.add_argument("--keep", metavar="DIR", help="copy the mutants that failed into DIR")
    return p


def _threads(n: Optional[int]) -> Optional[int]:
    if n is not None and n < 1:
        raise InputError(f"--threads wants a whole number >= 1, not {n}")
    return n


def cmd_list(args) -> int:
    for case in cases.all_cases():
        print(f"{case.NAME}: {case.TITLE}")
        print(f"  {case.SUMMARY}")
        res = ", ".join(f"{k} ({case.RESOLUTION_PARAM} = {v})" for k, v in case.RESOLUTIONS.items())
        print(f"  resolutions: {res}")
        if len(case.VARIANTS) > 1:
            print("  suite variants: " + ", ".join(
                f"{lab} ({', '.join(f'{k}={v}' for k, v in over.items()) or 'defaults'})"
                for lab, over in case.VARIANTS.items()))
        print("  parameters:")
        for rowd in describe(case.PARAMETERS):
            print(f"    {rowd['name']:<22} {str(rowd['default']):<12} {rowd['unit']:<11} {rowd['description']}")
        if case.REFERENCES:
            print("  references:")
            for ref in case.REFERENCES:
                print(f"    [{ref.kind}] {ref.file}")
                print(f"        {ref.publication}" + (f"; {ref.note}" if ref.note else ""))
        else:
            print("  references: analytic")
        print()
    return 0


def cmd_build(args) -> int:
    from sphval import run as runmod

    _, params, _, _, built = runmod.prepare(args.case, args.resolution, parse_sets(args.set),
                                            runmod.parse_plugins(args.plugin))
    casefile.write(built, args.output)
    fluid = int((built.kind == casefile.FLUID).sum())
    print(f"{args.output}: {args.case} at {args.resolution} resolution, {built.n} particles ({fluid} fluid)")
    return 0


def _print_metrics(run) -> None:
    df = run.metrics
    if df.empty:
        return
    w = max(len(str(q)) for q in df["quantity"]) + 2
    for _, r in df.iterrows():
        mark = "pass" if r["passed"] else "FAIL"
        print(f"  {mark}  {str(r['quantity']):<{w}} {str(r['metric']):<28} {r['value']:>10.4g}  (tolerance {r['tolerance']:.4g})"
              f"  vs {r['reference']}")


def _exit_code(run) -> int:
    """`sphval run`'s exit code for a run: 3 the solver failed, 1 the harness did (an
    interrupted run, a failed analysis) or a metric fails, else 0."""
    if run.status in ("unstable", "failed"):
        return 3
    if not run.ok:
        return 1
    return 0 if all(run.metrics["passed"]) else 1


def cmd_sweep(args) -> int:
    """`sphval run CASE --sweep ...`: the sweep's runs on the executor, then its report; the
    worst run's exit code (3 before 1)."""
    from sphval import run as runmod, sweep

    if args.resolution and any(item.partition("=")[0].strip() == sweep.RESOLUTION for item in args.sweep):
        raise InputError(f"-r {args.resolution} and --sweep resolution=...: the sweep sets the resolution")
    t0 = time.time()
    runs, index = sweep.run(args.case, args.sweep, args.resolution or "default", parse_sets(args.set),
                            runmod.parse_plugins(args.plugin), threads=args.threads, executor=args.executor,
                            workers=args.workers, force=args.force, out=args.out)
    codes = [_exit_code(r) for r in runs]
    print(f"sweep report: {index} ({len(runs)} runs, {time.time() - t0:.0f} s; "
          f"{sum(c != 0 for c in codes)} with a failing metric or run)")
    return 3 if 3 in codes else max(codes, default=0)


def cmd_run(args) -> int:
    from sphval import run as runmod

    if args.sweep:
        return cmd_sweep(args)
    if args.executor is not None or args.workers is not None:
        raise InputError("--executor and --workers go with --sweep: a single run runs here")
    t0 = time.time()
    run = runmod.execute(args.case, args.resolution or "default", parse_sets(args.set),
                         runmod.parse_plugins(args.plugin), threads=_threads(args.threads), out_dir=args.out, progress=not args.quiet, force=args.force)
    print(f"{run.case} ({run.resolution}{', ' + run.variant if run.variant else ''}): {run.status}"
          f"{' (sph2d not run again: inputs unchanged)' if run.skipped else ''} in {time.time() - t0:.0f} s -> {run.dir}")
    if run.message:
        print(f"  sph2d: {run.message}")
    _print_metrics(run)
    return _exit_code(run)


def cmd_report(args) -> int:
    from sphval import report

    index = report.write(args.runs or None, args.out)
    print(f"report: {index}")
    return 0


def cmd_report_suite(args) -> int:
    from sphval import report, suite

    t0 = time.time()
    runs = suite.run_suite(threads=_threads(args.threads), convergence=args.convergence, only=args.cases,
                           progress=not args.quiet, force=args.force, resolution=args.resolution,
                           executor=args.executor, workers=args.workers)
    index = report.write([r.dir for r in runs], args.out)
    failed = [r for r in runs if not r.ok or not all(r.metrics["passed"])]
    print(f"report: {index} ({len(runs)} runs, {time.time() - t0:.0f} s; "
          f"{len(failed)} with a failing metric or run)")
    return 1 if (args.strict and failed) else 0


def cmd_nightly(args) -> int:
    from sphval import nightly, suite

    sets = parse_sets(args.set)
    return nightly.run(lambda: suite.run_suite(threads=_threads(args.threads), only=args.cases,
                                               progress=not args.quiet, force=args.force,
                                               resolution=args.resolution, sets=sets,
                                               executor=args.executor, workers=args.workers),
                       args.resolution, baseline_dir=args.baseline, history=args.history, out_dir=args.out,
                       update_baseline=args.update_baseline)


def cmd_verify_plugin(args) -> int:
    from sphval import verify

    if args.timeout <= 0:
        raise InputError(f"--timeout {args.timeout:g}: expected a positive number of seconds")
    code, verdict, index = verify.verify(args.plugin, args.cases, args.resolution, args.out,
                                         threads=_threads(args.threads), sets=parse_sets(args.set),
                                         plugin_id=args.id, timeout=args.timeout, with_cases=not args.no_cases,
                                         progress=not args.quiet)
    print(verdict)
    print(f"report: {index}")
    return code


def cmd_mutate(args) -> int:
    from sphval import mutate

    if args.count < 1 or args.workers < 1 or args.timeout <= 0:
        raise InputError("--count and --workers want whole numbers >= 1, --timeout a positive number")
    t0 = time.time()
    if args.semantic:
        from sphval import semantic

        summary = semantic.check(args.case_file, count=args.count, seed=args.seed, workers=args.workers,
                                 timeout=args.timeout, keep=args.keep)
        print(summary.text(every=args.every))
    else:
        summary = mutate.check(args.case_file, count=args.count, seed=args.seed, workers=args.workers,
                               timeout=args.timeout, keep=args.keep)
        print(summary.text())
    print(f"{len(summary.failures)} failures, {time.time() - t0:.0f} s")
    return 1 if summary.failures else 0


COMMANDS = {"list": cmd_list, "build": cmd_build, "run": cmd_run, "report": cmd_report,
            "report-suite": cmd_report_suite, "nightly": cmd_nightly,
            "verify-plugin": cmd_verify_plugin, "mutate": cmd_mutate}


def main(argv: Optional[List[str]] = None) -> int:
    parser = _parser()
    try:
        args = parser.parse_args(argv)
        if not args.command:
            parser.print_help()
            return 2
        return COMMANDS[args.command](args)
    except SphvalError as e:
        print(f"sphval: {e}", file=sys.stderr)
        return e.exit_code
    except KeyboardInterrupt:
        print("sphval: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
