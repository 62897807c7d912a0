"""The FMU of `nswrist fmu` (crate nswrist-fmu), simulated by FMPy (a client no one on this
project wrote).

Run by .ci/suites.d/ffi.sh with pytest; NSWRIST is the nswrist binary and NSWRIST_OUT a
scratch folder. Each test writes its FMU and the reference trace with the CLI.
"""

import csv
import os
import subprocess
from pathlib import Path

import pytest
from fmpy import read_model_description, simulate_fmu
from fmpy.validation import validate_fmu

NSWRIST = os.environ.get("NSWRIST", "target/release/nswrist")
OUT = Path(os.environ.get("NSWRIST_OUT", "target/ffi/fmpy"))
OUTPUTS = ["alpha", "beta", "gamma", "d1", "d2", "v1", "v2", "stage"]
# The robot cycle's fault flags and the estimator's uncertainty.
FAULT_OUTPUTS = ["reading_missing", "outlier_rejected", "estimate_lost", "prediction_only", "uncertainty"]
ANGLES = ["alpha", "beta", "gamma"]


# robot-smc under each chattering-free law: a scenario file written from the built-in.
ROBOT_KINDS = {"robot-implicit-smc": "implicit-smc", "robot-super-twisting-smc": "super-twisting-smc"}
# robot-smc with the predictive estimator (sensor.fk), written the same way.
ROBOT_PREDICTIVE = "robot-predictive"


def scenario_arg(scenario):
    """A built-in name, or for ROBOT_KINDS and ROBOT_PREDICTIVE the file of robot-smc with
    that kind or estimator."""
    if scenario not in ROBOT_KINDS and scenario != ROBOT_PREDICTIVE:
        return scenario
    path = OUT / f"{scenario}.toml"
    if not path.exists():
        OUT.mkdir(parents=True, exist_ok=True)
        text = subprocess.run(
            [NSWRIST, "scenarios", "--show", "robot-smc"], check=True, capture_output=True, text=True
        ).stdout
        text = text.replace('name = "robot-smc"', f'name = "{scenario}"')
        if scenario == ROBOT_PREDICTIVE:
            assert 'fk = "magnus"' in text
            text = text.replace('fk = "magnus"', 'fk = "predictive"')
        else:
            assert 'kind = "hierarchical-smc"' in text
            text = text.replace('kind = "hierarchical-smc"', f'kind = "{ROBOT_KINDS[scenario]}"')
        path.write_text(text)
    return str(path)


def fmu_of(scenario):
    path = OUT / f"{scenario}.fmu"
    if not path.exists():
        OUT.mkdir(parents=True, exist_ok=True)
        subprocess.run([NSWRIST, "fmu", "--scenario", scenario_arg(scenario), "--out", str(path)], check=True)
    return path


def trace_of(scenario, *sets):
    folder = OUT / ("-".join([scenario, *sets]).replace("=", "_") + "-trace")
    cmd = [NSWRIST, "simulate", "--scenario", scenario_arg(scenario), "--out", str(folder)]
    for s in sets:
        cmd += ["--set", s]
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)
    with open(folder / "trace.csv", newline="") as f:
        return list(csv.DictReader(f))


def simulate(fmu, outputs=OUTPUTS, **kwargs):
    """simulate_fmu with a communication step of the FMU's sample time (its stepSize)."""
    ts = float(read_model_description(str(fmu)).defaultExperiment.stepSize)
    return simulate_fmu(str(fmu), output=outputs, output_interval=ts, **kwargs)


def worst_difference(result, rows, names):
    assert len(result) == len(rows), (len(result), len(rows))
    worst = 0.0
    for sample, row in zip(result, rows):
        assert float(row["t"]) == pytest.approx(sample["time"], abs=1e-9)
        for n in names:
            worst = max(worst, abs(sample[n] - float(row.get(n) or 0.0)))
    return worst


CHATTER_FREE = ["paper-implicit-smc", "paper-super-twisting", *ROBOT_KINDS]


@pytest.mark.parametrize(
    "scenario", ["robot-smc", "paper-smc", "robot-plan-track", "paper-discontinuous", *CHATTER_FREE, ROBOT_PREDICTIVE]
)
def test_validate_fmu_finds_no_problem(scenario):
    assert validate_fmu(str(fmu_of(scenario))) == []


def test_model_description_has_the_parameters_and_outputs():
    md = read_model_description(str(fmu_of("robot-smc")))
    by_name = {v.name: v for v in md.modelVariables}
    for n in OUTPUTS:
        assert by_name[n].causality == "output"
    for n in ["controller.k1", "controller.k4", "controller.epsilon", "goal.alpha", "disturbance.amplitude"]:
        assert by_name[n].causality == "parameter"
    assert float(by_name["controller.k1"].start) == 20.0
    assert md.defaultExperiment.stepSize == "0.001"


