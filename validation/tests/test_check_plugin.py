"""`sph2d check-plugin`: the stock plugins pass every conformance check, each broken fixture
(core/tests/plugins/broken_*.c) fails the checks it is built to fail, and a crash, a hang, a
failed create() and a refused object are reported as the command promises."""

import csv
import io
import signal
import subprocess

import pytest

HEADER = ["kind", "id", "check", "value", "tolerance", "passed", "detail"]

CHECKS = {
    "kernel": ["support", "normalisation", "compact_support", "gradient", "positivity",
               "partition_of_unity", "gradient_moment", "second_moment", "determinism"],
    "eos": ["reference", "background_pressure", "finite", "monotone", "sound_speed", "inverse",
            "internal_energy", "domain", "determinism"],
    "rheology": ["caps", "rigid_translation", "rigid_rotation", "shear", "objectivity", "dissipation",
                 "pair_symmetry", "determinism", "stress_rigid_rotation", "stress_objectivity",
                 "viscosity"],
    "contact": ["no_penetration", "no_energy_created", "resting_contact", "determinism"],
}

# the cylinder_in_tank case's penalty law: k = 1e6 N m-2, critically damped for 1 kg/m, mu = 0.1
PENALTY = ["--set", "stiffness=1e6", "--set", "damping=2000", "--set", "mu=0.1"]

STOCK = [
    ("kernel-cubic", []), ("kernel-gaussian", []), ("kernel-quadratic", []), ("kernel-wendland", []),
    ("eos-tait", ["--set", "c0=20"]),
    ("eos-tait", ["--set", "c0=40", "--set", "gamma=1", "--set", "p0=1e4", "--set", "rho0=1000"]),
    ("rheology-artificial", []),
    ("rheology-artificial", ["--set", "alpha=0.1", "--set", "beta=1"]),
    ("contact-restitution", []),
    ("contact-restitution", ["--set", "friction=0.99"]),
    ("contact-restitution", ["--set", "rotation=roll", "--set", "friction=0.5"]),
    ("contact-restitution", ["--set", "restitution=1"]),
    ("contact-restitution", ["--set", "restitution=0.5", "--set", "rotation=roll"]),
    ("contact-penalty", PENALTY),
]

# each broken fixture and the checks it fails (the fixture's comment says why each)
BROKEN = {
    "broken_kernel_norm": {"normalisation", "partition_of_unity", "gradient_moment"},
    "broken_kernel_grad": {"gradient", "gradient_moment"},
    "broken_kernel_jump": {"gradient", "normalisation"},
    "broken_kernel_compact": {"compact_support"},
    "broken_kernel_negative": {"positivity"},
    "broken_eos_monotone": {"monotone", "sound_speed", "inverse"},
    "broken_eos_sound": {"sound_speed"},
    "broken_eos_inverse": {"inverse"},
    "broken_eos_nan": {"finite", "sound_speed", "determinism"},
    "broken_rheology_sign": {"dissipation"},
    "broken_rheology_rotation": {"rigid_rotation", "objectivity", "pair_symmetry"},
    "broken_stress_rotation": {"stress_rigid_rotation", "stress_objectivity"},
    "broken_contact_energy": {"no_energy_created"},
    "broken_contact_through": {"no_penetration"},
}


def check(sph2d, path, *args, timeout=120):
    return subprocess.run([sph2d, "check-plugin", str(path), *args], capture_output=True, text=True,
                          timeout=timeout)


def rows(stdout):
    table = list(csv.reader(io.StringIO(stdout)))
    assert table and table[0] == HEADER, stdout[:200]
    return [dict(zip(HEADER, r)) for r in table[1:]]


def check_lines(stderr):
    return [line for line in stderr.splitlines() if line.startswith("check: ")]


@pytest.fixture(scope="session")
def fixture_dir(build_dir):
    d = build_dir / "tests" / "plugins"
    missing = [n for n in [*BROKEN, "broken_kernel_crash", "broken_kernel_hang", "broken_eos_create",
                           "good_laminar", "good_stress", "good_box", "bad_major",
                           "old_abi_1_2"]
               if not (d / f"{n}.so").exists()]
    if missing:
        pytest.fail(f"fixtures {missing} are missing from {d}: make build/tests/plugins/NAME.so")
    return d


