"""examples/dask_validate.py on a LocalCluster of two worker processes: the merged
report files equal the single-process ones, byte for byte except the wall clock."""

import importlib.util

from distributed import Client, LocalCluster

import nswrist
from conftest import REPO, mask_provenance, mask_wall_clock

SAMPLES = 8
SEED = 5


def load_example():
    spec = importlib.util.spec_from_file_location("dask_validate", REPO / "examples" / "dask_validate.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_dask_report_equals_single_process(tmp_path):
    example = load_example()
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster:
        with Client(cluster) as client:
            report = example.run(client, 3, SAMPLES, SEED, "paper-smc", True, str(tmp_path / "dask"))
            workers = {w for w in client.run(lambda: __import__("os").getpid()).values()}
    assert len(workers) == 2
    single = nswrist.validate(samples=SAMPLES, seed=SEED, quick=True, shard=(0, 1))
    names = nswrist.write_report(single, tmp_path / "single")
    assert sorted(p.name for p in (tmp_path / "dask").iterdir()) == sorted(names)
    for name in names:
        a = (tmp_path / "dask" / name).read_bytes()
        b = (tmp_path / "single" / name).read_bytes()
        if name.startswith("report."):
            assert b"shard" in a, name  # the merged files list their shards
            a = mask_provenance(a)
        assert mask_wall_clock(a) == mask_wall_clock(b), name
    assert report["passed"] is True
