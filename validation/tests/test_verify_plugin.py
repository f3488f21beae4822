"""`sphval verify-plugin`: the conformance checks in a child process, then the cases side by side.

The case part runs the coarse hydrostatic tank (the cheapest case) with the plugin and with the
default; the broken-plugin set runs the checks only (each fixture fails in its own way).
"""

import pathlib

import pandas as pd
import pytest

from sphval import cli, verify


def _plugin(build_dir, name):
    p = pathlib.Path(build_dir) / "plugins" / f"{name}.so"
    assert p.is_file(), p
    return str(p)


def _fixtures(build_dir):
    return sorted((pathlib.Path(build_dir) / "tests" / "plugins").glob("broken_*.so"))


def test_a_stock_plugin_verifies_with_no_metric_change(build_dir, tmp_path, monkeypatch):
    """The default EOS against itself: every check passes, the metrics are the default's to the bit."""
    monkeypatch.setenv("SPHVAL_RUNS", str(tmp_path / "runs"))
    out = tmp_path / "report"
    code = cli.main(["verify-plugin", _plugin(build_dir, "eos-tait"), "--cases", "hydrostatic", "-r", "coarse",
                     "-t", "2", "-q", "-o", str(out)])
    assert code == 0
    conf = pd.read_csv(out / "conformance.csv")
    assert len(conf) >= 5 and (conf["passed"] == "pass").all(), conf.to_string()
    t = pd.read_csv(out / "cases.csv")
    assert len(t) >= 4 and (t["delta"] == 0).all() and (t["verdict"] == "pass").all(), t.to_string()
    page = (out / "index.html").read_text()
    assert "verified" in page.split("<body>", 1)[1][:200]
    assert page.count("<img") >= 2  # default and plugin figures side by side


def test_a_metric_failing_with_the_plugin_only_fails_the_verification(build_dir, tmp_path, monkeypatch, capsys):
    """Tait at c0 = 2 m/s passes its own checks, but the still tank then compresses by far more than
    its tolerance: a metric that passes with the default fails, and the command says so."""
    monkeypatch.setenv("SPHVAL_RUNS", str(tmp_path / "runs"))
    out = tmp_path / "report"
    code = cli.main(["verify-plugin", _plugin(build_dir, "eos-tait"), "--cases", "hydrostatic", "-r", "coarse",
                     "--set", "c0=2", "-t", "2", "-q", "-o", str(out)])
    assert code == 1
    said = capsys.readouterr().out
    assert "NOT verified" in said and "fail that pass with the default" in said
    t = pd.read_csv(out / "cases.csv")
    assert (t["verdict"] == "newly failing").any(), t.to_string()


def test_the_broken_plugin_set_is_reported_not_crashed_on(build_dir, tmp_path):
    fixtures = _fixtures(build_dir)
    assert len(fixtures) >= 10, fixtures
    seen = {}
    for so in fixtures:
        code, verdict, index = verify.verify(str(so), None, "coarse", tmp_path / so.stem, timeout=10,
                                             with_cases=False)
        assert code == 1 and verdict.startswith("NOT verified"), (so.name, verdict)
        assert pathlib.Path(index).is_file()
        seen[so.stem] = verify.conformance(str(so), timeout=10)
    outcomes = {k: c.outcome for k, c in seen.items()}
    crash = [c for k, c in seen.items() if "segfault" in k or "crash" in k]
    hang = [c for k, c in seen.items() if "hang" in k]
    assert crash and all(c.outcome == "crashed" and "SIGSEGV" in c.detail and "check" in c.detail for c in crash), outcomes
    assert hang and all(c.outcome == "hung" and "in check" in c.detail for c in hang), outcomes
    failed = [c for c in seen.values() if c.outcome == "failed"]
    assert len(failed) >= 8, outcomes
    for c in failed:  # each names the check it failed, with the number
        bad = c.rows[c.rows["passed"] == "FAIL"]
        assert not bad.empty and bad["check"].str.len().min() > 0


def test_a_missing_file_is_bad_input(tmp_path):
    assert cli.main(["verify-plugin", str(tmp_path / "none.so"), "--no-cases", "-o", str(tmp_path / "r")]) == 2