def assert_all_pass(r, kind):
    assert r.returncode == 0, r.stdout + r.stderr
    table = rows(r.stdout)
    assert [t["check"] for t in table] == CHECKS[kind]
    started = check_lines(r.stderr)
    for t in table:
        assert t["kind"] == kind
        if t["passed"] == "":  # not applicable: says so, and was never counted as a pass
            assert t["detail"].startswith("not applicable") and t["value"] == "", t
            continue
        assert t["passed"] == "1", t
        assert float(t["value"]) == float(t["value"])  # a number, not NaN
        assert f"check: {t['id']} {t['check']}" in started  # announced before it ran
    return table


@pytest.mark.parametrize("name,args", STOCK, ids=[f"{n}{'+' if a else ''}{i}" for i, (n, a) in enumerate(STOCK)])
def test_stock_plugin_passes_every_check(sph2d, build_dir, name, args):
    kind = name.split("-")[0]
    table = assert_all_pass(check(sph2d, build_dir / "plugins" / f"{name}.so", *args), kind)
    if kind == "eos":
        assert all(t["passed"] == "1" for t in table)  # tait provides sph2d.eos.internal_energy/1
    if kind == "rheology":
        viscosity = next(t for t in table if t["check"] == "viscosity")
        assert viscosity["passed"] == ""  # an artificial viscosity announces no nu


@pytest.mark.parametrize("name", ["good_laminar", "good_stress"])
def test_correct_viscous_laws_pass_the_viscosity_check(sph2d, fixture_dir, name):
    table = assert_all_pass(check(sph2d, fixture_dir / f"{name}.so"), "rheology")
    viscosity = next(t for t in table if t["check"] == "viscosity")
    assert viscosity["passed"] == "1" and float(viscosity["value"]) < 0.05


@pytest.mark.parametrize("name", sorted(BROKEN))
def test_broken_fixture_fails_exactly_its_checks(sph2d, fixture_dir, name):
    r = check(sph2d, fixture_dir / f"{name}.so")
    assert r.returncode == 4, r.stdout + r.stderr
    table = rows(r.stdout)
    failed = {t["check"] for t in table if t["passed"] == "0"}
    assert failed == BROKEN[name], r.stdout
    for t in table:
        if t["check"] in failed:
            assert not float(t["value"]) <= float(t["tolerance"]) or t["check"] == "monotone"
            assert f"'{t['id']}' failed {t['check']}" in r.stderr
    if name == "broken_eos_nan":  # the detail says what the plugin returned
        assert all("nan" in t["detail"] for t in table if t["check"] in failed)
    if name == "broken_kernel_jump":
        assert "w jumps at q = 1" in next(t for t in table if t["check"] == "gradient")["detail"]


def test_quiet_keeps_the_check_lines(sph2d, fixture_dir):
    r = check(sph2d, fixture_dir / "broken_eos_sound.so", "--quiet")
    assert r.returncode == 4
    assert "failed" not in r.stderr
    assert check_lines(r.stderr) == [f"check: eos_sound {c}" for c in CHECKS["eos"]]


def test_a_crash_is_named_by_the_last_check_line(sph2d, fixture_dir):
    r = check(sph2d, fixture_dir / "broken_kernel_crash.so")
    assert r.returncode == -signal.SIGSEGV, r.stderr
    assert check_lines(r.stderr)[-1] == "check: kernel_crash compact_support"
    done = rows(r.stdout)  # the rows before it were flushed as they finished
    assert [t["check"] for t in done] == ["support", "normalisation"]
    assert all(t["passed"] == "1" for t in done)


def test_a_hang_is_named_by_the_last_check_line(sph2d, fixture_dir, tmp_path):
    out, err = tmp_path / "out.csv", tmp_path / "err.txt"
    with open(out, "w") as fo, open(err, "w") as fe:
        p = subprocess.Popen([sph2d, "check-plugin", str(fixture_dir / "broken_kernel_hang.so")],
                             stdout=fo, stderr=fe)
        with pytest.raises(subprocess.TimeoutExpired):
            p.wait(timeout=5)
        p.kill()
        p.wait()
    assert check_lines(err.read_text())[-1] == "check: kernel_hang positivity"
    assert [t["check"] for t in rows(out.read_text())] == ["support", "normalisation", "compact_support",
                                                          "gradient"]


