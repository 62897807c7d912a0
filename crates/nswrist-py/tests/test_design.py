"""nswrist.workspace and nswrist.design against the CLI, shards against one run, the
Dask and Slurm paths against one run, and bad input."""

import csv
import importlib.util
import json
import os
import subprocess

import numpy as np
import pytest
from distributed import Client, LocalCluster

import nswrist
from conftest import REPO, cli_error, run_cli

GRID = (9, 7, 13)
SMALL_DESIGN = ["--particles", "6", "--iterations", "2", "--polish", "5", "--search-grid", "5,5,7", "--check-grid", "7,7,9"]


def test_workspace_equals_the_cli(cli, tmp_path):
    w = nswrist.workspace(grid=GRID, out=tmp_path / "py")
    run_cli(cli, "workspace", "--grid", ",".join(map(str, GRID)), "--out", str(tmp_path / "cli"))
    assert w["report"] == json.loads((tmp_path / "cli" / "report.json").read_text())
    assert (tmp_path / "py" / "report.json").read_bytes() == (tmp_path / "cli" / "report.json").read_bytes()
    # The same files as the CLI's, byte for byte (map.csv, singular.csv, the page too).
    names = sorted(p.name for p in (tmp_path / "cli").iterdir())
    assert names == sorted(p.name for p in (tmp_path / "py").iterdir())
    assert {"map.csv", "singular.csv", "geometry.toml", "workspace.html", "condition.svg", "speed.svg"} <= set(names)
    for name in names:
        assert (tmp_path / "py" / name).read_bytes() == (tmp_path / "cli" / name).read_bytes(), name
    with open(tmp_path / "cli" / "map.csv") as f:
        rows = list(csv.DictReader(f))
    assert len(rows) == 9 * 7 * 13
    assert w["condition"].shape == (13, 7, 9)
    flat = w["condition"].reshape(-1)
    for k in [0, 17, 400, len(rows) - 1]:
        assert float(rows[k]["condition"]) == flat[k]
        assert [float(rows[k][c]) for c in ("alpha", "beta", "gamma")] == list(w["poses"][k])
    # The report's worst value is the map's largest.
    assert w["report"]["condition"]["max"] == flat.max()


def test_workspace_shards_merge_into_one_run():
    whole = nswrist.workspace(grid=GRID)
    parts = [nswrist.workspace(grid=GRID, shard=(i, 3)) for i in range(3)]
    merged = nswrist.workspace_merge(parts[::-1])
    assert merged["report"] == whole["report"]
    for key in ["condition", "fk_condition", "d1", "speed"]:
        assert np.array_equal(merged[key], whole[key])
    with pytest.raises(ValueError, match="missing shards 2 of 3"):
        nswrist.workspace_merge(parts[:2])
    other = nswrist.workspace(grid=GRID, c=0.9, shard=(2, 3))
    with pytest.raises(ValueError, match="different workspaces"):
        nswrist.workspace_merge(parts[:2] + [other])


def test_random_samples_are_seeded():
    a = nswrist.workspace(samples=200, seed=3)
    b = nswrist.workspace(samples=200, seed=3)
    assert np.array_equal(a["poses"], b["poses"]) and a["condition"].shape == (200,)
    assert not np.array_equal(a["poses"], nswrist.workspace(samples=200, seed=4)["poses"])
    assert np.all(np.abs(a["poses"][:, :2]) <= 1.0)
    assert a["report"]["singular"]["searched"] is False


def test_design_equals_the_cli(cli, tmp_path):
    d = nswrist.design(particles=6, iterations=2, polish=5, search_grid=(5, 5, 7), check_grid=(7, 7, 9), pareto="stroke", pareto_points=2)
    p = run_cli(cli, "design", *SMALL_DESIGN, "--pareto", "stroke", "--pareto-points", "2", "--json", "--out", str(tmp_path), ok=False)
    assert p.returncode in (0, 1), p.stderr
    cli_design = json.loads(p.stdout)
    toml = d.pop("geometry_toml")
    assert d == cli_design
    assert toml in (tmp_path / "designed.toml").read_text()
    # The TOML is a geometry the rest of the package takes.
    (tmp_path / "g.toml").write_text(toml)
    g = nswrist.Geometry.from_toml(tmp_path / "g.toml")
    assert np.allclose(g.base_joints, d["geometry"]["base_joints"], rtol=0, atol=0)
    assert d["solved"] == (p.returncode == 0)
    # The front: both weighted searches, in the order searched, and its figure.
    assert d["pareto"]["figure"] == "stroke"
    assert [q["weight"] for q in d["pareto"]["points"]] == [0.0, 1.0]
    assert (tmp_path / "pareto.svg").read_text().startswith("<svg")


