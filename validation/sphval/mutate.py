"""Damaged copies of a case file, run through `sph2d run`: the reliability check that no case
file, however damaged, crashes or hangs the solver (docs/validation.md, "Reliability").

A mutant is the file with one damage of five kinds, drawn from a seeded generator so that a
run is repeatable: bytes flipped, the file cut short, a range overwritten with random bytes
or with zeros, a range copied from elsewhere in the file.  Each mutant must end with exit 0
(the damage hit unused bytes), 2 (refused) or 3 (unstable) within the time limit; a signal,
another exit code or a hang is a failure, and the mutant is kept for its test."""

from __future__ import annotations

import collections
import concurrent.futures
import os
import pathlib
import random
import shutil
import subprocess
import tempfile
from dataclasses import dataclass, field
from typing import Dict, List, Optional, Tuple

from sphval import solver

KINDS = ("flip", "truncate", "random", "zeros", "splice")
ALLOWED = (0, 2, 3)


def mutant(data: bytes, rng: random.Random) -> Tuple[str, bytes]:
    """One damaged copy of data and the kind of damage."""
    kind = rng.choice(KINDS)
    b = bytearray(data)
    n = len(b)
    if kind == "flip":
        for _ in range(rng.randint(1, 8)):
            b[rng.randrange(n)] ^= 1 << rng.randrange(8)
    elif kind == "truncate":
        del b[rng.randrange(n):]
    else:
        length = min(rng.choice((1, 2, 4, 8, 16, 64, 256)), n)
        at = rng.randrange(n - length + 1)
        if kind == "random":
            b[at:at + length] = bytes(rng.randrange(256) for _ in range(length))
        elif kind == "zeros":
            b[at:at + length] = bytes(length)
        else:
            src = rng.randrange(n - length + 1)
            b[at:at + length] = data[src:src + length]
    return kind, bytes(b)


@dataclass
class Outcome:
    index: int
    kind: str
    result: str  # "exit N", "signal N" or "timeout"
    message: str = ""

    @property
    def ok(self) -> bool:
        return self.result in {f"exit {c}" for c in ALLOWED}


@dataclass
class Summary:
    count: int
    seed: int
    outcomes: List[Outcome] = field(default_factory=list)

    @property
    def failures(self) -> List[Outcome]:
        return [o for o in self.outcomes if not o.ok]

    def table(self) -> Dict[str, int]:
        return dict(sorted(collections.Counter(o.result for o in self.outcomes).items()))

    def text(self) -> str:
        lines = [f"{self.count} mutants (seed {self.seed}): " +
                 ", ".join(f"{k}: {v}" for k, v in self.table().items())]
        by_kind = collections.defaultdict(collections.Counter)
        for o in self.outcomes:
            by_kind[o.kind][o.result] += 1
        for kind in KINDS:
            if by_kind[kind]:
                lines.append(f"  {kind:9s} " + ", ".join(f"{k}: {v}" for k, v in sorted(by_kind[kind].items())))
        for o in self.failures:
            lines.append(f"  FAILED mutant {o.index} ({o.kind}): {o.result} {o.message}")
        return "\n".join(lines)


def _run_one(exe: str, path: pathlib.Path, timeout: float) -> Tuple[str, str]:
    out = path.with_suffix(".out.h5")
    env = dict(os.environ, OMP_WAIT_POLICY="passive", OMP_NUM_THREADS="1")
    try:
        r = subprocess.run([exe, "run", str(path), "-o", str(out), "--overwrite", "--quiet", "--threads", "1"],
                           capture_output=True, text=True, timeout=timeout, env=env)
    except subprocess.TimeoutExpired:
        return "timeout", f"no end within {timeout:g} s"
    finally:
        for p in (out, out.with_suffix(".xdmf")):
            p.unlink(missing_ok=True)
    last = [ln for ln in r.stderr.splitlines() if ln.strip()]
    result = f"signal {-r.returncode}" if r.returncode < 0 else f"exit {r.returncode}"
    return result, last[-1] if last else ""


def check(case_path: str, count: int = 500, seed: int = 1, workers: int = 2, timeout: float = 30.0,
          keep: Optional[str] = None) -> Summary:
    """Runs `count` mutants of case_path; failures are copied into `keep` (when given) as
    mutant-<index>-<kind>.h5."""
    data = pathlib.Path(case_path).read_bytes()
    rng = random.Random(seed)
    exe = solver.executable()
    summary = Summary(count, seed)
    with tempfile.TemporaryDirectory(prefix="sphval-mutants-") as tmp:
        jobs = []
        with concurrent.futures.ThreadPoolExecutor(max_workers=max(1, workers)) as pool:
            for i in range(count):
                kind, b = mutant(data, rng)
                path = pathlib.Path(tmp) / f"mutant-{i}-{kind}.h5"
                path.write_bytes(b)
                jobs.append((i, kind, path, pool.submit(_run_one, exe, path, timeout)))
            for i, kind, path, fut in jobs:
                result, message = fut.result()
                o = Outcome(i, kind, result, message)
                summary.outcomes.append(o)
                if not o.ok and keep:
                    pathlib.Path(keep).mkdir(parents=True, exist_ok=True)
                    shutil.copy(path, pathlib.Path(keep) / path.name)
                path.unlink(missing_ok=True)
    return summary
