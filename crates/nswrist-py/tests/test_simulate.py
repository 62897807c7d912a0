"""simulate() against the CLI's trace.csv, summary.json and scenario.toml."""

import csv
import json
import pathlib
import tomllib

import numpy as np
import pytest

import nswrist
from conftest import run_cli


def read_trace(path: pathlib.Path):
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    header, body = rows[0], rows[1:]
    return header, {name: [r[j] for r in body] for j, name in enumerate(header)}


# The estimator's fault flags among trace.csv's columns (0 or 1 there, bools here).
FLAGS = ("reading_missing", "outlier_rejected", "estimate_lost", "drive_fault")

# robot-smc with the predictive estimator through dropouts (bursts up to 20 samples) and
# single outliers of 1 mm, on drives with a lag, a delay and a rate limit.
PREDICTIVE_DROPOUTS = {
    "sensor.fk": "predictive",
    "sensor.dropout": 0.01,
    "sensor.dropout_burst": 20,
    "duration": 8.0,
}
IMPERFECT_ROBOT = {
    **PREDICTIVE_DROPOUTS,
    "sensor.outlier_rate": 0.001,
    "sensor.outlier_size": 1e-3,
    "actuator.lag": 0.0005,
    "actuator.delay": 1,
    "actuator.rate_limit": 20.0,
}

# limb 1 stuck for 50 ms under the drive-fault guard.
STUCK_UNDER_GUARD = {
    "fault.stuck_limb": 1,
    "fault.stuck_from": 0.5,
    "fault.stuck_until": 0.55,
    "actuator.guard": 1e-5,
    "duration": 2.0,
}


def assert_same_trace(run: nswrist.Run, out: pathlib.Path):
    header, columns = read_trace(out / "trace.csv")
    assert list(run.trace) == header
    for name in header:
        got = run.trace[name]
        if name in ("stage", "prediction_only", "failed_limb"):
            assert got.dtype == np.int64
            want = np.array([int(x) for x in columns[name]], dtype=np.int64)
        elif name in FLAGS:
            assert got.dtype == np.bool_
            assert set(columns[name]) <= {"0", "1"}, name
            want = np.array([x == "1" for x in columns[name]], dtype=np.bool_)
        else:
            assert got.dtype == np.float64
            # float() of the shortest round-trip text is the exact f64 the CLI printed.
            want = np.array([float(x) for x in columns[name]], dtype=np.float64)
        assert got.shape == want.shape, name
        assert got.tobytes() == want.tobytes(), f"column {name} differs"


@pytest.mark.parametrize(
    "scenario, sets",
    [
        ("paper-smc", {}),
        ("robot-smc", {}),
        ("multi-pass-smc", {"duration": 5.0}),
        ("paper-smc", {"controller.z2_star": "auto", "duration": 4}),
        ("paper-implicit-smc", {}),
        ("paper-super-twisting", {}),
        ("robot-smc", {"controller.kind": "implicit-smc", "duration": 8}),
        ("robot-smc", {"controller.kind": "super-twisting-smc", "duration": 8}),
        ("robot-smc", PREDICTIVE_DROPOUTS),
        ("robot-smc", IMPERFECT_ROBOT),
        ("robot-smc", STUCK_UNDER_GUARD),
    ],
)
def test_simulate_equals_cli_bit_for_bit(cli, tmp_path, scenario, sets):
    args = ["simulate", "--scenario", scenario, "--out", str(tmp_path)]
    for k, v in sets.items():
        args += ["--set", f"{k}={v}"]
    run_cli(cli, *args)
    run = nswrist.simulate(scenario, sets)
    assert_same_trace(run, tmp_path)
    assert run.summary == json.loads((tmp_path / "summary.json").read_text())
    assert run.scenario == (tmp_path / "scenario.toml").read_text()


def test_chattering_free_laws_report_a_smooth_v2():
    # The steady figures of the last 5 s: v2 varies as the disturbance does (about 0.14
    # and 2.7 rad/s per second), where paper-smc's jumps by 2 every sample.
    for name, most in [("paper-implicit-smc", 1.0), ("paper-super-twisting", 88.0)]:
        steady = nswrist.simulate(name).summary["steady"]
        assert steady["from"] == 15.0
        assert steady["variation_v2"] < most, (name, steady)
        assert steady["max_error"] < 2e-3, (name, steady)
    explicit = nswrist.simulate("paper-smc", convergence__steady_window=5.0).summary["steady"]
    assert explicit["variation_v2"] > 1500.0
    assert "steady" not in nswrist.simulate("paper-smc", duration=1.0).summary