def test_a_failed_create_exits_2_with_the_plugins_message(sph2d, fixture_dir):
    r = check(sph2d, fixture_dir / "broken_eos_create.so")
    assert r.returncode == 2
    assert "create() failed" in r.stderr and "deliberate failure in create()" in r.stderr
    assert r.stdout == ""


def test_a_refused_object_exits_2_with_the_loaders_reason(sph2d, fixture_dir, tmp_path):
    r = check(sph2d, fixture_dir / "bad_major.so")
    assert r.returncode == 2
    assert "refused: built for ABI 3.0, this host speaks ABI 2." in r.stderr
    assert r.stdout == ""
    r = check(sph2d, fixture_dir / "old_abi_1_2.so")  # built for ABI 1.2: named, with the way out
    assert r.returncode == 2
    assert "refused: built for plugin ABI 1.2" in r.stderr and "rebuild it against plugin.h 2.0" in r.stderr
    assert r.stdout == ""
    r = check(sph2d, tmp_path / "missing.so")
    assert r.returncode == 2 and "no such file" in r.stderr


def test_every_plugin_of_an_object_or_the_one_of_id(sph2d, fixture_dir):
    # good_box.so holds two box kernels; box2 reads a parameter it does not declare, so its
    # create() fails after box's rows
    r = check(sph2d, fixture_dir / "good_box.so")
    assert r.returncode == 2 and "(kernel 'box2')" in r.stderr and "create() failed" in r.stderr
    assert {t["id"] for t in rows(r.stdout)} == {"box"}
    r = check(sph2d, fixture_dir / "good_box.so", "--id", "box")
    assert {t["id"] for t in rows(r.stdout)} == {"box"}
    # a box kernel (w = 1/pi inside q = 1, its support): its lattice sums are far from 1
    assert r.returncode == 4
    assert {t["check"] for t in rows(r.stdout) if t["passed"] == "0"} == {"partition_of_unity", "gradient_moment"}
    r = check(sph2d, fixture_dir / "good_box.so", "--id", "nope")
    assert r.returncode == 2 and "holds no plugin 'nope' (it holds: box box2)" in r.stderr


def test_set_reaches_the_plugin(sph2d, build_dir):
    tait = build_dir / "plugins" / "eos-tait.so"
    table = rows(check(sph2d, tait, "--set", "c0=20", "--set", "p0=1000").stdout)
    background = next(t for t in table if t["check"] == "background_pressure")
    assert "want 1000 Pa (its parameter p0)" in background["detail"]
    # the penalty law, undamped and 10 times softer than the case's: the disc sinks into the wall
    soft = rows(check(sph2d, build_dir / "plugins" / "contact-penalty.so", "--set", "stiffness=1e5").stdout)
    assert next(t for t in soft if t["check"] == "no_penetration")["passed"] == "0"


@pytest.mark.parametrize("args,message", [
    (["--set", "c0"], "--set wants NAME=VALUE"),
    (["--set", "c0=fast"], "--set c0=fast: not a number"),
    (["--set", "c0=20", "--set", "zeta=1"], "--set zeta: no plugin checked declares that parameter"),
    (["--set", "c0=-1"], "parameter 'c0' = -1"),
    ([], "parameter 'c0': missing, a required parameter of eos 'tait'"),
    (["--bogus"], "unknown option"),
])
def test_bad_input_exits_2(sph2d, build_dir, args, message):
    r = check(sph2d, build_dir / "plugins" / "eos-tait.so", *args)
    assert r.returncode == 2
    assert message in r.stderr


def test_help_and_exit_codes_are_documented(sph2d):
    r = subprocess.run([sph2d, "check-plugin", "--help"], capture_output=True, text=True)
    assert r.returncode == 0 and "usage: sph2d check-plugin PATH.so" in r.stdout
    assert "4 a conformance check failed" in r.stdout
    r = subprocess.run([sph2d, "--help"], capture_output=True, text=True)
    assert "check-plugin PATH.so" in r.stdout and "4 a conformance check" in r.stdout