def test_design_is_deterministic_and_its_figures_are_the_workspace_s():
    # 8 particles x 4 iterations: enough for the swarm to beat the default layout it starts
    # from (with 6 x 2 it does not, and every seed returns the polished default).
    kw = dict(particles=8, iterations=4, polish=5, search_grid=(5, 5, 7), check_grid=(7, 7, 9), seed=9)
    a, b = nswrist.design(**kw), nswrist.design(**kw)
    assert a == b
    assert nswrist.design(**dict(kw, seed=10))["variables"] != a["variables"]
    # The report beside the design is the workspace analysis of the designed wrist.
    path = os.path.join(os.environ.get("TMPDIR", "/tmp"), f"nswrist-design-{os.getpid()}.toml")
    with open(path, "w") as f:
        f.write(a["geometry_toml"])
    try:
        w = nswrist.workspace(nswrist.Geometry.from_toml(path), grid=(7, 7, 9))
    finally:
        os.remove(path)
    assert w["report"] == a["report"]
    assert a["figures"]["worst_condition"] == w["condition"].max()


@pytest.mark.parametrize(
    "kwargs, message",
    [
        (dict(c=2.0), "`c` = 2: expected in (0, pi/2) rad"),
        (dict(stroke=(0.6, 0.1)), "`stroke` = [0.6, 0.1]: expected min < max"),
        (dict(grid=(1, 5, 5)), "`grid` = 1"),
        (dict(thresholds=[0.5]), "`thresholds` = 0.5"),
        (dict(grid=(5, 5)), "grid: expected three values"),
    ],
)
def test_bad_workspace_input(kwargs, message):
    with pytest.raises(ValueError) as e:
        nswrist.workspace(**kwargs)
    assert message in str(e.value)


def test_bad_design_input_names_the_same_key_as_the_cli(cli):
    with pytest.raises(ValueError, match="`bounds.base_radius` = \\[0.4, 0.1\\]: expected min < max"):
        nswrist.design(base_radius=(0.4, 0.1))
    line = cli_error(cli, "design", "--base-radius", "0.4,0.1")
    assert "--base-radius: `bounds.base_radius` = [0.4, 0.1]: expected min < max" in line
    with pytest.raises(ValueError, match="symmetry"):
        nswrist.design(symmetry="radial")
    with pytest.raises(ValueError, match="`particles` = 1"):
        nswrist.design(particles=1)
    with pytest.raises(ValueError, match='weights: the weights apply to objective="mix" only'):
        nswrist.design(weights=(1, 2, 3))
    assert "--weights: the weights apply to --objective mix only" in cli_error(cli, "design", "--weights", "1,2,3")
    with pytest.raises(ValueError, match="`search_grid` = 1"):
        nswrist.design(search_grid=(1, 5, 5))
    with pytest.raises(ValueError, match="the search would evaluate the wrist at up to"):
        nswrist.design(search_grid=(100, 100, 100))


def _example():
    spec = importlib.util.spec_from_file_location("dask_validate", REPO / "examples" / "dask_validate.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_workspace_on_dask_equals_one_run(tmp_path):
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster:
        with Client(cluster) as client:
            result = _example().run_workspace(client, 3, GRID, str(tmp_path / "dask"))
    whole = nswrist.workspace(grid=GRID, out=tmp_path / "one")
    assert result["report"] == whole["report"]
    assert np.array_equal(result["condition"], whole["condition"])
    for name in ["report.json", "condition.svg", "speed.svg"]:
        assert (tmp_path / "dask" / name).read_bytes() == (tmp_path / "one" / name).read_bytes(), name


def test_workspace_on_slurm_equals_one_run(cli, tmp_path):
    script = REPO / "examples" / "slurm" / "validate-array.sbatch"
    grid = ",".join(map(str, GRID))
    env = dict(os.environ, JOB="workspace", SHARDS="3", GRID=grid, OUT=str(tmp_path / "slurm"), NSWRIST=cli)
    for task in range(3):
        subprocess.run(["bash", str(script)], env=dict(env, SLURM_ARRAY_TASK_ID=str(task)), check=True, capture_output=True)
    parts = sorted(p.name for p in (tmp_path / "slurm" / "parts").iterdir())
    assert parts == [f"workspace-partial-{i}-of-3.json" for i in range(3)]
    subprocess.run(["bash", str(script), "merge"], env=env, check=True, capture_output=True)
    run_cli(cli, "workspace", "--grid", grid, "--out", str(tmp_path / "one"))
    names = sorted(p.name for p in (tmp_path / "one").iterdir())
    for name in names:
        assert (tmp_path / "slurm" / name).read_bytes() == (tmp_path / "one" / name).read_bytes(), name