def test_keyword_overrides_equal_dict_overrides():
    a = nswrist.simulate("paper-smc", controller__z2_star="auto", duration=3.0)
    b = nswrist.simulate("paper-smc", {"controller.z2_star": "auto", "duration": 3.0})
    assert a.summary == b.summary
    assert a.trace["alpha"].tobytes() == b.trace["alpha"].tobytes()
    assert "z2_star = \"auto\"" in a.scenario


def test_scenario_as_dict_and_as_file(tmp_path):
    text = nswrist.simulate("paper-smc", duration=2.0).scenario
    as_file = tmp_path / "s.toml"
    as_file.write_text(text)
    by_file = nswrist.simulate(as_file)
    by_dict = nswrist.simulate(tomllib.loads(text))
    by_name = nswrist.simulate("paper-smc", duration=2.0)
    for other in (by_file, by_dict):
        assert other.summary == by_name.summary
        for name in by_name.trace:
            assert other.trace[name].tobytes() == by_name.trace[name].tobytes()


def test_to_pandas():
    import pandas
    run = nswrist.simulate("paper-smc", duration=1.0)
    frame = run.to_pandas()
    assert isinstance(frame, pandas.DataFrame)
    assert list(frame.columns) == list(run.trace)
    assert len(frame) == len(run.trace["t"]) == 1001
    assert frame["beta"].to_numpy().tobytes() == run.trace["beta"].tobytes()


def test_scenarios_lists_builtins():
    names = nswrist.scenarios()
    assert "paper-smc" in names and "robot-smc" in names


# The files of `nswrist simulate --out DIR`; none holds a time stamp, so every byte is
# compared.
@pytest.mark.parametrize(
    "scenario, sets, rate",
    [
        ("paper-smc", {"duration": 6}, None),
        ("robot-smc", {"duration": 4}, 100.0),
        ("plan-track", {"duration": 3}, None),
        ("plan-track", {"duration": 3, "mode": "continuous"}, 250),
        ("robot-smc", {**IMPERFECT_ROBOT, "duration": 3}, None),
        ("robot-smc", STUCK_UNDER_GUARD, None),
    ],
)
def test_written_files_equal_the_clis_bytes(cli, tmp_path, scenario, sets, rate):
    args = ["simulate", "--scenario", scenario, "--out", str(tmp_path / "cli")]
    for k, v in sets.items():
        args += ["--set", f"{k}={v}"]
    if rate is not None:
        args += ["--trace-rate", str(rate)]
    run_cli(cli, *args)
    names = sorted(p.name for p in (tmp_path / "cli").iterdir())
    for must in ("trace.csv", "summary.json", "states.svg", "inputs.svg", "report.html"):
        assert must in names
    assert ("robot.svg" in names) == (scenario == "robot-smc")

    streamed = nswrist.simulate(scenario, sets, out=tmp_path / "streamed", trace_rate=rate)
    written = streamed.write(tmp_path / "written", trace_rate=rate)
    assert sorted(written) == names
    for folder in ("streamed", "written"):
        assert sorted(p.name for p in (tmp_path / folder).iterdir()) == names, folder
        for name in names:
            got = (tmp_path / folder / name).read_bytes()
            want = (tmp_path / "cli" / name).read_bytes()
            assert got == want, f"{folder}/{name} differs from the CLI's"
    # The Run itself keeps every sample whatever the trace rate.
    assert len(streamed.trace["t"]) == streamed.summary["samples"]


def test_write_refuses_unsafe_targets_and_leaves_nothing(tmp_path):
    run = nswrist.simulate("paper-smc", duration=0.5)
    out = tmp_path / "out"
    out.mkdir()
    victim = tmp_path / "victim.txt"
    victim.write_text("keep")
    (out / "summary.json").symlink_to(victim)
    with pytest.raises(ValueError, match="summary.json: it is a symbolic link"):
        run.write(out)
    assert victim.read_text() == "keep"
    assert [p.name for p in out.iterdir()] == ["summary.json"]
    with pytest.raises(ValueError, match="symbolic link"):
        nswrist.simulate("paper-smc", duration=0.5, out=out)
    assert [p.name for p in out.iterdir()] == ["summary.json"]
    with pytest.raises(ValueError, match="trace rate"):
        run.write(tmp_path / "rate", trace_rate=-1.0)
    assert not (tmp_path / "rate").exists()
    # A folder under a regular file cannot be made: OSError, and nothing is made.
    with pytest.raises(OSError):
        run.write(victim / "below")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out", "victim.txt"]