# The hierarchical sliding mode on both plants, and beyond it the tracking law (with its
# plan) on the robot, the sigma-process law on the chain, and the two chattering-free laws
# on both plants.
@pytest.mark.parametrize(
    "scenario", ["robot-smc", "paper-smc", "robot-plan-track", "paper-discontinuous", *CHATTER_FREE]
)
def test_simulate_fmu_gives_the_states_of_nswrist_simulate(scenario):
    result = simulate(fmu_of(scenario))
    rows = trace_of(scenario)
    assert worst_difference(result, rows, ANGLES) <= 1e-12
    assert worst_difference(result, rows, ["v1", "v2"]) <= 1e-12
    if scenario.startswith("robot-"):
        assert worst_difference(result, rows, ["d1", "d2"]) <= 1e-12
    assert [int(s["stage"]) for s in result] == [int(r.get("stage") or 0) for r in rows]
    if scenario.endswith("-smc") or scenario in CHATTER_FREE:
        # The run goes through the four stages of the Theorem.
        assert max(int(s["stage"]) for s in result) == 4


def test_a_changed_tracking_gain_changes_the_run_as_set_does():
    fmu = fmu_of("robot-plan-track")
    md = read_model_description(str(fmu))
    names = {v.name for v in md.modelVariables}
    assert {"controller.k2", "controller.ki", "controller.integral_limit"} <= names
    changed = simulate(fmu, start_values={"controller.k2": 40.0})
    rows = trace_of("robot-plan-track", "controller.k2=40")
    assert worst_difference(changed, rows, ANGLES + ["v1", "v2", "d1", "d2"]) <= 1e-12


def test_a_changed_gain_changes_the_run_as_set_does():
    fmu = fmu_of("robot-smc")
    changed = simulate(fmu, start_values={"controller.k1": 30.0})
    rows = trace_of("robot-smc", "controller.k1=30")
    assert worst_difference(changed, rows, ANGLES + ["v1", "v2", "d1", "d2"]) <= 1e-12
    default = simulate(fmu)
    assert worst_difference(changed, [{"t": s["time"], **{n: s[n] for n in ANGLES}} for s in default], ANGLES) > 1e-3


def test_a_changed_goal_and_disturbance_change_the_run_as_set_does():
    changed = simulate(
        fmu_of("robot-smc"),
        start_values={"goal.gamma": 0.05, "disturbance.amplitude": 0.1},
    )
    rows = trace_of("robot-smc", "goal.euler=[0.0, 0.0, 0.05]", "disturbance.amplitude=0.1")
    assert worst_difference(changed, rows, ANGLES) <= 1e-12
    assert abs(changed[-1]["gamma"] - 0.05) < 1e-2


def test_a_changed_disturbance_bound_changes_the_super_twisting_run_as_set_does():
    fmu = fmu_of("paper-super-twisting")
    names = {v.name for v in read_model_description(str(fmu)).modelVariables}
    assert {"controller.disturbance_bound", "controller.disturbance_rate_bound"} <= names
    changed = simulate(fmu, start_values={"controller.disturbance_rate_bound": 0.6})
    rows = trace_of("paper-super-twisting", "controller.disturbance_rate_bound=0.6")
    assert worst_difference(changed, rows, ANGLES + ["v1", "v2"]) <= 1e-12
    default = simulate(fmu)
    assert worst_difference(changed, [{"t": s["time"], **{n: s[n] for n in ANGLES}} for s in default], ANGLES) > 1e-6
    with pytest.raises(Exception):
        simulate(fmu, start_values={"controller.disturbance_bound": 5.0})


def test_a_bad_gain_is_refused_at_initialization():
    with pytest.raises(Exception):
        simulate(fmu_of("robot-smc"), start_values={"controller.k3": -1.0})


def test_the_fault_flags_are_outputs_and_the_new_keys_parameters():
    md = read_model_description(str(fmu_of(ROBOT_PREDICTIVE)))
    by_name = {v.name: v for v in md.modelVariables}
    types = {"reading_missing": "Boolean", "outlier_rejected": "Boolean", "estimate_lost": "Boolean",
             "prediction_only": "Integer", "uncertainty": "Real"}
    for name, kind in types.items():
        assert by_name[name].causality == "output", name
        assert by_name[name].type == kind, name
    parameters = {"actuator.lag": ("Real", 0.0), "actuator.rate_limit": ("Real", 0.0), "actuator.delay": ("Integer", 0),
                  "sensor.delay": ("Integer", 0), "sensor.dropout": ("Real", 0.0), "sensor.dropout_burst": ("Integer", 1),
                  "sensor.outlier_rate": ("Real", 0.0), "estimator.lost_bound": ("Real", 0.05),
                  "estimator.gate": ("Real", 13.8), "estimator.max_rejections": ("Integer", 3)}
    for name, (kind, start) in parameters.items():
        v = by_name[name]
        assert (v.causality, v.type) == ("parameter", kind), name
        assert float(v.start) == start, (name, v.start)
    # The incremental FK has no estimator parameters; the chain plant no devices.
    assert not any(n.startswith("estimator.") for n in {v.name for v in read_model_description(str(fmu_of("robot-smc"))).modelVariables})
    assert not any(n.startswith(("actuator.", "sensor.")) for n in {v.name for v in read_model_description(str(fmu_of("paper-smc"))).modelVariables})


