"""examples/slurm/validate-array.sbatch run the way Slurm runs it: each array task with
its SLURM_ARRAY_TASK_ID, then the dependent merge job; the report equals one run's."""

import os
import subprocess

from conftest import REPO, mask_provenance, mask_wall_clock, run_cli

SCRIPT = REPO / "examples" / "slurm" / "validate-array.sbatch"


def test_array_then_merge_equals_one_run(cli, tmp_path):
    env = dict(os.environ, SHARDS="3", SAMPLES="8", SEED="4", QUICK="1", OUT=str(tmp_path / "slurm"), NSWRIST=cli)
    for task in range(3):
        subprocess.run(["bash", str(SCRIPT)], env=dict(env, SLURM_ARRAY_TASK_ID=str(task)), check=True, capture_output=True)
    parts = sorted(p.name for p in (tmp_path / "slurm" / "parts").iterdir())
    assert parts == [f"partial-{i}-of-3.json" for i in range(3)]
    subprocess.run(["bash", str(SCRIPT), "merge"], env=env, check=True, capture_output=True)
    run_cli(cli, "validate", "--samples", "8", "--seed", "4", "--quick", "--out", str(tmp_path / "one"))
    names = sorted(p.name for p in (tmp_path / "one").iterdir())
    got = sorted(p.name for p in (tmp_path / "slurm").iterdir() if p.is_file())
    assert got == names
    for name in names:
        a = (tmp_path / "slurm" / name).read_bytes()
        b = (tmp_path / "one" / name).read_bytes()
        if name.startswith("report."):
            assert b"partial-2-of-3.json" in a, name  # the merged files list their shards
            a = mask_provenance(a)
        assert mask_wall_clock(a) == mask_wall_clock(b), name


def test_shard_mode_needs_an_array_task(tmp_path):
    env = {k: v for k, v in os.environ.items() if k != "SLURM_ARRAY_TASK_ID"}
    p = subprocess.run(["bash", str(SCRIPT)], env=dict(env, OUT=str(tmp_path)), capture_output=True, text=True)
    assert p.returncode != 0
    assert "array task" in p.stderr
