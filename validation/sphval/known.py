"""Known failures: metric rows that fail for a stated reason, listed beside each case's tolerances.

A row may be listed only when it still fails after honest work and an independent published
code shows the same discrepancy.  Each entry names the row exactly (resolution, quantity,
reference, metric), one reason and its evidence.  A listed row is still measured and shown
failing in the report, marked as known; the end-to-end tests and `sphval nightly` take the
list from the case modules (`KNOWN_FAILURES`), and report a listed row that passes, so that the
list shrinks the day better physics makes it pass.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Dict, Iterable, List, Tuple

import pandas as pd

Key = Tuple[str, str, str, str, str]  # (case, resolution, quantity, reference, metric)


@dataclass(frozen=True)
class KnownFailure:
    resolution: str
    quantity: str
    reference: str
    metric: str
    reason: str    # one line: why it fails
    evidence: str  # the independent code or measurement showing the same (a citation)


def rows(resolution: str, quantity: str, pairs: Iterable[Tuple[str, str]], reason: str,
         evidence: str) -> List[KnownFailure]:
    """One KnownFailure per (reference, metric) of one quantity, sharing reason and evidence."""
    return [KnownFailure(resolution, quantity, ref, met, reason, evidence) for ref, met in pairs]


def table() -> Dict[Key, KnownFailure]:
    """Every case's known failures by their row's key."""
    from sphval import cases

    out: Dict[Key, KnownFailure] = {}
    for name in cases.NAMES:
        for k in getattr(cases.get(name), "KNOWN_FAILURES", ()):
            out[(name, k.resolution, k.quantity, k.reference, k.metric)] = k
    return out


def annotate(df: pd.DataFrame) -> pd.DataFrame:
    """The metrics with a `known` column: the known failure's reason for a listed row, '' else."""
    t = table()
    out = df.copy()
    out["known"] = [t[k].reason if k in t else ""
                    for k in zip(df["case"], df["resolution"], df["quantity"], df["reference"], df["metric"])]
    return out


def unlisted_failures(df: pd.DataFrame) -> pd.DataFrame:
    """The failing rows that are not known failures."""
    a = annotate(df)
    return a[~a["passed"].astype(bool) & (a["known"] == "")]


def passing_known(df: pd.DataFrame) -> pd.DataFrame:
    """The known failures that pass now (the list should lose them)."""
    a = annotate(df)
    return a[a["passed"].astype(bool) & (a["known"] != "")]