def test_write_checks_the_trace_and_needs_the_runs_record(tmp_path):
    import pickle

    run = nswrist.simulate("paper-smc", duration=0.5)
    copy = pickle.loads(pickle.dumps(run))
    assert copy.summary == run.summary
    assert copy.trace["alpha"].tobytes() == run.trace["alpha"].tobytes()
    with pytest.raises(ValueError, match="not made by simulate"):
        copy.write(tmp_path / "a")
    broken = nswrist.Run(dict(run.trace), run.summary, run.scenario, run._record)
    del broken.trace["v2"]
    with pytest.raises(ValueError, match="`v2` is missing"):
        broken.write(tmp_path / "b")
    broken.trace["v2"] = run.trace["v2"][:-1]
    with pytest.raises(ValueError, match="`v2` has 500 rows"):
        broken.write(tmp_path / "b")
    assert not (tmp_path / "a").exists() and not (tmp_path / "b").exists()


def test_a_run_through_dropouts_reports_its_faults():
    # The keys as keywords, `__` for the dots.
    run = nswrist.simulate(
        "robot-smc",
        sensor__fk="predictive",
        sensor__dropout=0.01,
        sensor__dropout_burst=20,
    )
    t = run.trace
    for name in FLAGS[:3]:
        assert t[name].dtype == np.bool_, name
    # No drive-fault guard: no columns of it.
    assert "drive_fault" not in t and "failed_limb" not in t
    assert t["prediction_only"].dtype == np.int64
    assert t["uncertainty"].dtype == np.float64
    missing = int(t["reading_missing"].sum())
    assert missing > 0
    # Every missing sample is one on the prediction alone, counted from 1 in a burst.
    assert (t["prediction_only"][t["reading_missing"]] >= 1).all()
    assert not t["estimate_lost"].any()
    assert t["uncertainty"].max() < 0.05  # the default estimator.lost_bound
    e = run.summary["estimation"]
    assert e["readings_missing"] == missing
    assert e["longest_prediction_only"] == int(t["prediction_only"].max())
    assert 1 < e["longest_prediction_only"] <= 20 + 3  # a burst, and refusals beside it
    assert e["estimate_lost"] == 0
    assert e["max_uncertainty"] == float(t["uncertainty"].max())
    # It converges through them within the 20 s (at about 8.2 s; robot-smc's band is
    # 1e-2 rad), and the resolved scenario names the new keys.
    assert run.summary["time_to_converge"] is not None, run.summary
    assert 'fk = "predictive"' in run.scenario and "dropout_burst = 20" in run.scenario
    frame = run.to_pandas()
    assert frame["reading_missing"].sum() == missing


def test_the_drive_guard_holds_the_other_limb_while_one_is_stuck():
    run = nswrist.simulate("robot-smc", STUCK_UNDER_GUARD)
    t = run.trace
    held = t["drive_fault"]
    assert t["failed_limb"].dtype == np.int64 and t["drive_residual"].dtype == np.float64
    # Tripped on the second stuck sample, cleared on the first free one.
    assert 47 <= int(held.sum()) <= 50
    assert set(t["failed_limb"][held]) == {1} and not t["failed_limb"][~held].any()
    assert (t["d2_dot"][held] == 0.0).all()
    assert run.summary["drive_fault_time"] == pytest.approx(held.sum() * 1e-3, abs=1e-12)
    assert "drive_fault_time" not in nswrist.simulate("robot-smc", duration=0.1).summary


def test_a_small_lost_bound_loses_the_estimate_and_commands_zero_rates():
    run = nswrist.simulate(
        "robot-smc",
        {"sensor.fk": "predictive", "sensor.dropout": 0.05, "sensor.dropout_burst": 20,
         "estimator.lost_bound": 2e-4, "duration": 2.0},
    )
    t = run.trace
    lost = t["estimate_lost"]
    assert lost.any()
    assert run.summary["estimation"]["estimate_lost"] == int(lost.sum())
    assert (t["uncertainty"][lost] > 2e-4).all()
    assert (t["d1_dot"][lost] == 0.0).all() and (t["d2_dot"][lost] == 0.0).all()
    assert np.isfinite(t["d1_dot"]).all() and np.isfinite(t["d2_dot"]).all()


def test_bad_new_keys_raise_value_error_naming_them():
    with pytest.raises(ValueError, match="estimator.lost_bound"):
        nswrist.simulate("robot-smc", {"sensor.fk": "predictive", "estimator.lost_bound": 2.0})
    with pytest.raises(ValueError, match="sensor.dropout"):
        nswrist.simulate("robot-smc", sensor__dropout=1.5)
    with pytest.raises(ValueError, match="actuator.delay"):
        nswrist.simulate("robot-smc", actuator__delay=99)
