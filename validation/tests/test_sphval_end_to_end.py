"""End to end at the coarse resolution: every case of the suite runs, its metrics pass, its report renders.

The nightly run (--runslow) adds the default resolution, that `make report` publishes.
"""

import html.parser
import pathlib

import pandas as pd
import pytest

from sphval import known, metrics, report, run as runmod, suite

# Metrics that fail for a reason the report states are listed beside their case's tolerances
# (KNOWN_FAILURES in the case modules, sphval.known), by resolution and exact row: they are
# tested by a strict xfail, so that the day they pass the list must shrink; nothing may be
# added to it to hide a regression.


def _suite_runs(root: pathlib.Path, resolution: str):
    runs = []
    for case, _, sets in suite.entries():
        d = root / case / (resolution + ("-" + "_".join(f"{k}{v}" for k, v in sets.items()) if sets else ""))
        runs.append(runmod.execute(case, resolution, sets, threads=2, out_dir=d, progress=False))
    return runs


@pytest.fixture(scope="session")
def coarse_runs(tmp_path_factory):
    return _suite_runs(tmp_path_factory.mktemp("runs"), "coarse")


def _metrics(runs):
    """All the runs' metrics, and the mask of the known failures' rows."""
    df = pd.concat([r.metrics for r in runs], ignore_index=True)
    return df, pd.Series(known.annotate(df)["known"] != "", index=df.index)


def _table(runs):
    return _metrics(runs)[0][metrics.COLUMNS + ["sim", "ref"]].to_string()


def _assert_only_known_failures(runs):
    df, listed = _metrics(runs)
    bad = df[~df["passed"].astype(bool) & ~listed]
    assert bad.empty, "failing metrics:\n" + _table(runs)
    return df, listed


def _assert_known_failures_pass(runs):
    df, listed = _metrics(runs)
    assert df[listed]["passed"].astype(bool).all(), _table(runs)


def test_every_case_completes_at_coarse_resolution(coarse_runs):
    assert {r.case for r in coarse_runs} == {"hydrostatic", "dam_break", "dam_break_wall", "wedge",
                                             "wedge_free_fall", "bodies", "cylinder_in_tank"}
    # dam_break: n2 = 2 and n2 = 1; bodies: dry and floating; cylinder_in_tank: dry with each
    # contact law, and wet
    assert len(coarse_runs) == 11
    for r in coarse_runs:  # (their cost is measured by `make report`'s provenance, not timed here)
        assert r.status == "completed", (r.case, r.message)
        assert r.provenance["steps"] > 300 and r.provenance["frames"] >= 3, r.case


def test_coarse_metrics_pass(coarse_runs):
    df, listed = _assert_only_known_failures(coarse_runs)
    assert len(df) >= 30
    # the known failures are still measured (a value, not NaN): they are reported, not skipped
    assert listed.sum() >= 2 and df[listed]["value"].notna().all()


@pytest.mark.xfail(strict=True, reason="at H/dx = 30 the impact's tongue is two particles thick and the P1 "
                   "sensor goes into tension: the case modules' KNOWN_FAILURES")
def test_known_failures_pass_at_coarse_resolution(coarse_runs):
    _assert_known_failures_pass(coarse_runs)


class _Page(html.parser.HTMLParser):
    def __init__(self):
        super().__init__()
        self.srcs, self.hrefs, self.tables, self._cell, self._row, self._table = [], [], [], None, None, None

    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        if tag == "img":
            self.srcs.append(a.get("src", ""))
        if tag in ("a", "link", "script"):
            self.hrefs.append(a.get("href") or a.get("src") or "")
        if tag == "table":
            self._table = []
        if tag == "tr":
            self._row = []
        if tag in ("td", "th"):
            self._cell = ""

    def handle_data(self, data):
        if self._cell is not None:
            self._cell += data

    def handle_endtag(self, tag):
        if tag in ("td", "th") and self._row is not None:
            self._row.append(self._cell.strip())
            self._cell = None
        if tag == "tr" and self._table is not None:
            self._table.append(self._row)
        if tag == "table":
            self.tables.append(self._table)
            self._table = None


