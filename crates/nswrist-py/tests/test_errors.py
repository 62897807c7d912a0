"""Every error path raises ValueError (RuntimeError for a failed check), with the CLI's
one-line message where the CLI has the same input."""

import numpy as np
import pytest

import nswrist
from conftest import cli_error


@pytest.mark.parametrize(
    "python_call, cli_args",
    [
        (lambda: nswrist.simulate("nope"), ["simulate", "--scenario", "nope"]),
        (lambda: nswrist.simulate("missing/dir.toml"), ["simulate", "--scenario", "missing/dir.toml"]),
        (
            lambda: nswrist.Geometry.from_toml("/nonexistent/g.toml"),
            ["ik", "--euler", "0,0,0", "--geometry", "/nonexistent/g.toml"],
        ),
        (
            lambda: nswrist.plan([0, 0, 0], [0.1, 0, 0]),
            ["plan", "--from", "0,0,0", "--to", "0.1,0,0", "--objective", "energy"],
        ),
        (
            lambda: nswrist.plan([0, 0, 0], [0.1, 0, 0], time=-2.0),
            ["plan", "--from", "0,0,0", "--to", "0.1,0,0", "--time", "-2"],
        ),
        (
            lambda: nswrist.plan([0, 0, 0], [0.1, 0, 0], time=2.0, v1_max=-1.0),
            ["plan", "--from", "0,0,0", "--to", "0.1,0,0", "--time", "2", "--v1-max", "-1"],
        ),
        (
            lambda: nswrist.validate(samples=10, shard=(3, 2), quick=True),
            ["validate", "--samples", "10", "--shard", "3/2", "--quick"],
        ),
    ],
)
def test_same_message_as_cli(cli, python_call, cli_args):
    with pytest.raises(ValueError) as e:
        python_call()
    assert str(e.value) == cli_error(cli, *cli_args)
    assert "\n" not in str(e.value)


@pytest.mark.parametrize(
    "python_call, cli_args, python_origin",
    [
        (
            lambda: nswrist.simulate("paper-smc", sample_time=-1.0),
            ["simulate", "--set", "sample_time=-1.0"],
            "sample_time=-1.0",
        ),
        (
            lambda: nswrist.simulate("paper-smc", controller__c=True),
            ["simulate", "--set", "controller.c=true"],
            "controller__c=True",
        ),
        (
            lambda: nswrist.simulate("paper-smc", controller__k1=-1),
            ["simulate", "--set", "controller.k1=-1"],
            "controller__k1=-1",
        ),
        (
            lambda: nswrist.simulate("paper-smc", {"controller.c": 2.0}),
            ["simulate", "--set", "controller.c=2.0"],
            "overrides['controller.c']=2.0",
        ),
        (
            lambda: nswrist.simulate("paper-smc", no_such_key=1),
            ["simulate", "--set", "no_such_key=1"],
            "no_such_key=1",
        ),
    ],
)
def test_an_override_is_named_as_python_wrote_it(cli, python_call, cli_args, python_origin):
    # The CLI's message with its `--set KEY=VALUE` replaced by the keyword (or the
    # overrides entry) and the Python value.
    with pytest.raises(ValueError) as e:
        python_call()
    cli_message = cli_error(cli, *cli_args)
    origin = "--set " + cli_args[-1]
    assert cli_message.startswith(origin + ":"), cli_message
    assert str(e.value) == python_origin + cli_message[len(origin):]
    assert "--set" not in str(e.value)


def test_scenario_file_errors_name_the_line(cli, tmp_path):
    text = nswrist.simulate("paper-smc", duration=1.0).scenario
    bad = tmp_path / "bad.toml"
    bad.write_text(text.replace("sample_time = 0.001", "sample_time = -0.001"))
    with pytest.raises(ValueError) as e:
        nswrist.simulate(bad)
    assert str(e.value) == cli_error(cli, "simulate", "--scenario", str(bad))
    assert f"{bad}:" in str(e.value)