# Dropouts (a Real and an Integer parameter) and the drives (lag, delay, rate limit) changed
# at instantiation: the run, its flags and the uncertainty are nswrist simulate's with the
# same --set.
def test_dropouts_set_as_parameters_give_the_runs_flags_as_set_does():
    fmu = fmu_of(ROBOT_PREDICTIVE)
    changed = simulate(
        fmu,
        outputs=OUTPUTS + FAULT_OUTPUTS,
        start_values={"sensor.dropout": 0.01, "sensor.dropout_burst": 20, "actuator.lag": 0.0005,
                      "actuator.delay": 1, "actuator.rate_limit": 20.0},
    )
    rows = trace_of(ROBOT_PREDICTIVE, "sensor.dropout=0.01", "sensor.dropout_burst=20", "actuator.lag=0.0005",
                    "actuator.delay=1", "actuator.rate_limit=20.0")
    assert worst_difference(changed, rows, ANGLES + ["v1", "v2", "d1", "d2", "uncertainty"]) <= 1e-12
    for name in ["reading_missing", "outlier_rejected", "estimate_lost", "prediction_only"]:
        assert [int(s[name]) for s in changed] == [int(r[name]) for r in rows], name
    missing = sum(int(s["reading_missing"]) for s in changed)
    assert missing > 0
    assert max(int(s["prediction_only"]) for s in changed) > 1
    # The dropouts changed the run: without them no reading is missing.
    default = simulate(fmu, outputs=OUTPUTS + FAULT_OUTPUTS)
    assert sum(int(s["reading_missing"]) for s in default) == 0
    # And it converges through them, inside robot-smc's band of 1e-2 rad.
    assert max(abs(changed[-1][n]) for n in ANGLES) < 1e-2


# A limb stuck for 50 ms with the drive-fault guard set as parameters: the FMU's
# drive_fault and failed_limb are nswrist simulate's with the same --set, and the guard
# held the drives for the stuck time.
def test_the_drive_guard_is_a_parameter_and_its_flags_outputs():
    md = read_model_description(str(fmu_of("robot-smc")))
    by_name = {v.name: v for v in md.modelVariables}
    assert (by_name["drive_fault"].causality, by_name["drive_fault"].type) == ("output", "Boolean")
    assert (by_name["failed_limb"].causality, by_name["failed_limb"].type) == ("output", "Integer")
    assert (by_name["actuator.guard"].type, float(by_name["actuator.guard"].start)) == ("Real", 0.0)
    assert (by_name["actuator.guard_after"].type, int(by_name["actuator.guard_after"].start)) == ("Integer", 2)
    sets = ["actuator.guard=1e-05", "fault.stuck_limb=1", "fault.stuck_from=0.5", "fault.stuck_until=0.55"]
    path = OUT / "robot-stuck.toml"
    text = subprocess.run([NSWRIST, "scenarios", "--show", "robot-smc"], check=True, capture_output=True, text=True).stdout
    text = text.replace("stuck_limb = 0", "stuck_limb = 1").replace("stuck_from = 0.0", "stuck_from = 0.5")
    text = text.replace("stuck_until = 0.0", "stuck_until = 0.55")
    path.write_text(text)
    fmu = OUT / "robot-stuck.fmu"
    subprocess.run([NSWRIST, "fmu", "--scenario", str(path), "--out", str(fmu)], check=True)
    got = simulate(fmu, outputs=OUTPUTS + ["drive_fault", "failed_limb"], start_values={"actuator.guard": 1e-5}, stop_time=1.0)
    rows = trace_of("robot-smc", *sets)
    assert [int(s["drive_fault"]) for s in got] == [int(r["drive_fault"]) for r in rows[: len(got)]]
    assert [int(s["failed_limb"]) for s in got] == [int(r["failed_limb"]) for r in rows[: len(got)]]
    held = sum(int(s["drive_fault"]) for s in got)
    assert 47 <= held <= 50, held
    assert {int(s["failed_limb"]) for s in got if s["drive_fault"]} == {1}


def test_a_bad_new_parameter_is_refused_at_initialization():
    with pytest.raises(Exception):
        simulate(fmu_of(ROBOT_PREDICTIVE), start_values={"actuator.delay": 99})
    with pytest.raises(Exception):
        simulate(fmu_of(ROBOT_PREDICTIVE), start_values={"estimator.lost_bound": 2.0})