def test_report_renders_offline_and_matches_metrics_csv(coarse_runs, tmp_path):
    index = pathlib.Path(report.write([r.dir for r in coarse_runs], tmp_path / "report"))
    assert index.is_file()
    page = _Page()
    text = index.read_text()
    page.feed(text)
    assert len(page.srcs) >= 10
    for src in page.srcs + page.hrefs:
        assert not src.startswith(("http:", "https:", "//", "/")), src  # relative: opens offline
        if src and not src.startswith("#"):
            assert (index.parent / src).is_file(), src
    csv = pd.read_csv(index.parent / "metrics.csv")
    csv["known"] = csv["known"].fillna("")
    assert list(csv.columns) == metrics.COLUMNS + ["known"]
    assert len(csv) == sum(len(r.metrics) for r in coarse_runs)
    # the summary table (the first with a `passed` column) is metrics.csv, row for row
    summary = next(t for t in page.tables if t and "passed" in t[0])
    head = summary[0]
    body = summary[1:]
    assert len(body) == len(csv)
    for cells, (_, row) in zip(body, csv.iterrows()):
        got = dict(zip(head, cells))
        assert got["case"] == row["case"] and got["metric"] == row["metric"] and got["quantity"] == row["quantity"]
        if row["known"]:  # a known failure: marked, its reason in the case's list
            assert got["passed"] == ("pass (listed as a known failure)" if row["passed"] else "FAIL (known)")
            assert html.escape(row["known"]) in text
        else:
            assert got["passed"] == ("pass" if row["passed"] else "FAIL")
        assert float(got["value"]) == pytest.approx(row["value"], rel=1e-3, abs=1e-12)
    for words in ("Convergence", "Provenance", "particles", "wall time", "git", "wendland 1.0.0"):
        assert words in text, words


def test_nightly_flags_an_injected_regression_and_passes_unchanged_runs(coarse_runs, tmp_path):
    """The coarse dam breaks as the baseline; the same runs pass; one run with the artificial
    viscosity 25 times its default (a perturbed plugin parameter) is flagged, and the report's
    first line says what regressed."""
    from sphval import nightly

    base_runs = [r for r in coarse_runs if r.case == "dam_break"]
    assert len(base_runs) == 2
    nightly.write_baseline(base_runs, tmp_path / "baseline")
    hist = tmp_path / "history.csv"
    args = dict(baseline_dir=tmp_path / "baseline", history=hist, out_dir=tmp_path / "report")
    assert nightly.run(lambda: base_runs, "coarse", **args) == 0
    first = (tmp_path / "report" / "index.html").read_text().split("<body>", 1)[1]
    assert first.lstrip().startswith("<p class='pass'>Nightly") and "no regression" in first[:300]

    case, label, sets = suite.entries(["dam_break"])[0]
    bad = runmod.execute(case, "coarse", {**sets, "rheology.alpha": "0.5"}, threads=2, out_dir=tmp_path / "bad",
                         progress=False)
    bad.variant = label
    cmp = nightly.compare([bad] + base_runs[1:], tmp_path / "baseline")
    flagged = cmp.metrics[cmp.metrics["verdict"].str.startswith("regressed")]
    assert len(flagged) >= 2 and set(flagged["variant"]) == {label}, cmp.metrics.to_string()
    assert (cmp.series["verdict"] == "regressed").any()
    assert nightly.run(lambda: [bad] + base_runs[1:], "coarse", **args) == 1
    first = (tmp_path / "report" / "index.html").read_text().split("<body>", 1)[1]
    assert first.lstrip().startswith("<p class='fail'>Nightly") and "regression" in first[:300]
    assert "dam_break" in first[:600]
    # two nights in the history, and their trend drawn
    h = pd.read_csv(hist)
    assert h["night_utc"].nunique() >= 1 and len(h) == 2 * sum(len(r.metrics) for r in base_runs)
    assert (tmp_path / "report" / "figures" / "trend_dam_break.png").is_file()


@pytest.fixture(scope="session")
def default_runs(tmp_path_factory):
    return _suite_runs(tmp_path_factory.mktemp("default"), "default")


@pytest.mark.slow
def test_default_resolution_suite_passes(default_runs):
    """What `make report` publishes (nightly: about ten minutes on two cores)."""
    for r in default_runs:
        assert r.status == "completed", (r.case, r.message)
    _assert_only_known_failures(default_runs)


@pytest.mark.slow
@pytest.mark.xfail(strict=True, reason="docs/validation.md, Known failures: P1's first peak's time against "
                   "Buchner (the simulated rise to the first peak is 0.3 t sqrt(g/H) slower)")
def test_known_failures_pass_at_default_resolution(default_runs):
    _assert_known_failures_pass(default_runs)
