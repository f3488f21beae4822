"""Sweeps and executors: `sphval run CASE --sweep KEY=V1,V2`, on the local pool and on a Dask
cluster on loopback (the same bits), their report, and the errors of bad options."""

import concurrent.futures as cf
import os
import pathlib
import re
import socket
import subprocess
import sys
import time

import h5py
import pandas as pd
import pytest

from sphval import cases, cli, executor as executors, run as runmod, suite, sweep

SHORT = {"t_end": "0.6", "average_from": "0.3", "output_interval": "0.3"}  # a few hundred steps
SETS = sum((["--set", f"{k}={v}"] for k, v in SHORT.items()), [])
ALPHAS = ("0.02", "0.05")


def sphval(*args, runs, timeout=300):
    """`python -m sphval ARGS` with its run directories under `runs`."""
    env = dict(os.environ, SPHVAL_RUNS=str(runs))
    return subprocess.run([sys.executable, "-m", "sphval", *args], capture_output=True, text=True,
                          timeout=timeout, env=env)


def alpha_sweep(tmp: pathlib.Path, *extra):
    """The coarse hydrostatic case, short, over two values of alpha: (process, runs root, report)."""
    runs, report = tmp / "runs", tmp / "report"
    r = sphval("run", "hydrostatic", "-r", "coarse", *SETS, "--sweep", f"alpha={','.join(ALPHAS)}",
               "--out", str(report), *extra, runs=runs)
    assert r.returncode in (0, 1), r.stdout + r.stderr  # 1: a metric failed (not the point here)
    return r, runs, report


def run_dirs(runs: pathlib.Path):
    return sorted(p.parent for p in runs.rglob("run.json"))


@pytest.fixture(scope="module")
def local_sweep(tmp_path_factory):
    return alpha_sweep(tmp_path_factory.mktemp("local"))


