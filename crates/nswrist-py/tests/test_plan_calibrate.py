"""plan() and calibrate() against `nswrist plan` and `nswrist calibrate`; the package
ships its type stub."""

import csv
import importlib.resources
import json

import numpy as np
import pytest

import nswrist
from conftest import run_cli


def test_plan_equals_cli(cli, tmp_path):
    run_cli(cli, "plan", "--from", "0,0,0", "--to", "0.3,-0.2,0.1", "--time", "3", "--out", str(tmp_path), "--json")
    got = nswrist.plan([0, 0, 0], [0.3, -0.2, 0.1], time=3.0)
    with open(tmp_path / "plan.csv", newline="") as f:
        rows = list(csv.reader(f))
    header, body = rows[0], rows[1:]
    assert list(got["columns"]) == header
    for j, name in enumerate(header):
        want = np.array([float(r[j]) for r in body])
        assert got["columns"][name].tobytes() == want.tobytes(), name
    summary = json.loads((tmp_path / "plan.json").read_text())
    for key, value in got.items():
        if key != "columns":
            assert value == summary[key], key


def miscalibrated_geometry(tmp_path):
    text = (
        "base_joints = [[0.1444, 0.1394, -0.3021], [0.1391, -0.1437, -0.2985]]\n"
        "platform_joints = [[0.1081, 0.1047, 0.0512], [0.1049, -0.1076, 0.0489]]\n"
        "length_offsets = [0.001, -0.0007]\n"
    )
    path = tmp_path / "built.toml"
    path.write_text(text)
    return nswrist.Geometry.from_toml(path)


def test_calibrate_equals_cli(cli, tmp_path):
    built = miscalibrated_geometry(tmp_path)
    rng = np.random.default_rng(11)
    poses = rng.uniform(-0.6, 0.6, size=(40, 3))
    readings = nswrist.ik(poses, geometry=built) - built.length_offsets
    data = tmp_path / "poses.csv"
    with open(data, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["alpha", "beta", "gamma", "d1", "d2"])
        for q, d in zip(poses, readings):
            w.writerow([repr(float(x)) for x in (*q, *d)])
    want = json.loads(run_cli(cli, "calibrate", "--data", str(data), "--json").stdout)
    got = nswrist.calibrate(poses, readings)
    fitted = got.pop("geometry")
    assert got == want
    assert got["identified"] is True
    assert np.allclose(fitted.base_joints, built.base_joints, atol=1e-9)
    assert np.allclose(fitted.length_offsets, built.length_offsets, atol=1e-9)


def test_stub_and_marker_are_installed():
    files = importlib.resources.files("nswrist")
    assert (files / "py.typed").is_file()
    stub = (files / "__init__.pyi").read_text()
    for name in nswrist.__all__:
        assert name in stub, name