@pytest.mark.parametrize(
    "call, words",
    [
        (lambda: nswrist.ik(np.zeros((4, 2))), "euler: expected shape (3,) or (n, 3), got (4, 2)"),
        (lambda: nswrist.ik([[0, 0, 0], [0, np.nan, 0]]), "euler[1]: NaN is not a finite number"),
        (lambda: nswrist.ik([0, 2.0, 0]), "euler: beta = 2 is outside |beta| < pi/2"),
        (lambda: nswrist.jacobian([[0, 1.6, 0]]), "euler[0]: beta = 1.6 is outside"),
        (lambda: nswrist.from_chain([0, 1.5, 0]), "z"),
        (lambda: nswrist.to_chain([0, np.inf, 0]), "euler"),
        (lambda: nswrist.Estimator([0, 0, 0], method="euler"), "method"),
        (lambda: nswrist.Estimator([[0, 0, 0]]), "initial: expected one orientation"),
        (lambda: nswrist.Estimator([0, 0, 0]).update([10.0, 10.0]), "readings: forward kinematics failed"),
        (lambda: nswrist.Estimator([0, 0, 0]).track([[0.3, 0.3], [np.nan, 1]]), "readings[0]: forward kinematics failed"),
        (lambda: nswrist.simulate(42), "scenario: a int is not a name, a path or a dict"),
        (lambda: nswrist.simulate({"name": "x", "duration": "long"}), "duration"),
        (lambda: nswrist.simulate("paper-smc", duration=object()), "duration: a object is not a scenario value"),
        (lambda: nswrist.plan([0, 0, 0], [0.1, 0, 0], time=1.0, objective="fast"), "objective: `fast`"),
        (lambda: nswrist.plan([0, 0, 0], [0.1, 0, 0], time=1.0, stroke=(0.2, 0.5)), "go together"),
        (lambda: nswrist.calibrate(np.zeros((3, 3)), np.zeros((2, 2))), "3 poses but 2 pairs"),
        (lambda: nswrist.calibrate(np.zeros((3, 3)), np.zeros((3, 2)), max_std=0.0), "--max-std"),
        (lambda: nswrist.validate(samples=0), "samples"),
        (lambda: nswrist.validate(samples=5, shard=(0, 0)), "shard"),
        (lambda: nswrist.validate(samples=5, scenario="nope"), "no built-in scenario `nope`"),
        (lambda: nswrist.merge([]), "at least one partial"),
        (lambda: nswrist.merge([{"seed": 1}]), "partials[0]: not a partial validation result"),
    ],
)
def test_value_errors(call, words):
    with pytest.raises(ValueError) as e:
        call()
    assert words in str(e.value)
    assert "\n" not in str(e.value)


def test_estimator_keeps_last_good_estimate():
    est = nswrist.Estimator([0.1, 0.0, 0.0])
    before = est.euler.copy()
    with pytest.raises(ValueError):
        est.update([10.0, 10.0])
    assert est.euler.tobytes() == before.tobytes()


def test_merge_refuses_missing_shard():
    part = nswrist.validate(samples=3, seed=2, shard=(0, 2), quick=True)
    with pytest.raises(ValueError) as e:
        nswrist.merge([part])
    assert "every shard 0..2 is needed" in str(e.value)


def test_unidentifiable_calibration_is_refused():
    # Ten copies of one pose cannot identify 14 parameters: a failed check, RuntimeError
    # like the CLI's exit code 1.
    q = np.array([[0.1, 0.1, 0.0]] * 10)
    d = nswrist.ik(q)
    with pytest.raises(RuntimeError) as e:
        nswrist.calibrate(q, d)
    assert "\n" not in str(e.value)


def test_too_few_poses_is_bad_input():
    q = np.array([[0.1, 0.1, 0.0]] * 3)
    with pytest.raises(ValueError) as e:
        nswrist.calibrate(q, nswrist.ik(q))
    assert str(e.value) == "3 measured poses are too few: the 14 parameters need at least 8"