@pytest.fixture(scope="module")
def cluster():
    """A Dask cluster of two worker processes on loopback, for this module's tests."""
    from distributed import LocalCluster

    c = LocalCluster(n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1", dashboard_address=None)
    yield c
    c.close()


def test_local_sweep_gives_a_run_directory_per_value_and_a_report(local_sweep):
    r, runs, report = local_sweep
    assert "local pool" in r.stdout and "== sweep 2/2" in r.stdout
    dirs = run_dirs(runs)
    assert len(dirs) == len(ALPHAS)
    loaded = [runmod.load(d) for d in dirs]
    assert sorted(str(x.params["alpha"]) for x in loaded) == sorted(str(float(a)) for a in ALPHAS)
    assert all(x.status == "completed" and (x.dir / "out.h5").is_file() for x in loaded)
    assert all(x.provenance["threads"] == executors.DEFAULT_THREADS for x in loaded)

    # sweep.csv: every metric row of every run, after the swept value
    table = pd.read_csv(report / "sweep.csv")
    for x in loaded:
        rows = table[table["run_dir"] == str(x.dir)]
        assert rows["value"].tolist() == pd.read_csv(x.dir / "metrics.csv")["value"].tolist()
        assert set(rows["alpha"]) == {x.params["alpha"]}

    # the page: a figure per metric of the case, and the runs' table linking their directories
    html = (report / "index.html").read_text()
    n_metrics = len(pd.read_csv(dirs[0] / "metrics.csv"))
    images = re.findall(r"<img src='([^']+)'", html)
    assert len(images) == n_metrics
    for img in images:
        assert (report / img).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    links = re.findall(r"<a href='([^']+)/'>", html)
    assert sorted((report / link).resolve() for link in links) == [d.resolve() for d in dirs]
    assert all((report / link / "metrics.csv").is_file() for link in links)
    assert "tolerance" in html


def test_dask_cluster_gives_the_local_pools_results_bit_for_bit(local_sweep, cluster, tmp_path):
    _, local_runs, _ = local_sweep
    spec = cluster.scheduler_address.replace("tcp://", "dask://")
    r, dask_runs, report = alpha_sweep(tmp_path, "--executor", spec)
    assert f"Dask cluster at {cluster.scheduler_address} (2 workers" in r.stdout
    assert (report / "index.html").is_file()
    pairs = list(zip(run_dirs(local_runs), run_dirs(dask_runs)))
    assert len(pairs) == len(ALPHAS)
    for a, b in pairs:
        assert a.relative_to(local_runs) == b.relative_to(dask_runs)
        assert runmod.load(b).status == "completed"
        assert pd.read_csv(a / "metrics.csv")["value"].tolist() == pd.read_csv(b / "metrics.csv")["value"].tolist()
        with h5py.File(a / "out.h5", "r") as fa, h5py.File(b / "out.h5", "r") as fb:
            frames = sorted(fa["frames"])
            assert frames and frames == sorted(fb["frames"])
            for fr in frames:
                names = sorted(fa["frames"][fr])
                assert names == sorted(fb["frames"][fr])
                for n in names:
                    assert fa["frames"][fr][n][()].tobytes() == fb["frames"][fr][n][()].tobytes(), (fr, n)


def test_resolution_sweep_reads_as_a_convergence_study(tmp_path):
    runs, report = tmp_path / "runs", tmp_path / "report"
    names = ("coarse", "default")
    r = sphval("run", "hydrostatic", *SETS, "--sweep", f"resolution={','.join(names)}", "--out", str(report),
               runs=runs)
    assert r.returncode in (0, 1), r.stdout + r.stderr
    case = cases.get("hydrostatic")
    table = pd.read_csv(report / "sweep.csv")
    got = table.groupby("resolution")[case.RESOLUTION_PARAM].first().to_dict()
    assert got == {n: case.RESOLUTIONS[n] for n in names}
    assert "H/dx (resolution)" in sweep.x_label(case, sweep.RESOLUTION)
    assert [runmod.load(d).resolution for d in run_dirs(runs)] == sorted(names)


def run_cli(argv, capsys):
    """cli.main in this process: (exit code, stderr)."""
    code = cli.main(argv)
    return code, capsys.readouterr().err


@pytest.mark.parametrize("spec", ["nosuch", "dask://127.0.0.1", "dask://127.0.0.1:notaport",
                                  "tcp://127.0.0.1:8786", "dask://:8786"])
def test_a_bad_executor_spec_is_exit_2(spec, capsys, tmp_path, monkeypatch):
    monkeypatch.setenv("SPHVAL_RUNS", str(tmp_path))
    code, err = run_cli(["run", "hydrostatic", "-r", "coarse", "--sweep", "alpha=0.02,0.05", "--executor", spec],
                        capsys)
    assert code == 2 and f"--executor {spec}" in err and "dask://HOST:PORT" in err, err
    assert not list(tmp_path.iterdir())  # nothing built or run


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def test_an_unreachable_scheduler_is_exit_2_naming_it(capsys, tmp_path, monkeypatch):
    monkeypatch.setenv("SPHVAL_RUNS", str(tmp_path))
    port = free_port()  # nothing listens there now
    t0 = time.time()
    code, err = run_cli(["report-suite", "-r", "coarse", "--cases", "hydrostatic", "--out", str(tmp_path / "rep"),
                         "--executor", f"dask://127.0.0.1:{port}"], capsys)
    assert code == 2 and f"tcp://127.0.0.1:{port}" in err and "refused" in err, err
    assert time.time() - t0 < executors.CONNECT_TIMEOUT
    assert not (tmp_path / "rep").exists()


def test_a_scheduler_that_does_not_answer_is_exit_2_after_the_timeout(capsys, tmp_path, monkeypatch):
    monkeypatch.setenv("SPHVAL_RUNS", str(tmp_path))
    monkeypatch.setattr(executors, "CONNECT_TIMEOUT", 1.0)
    with socket.socket() as silent:  # accepts connections (the kernel does), never speaks
        silent.bind(("127.0.0.1", 0))
        silent.listen(8)
        port = silent.getsockname()[1]
        t0 = time.time()
        code, err = run_cli(["run", "hydrostatic", "-r", "coarse", "--sweep", "alpha=0.02,0.05",
                             "--executor", f"dask://127.0.0.1:{port}"], capsys)
        took = time.time() - t0
    assert code == 2 and f"tcp://127.0.0.1:{port} accepts connections but gives no Dask handshake" in err, err
    assert took < 3 * executors.CONNECT_TIMEOUT


@pytest.mark.parametrize("item, says", [("alpha", "expected KEY=V1,V2"), ("alpha=", "no values"),
                                        ("alpha=0.02,,0.05", "an empty value"), ("nosuch=1,2", "unknown"),
                                        ("eos.nosuch=1,2", "unknown"), ("resolution=coarse,huge", "unknown")])
def test_sweep_parse_errors_are_exit_2_naming_the_item(item, says, capsys, tmp_path, monkeypatch):
    monkeypatch.setenv("SPHVAL_RUNS", str(tmp_path))
    code, err = run_cli(["run", "hydrostatic", "--sweep", item], capsys)
    assert code == 2 and says in err, err
    key, _, values = item.partition("=")
    assert item in err or f"{key}={values.split(',')[0]}" in err, err  # the item, or its point
    assert not list(tmp_path.rglob("run.json"))


class Recorder(cf.Executor):
    """Runs nothing: records what is submitted and answers with a stub Run."""

    def __init__(self):
        self.calls = []
        self.closed = False

    def submit(self, fn, /, *args, **kwargs):
        self.calls.append((fn, args))
        fut = cf.Future()
        case, resolution, sets, plugins, threads, out_dir, progress, force = args
        fut.set_result(runmod.Run(dir=pathlib.Path(out_dir), case=case, resolution=resolution, variant="",
                                  sets=sets, plugins=plugins, params={}, plugin_params={}, status="completed"))
        return fut

    def shutdown(self, wait=True, *, cancel_futures=False):
        self.closed = True


def test_run_suite_submits_each_entry_to_the_callers_executor(tmp_path, monkeypatch):
    monkeypatch.setenv("SPHVAL_RUNS", str(tmp_path))
    rec = Recorder()
    got = suite.run_suite(only=["bodies"], resolution="coarse", force=True, executor=rec)
    plan = [(c, sets, res) for c, _, sets in suite.entries(["bodies"]) for res in suite.resolutions(c, False, "coarse")]
    assert len(rec.calls) == len(plan) > 1 and not rec.closed
    for (fn, args), (c, sets, res), r in zip(rec.calls, plan, got):
        assert fn is runmod.execute
        assert args == (c, res, sets, {}, executors.DEFAULT_THREADS, str(runmod.default_dir(c, res, sets, {})),
                        False, True)
        assert r.dir == pathlib.Path(args[5])
    assert len({args[5] for _, args in rec.calls}) == len(plan)
