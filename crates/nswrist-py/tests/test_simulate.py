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


def assert_same_trace(run: nswrist.Run, out: pathlib.Path):
    header, columns = read_trace(out / "trace.csv")
    assert list(run.trace) == header
    for name in header:
        got = run.trace[name]
        if name == "stage":
            assert got.dtype == np.int64
            want = np.array([int(x) for x in columns[name]], dtype=np.int64)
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
