#!/usr/bin/env python3
"""The Monte Carlo validation as Dask tasks: one `nswrist.validate` shard per task.

    python examples/dask_validate.py                       # a LocalCluster on this machine
    python examples/dask_validate.py tcp://scheduler:8786  # an existing Dask scheduler
    python examples/dask_validate.py --shards 16 --samples 2000 --out out/validate

Each task returns its partial result (a dict, the JSON of `nswrist validate --shard I/N`);
the partials are merged here and written as report.json, report.md, the figures and report.html,
the same files as `cargo xtask validate` -- byte for byte, except the wall-clock
figures of the `throughput` section. Needs `pip install ./crates/nswrist-py dask distributed`
(on every worker, too).

With --workspace it runs the workspace analysis instead (`nswrist.workspace`, one shard
of the poses per task) and writes its report.json, SVG maps and workspace.html.
"""

from __future__ import annotations

import argparse
import sys
from typing import Any, Dict, List, Optional

import nswrist


def shard_task(index: int, count: int, samples: int, seed: int, scenario: str, quick: bool) -> Dict[str, Any]:
    """One shard of the validation (runs on a worker; the GIL is released inside)."""
    return nswrist.validate(samples=samples, seed=seed, shard=(index, count), scenario=scenario, quick=quick)


def workspace_task(index: int, count: int, grid: Any) -> Dict[str, Any]:
    """One shard of the workspace analysis of the default wrist (runs on a worker)."""
    return nswrist.workspace(grid=tuple(grid), shard=(index, count))


def run_workspace(client: Any, shards: int, grid: Any, out: Optional[str]) -> Dict[str, Any]:
    """Submit the workspace shards to `client` and merge them (writing the files into
    `out` when given): the same result as `nswrist.workspace(grid=grid)`."""
    futures = [
        client.submit(workspace_task, i, shards, list(grid), pure=False, key=f"nswrist-workspace-{i}-of-{shards}")
        for i in range(shards)
    ]
    return nswrist.workspace_merge(client.gather(futures), out=out)


def run(client: Any, shards: int, samples: int, seed: int, scenario: str, quick: bool, out: Optional[str]) -> Dict[str, Any]:
    """Submit the shards to `client`, merge them, write the report files into `out`
    (when given) and return the report as a dict."""
    futures = [
        client.submit(shard_task, i, shards, samples, seed, scenario, quick, pure=False, key=f"nswrist-shard-{i}-of-{shards}")
        for i in range(shards)
    ]
    partials: List[Dict[str, Any]] = client.gather(futures)
    if out is not None:
        nswrist.write_report(partials, out)
    return nswrist.merge(partials)


def main(argv: Optional[List[str]] = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("scheduler", nargs="?", help="a Dask scheduler address; default: start a LocalCluster")
    p.add_argument("--shards", type=int, default=4, help="number of tasks (default 4)")
    p.add_argument("--samples", type=int, default=2000, help="trials per check (default 2000)")
    p.add_argument("--seed", type=int, default=1)
    p.add_argument("--scenario", default="paper-smc", help="base scenario, built-in name or file")
    p.add_argument("--quick", action="store_true", help="the --quick setting of `cargo xtask validate`")
    p.add_argument("--workers", type=int, default=2, help="LocalCluster workers (default 2)")
    p.add_argument("--out", default="out/validate", help="output directory (default out/validate)")
    p.add_argument("--workspace", action="store_true", help="the workspace analysis instead of the validation")
    p.add_argument("--grid", default="41,41,37", help="workspace grid (default 41,41,37)")
    a = p.parse_args(argv)

    from distributed import Client, LocalCluster

    if a.scheduler:
        client = Client(a.scheduler)
        cluster = None
    else:
        cluster = LocalCluster(n_workers=a.workers, threads_per_worker=1, processes=True)
        client = Client(cluster)
    try:
        if a.workspace:
            result = run_workspace(client, a.shards, [int(n) for n in a.grid.split(",")], a.out)
            r = result["report"]
            print(f"{r['poses']} poses: cond(D^-1 N) median {r['condition']['median']:.4g}, max {r['condition']['max']:.4g} at {r['condition']['worst_pose']}")
            return 0
        report = run(client, a.shards, a.samples, a.seed, a.scenario, a.quick, a.out)
    finally:
        client.close()
        if cluster is not None:
            cluster.close()
    for s in report["sections"]:
        verdict = {(True, True): "pass", (False, True): "FAIL"}.get((s["passed"], s["judged"]), "reported (not judged)")
        print(f"{s['name']:<14} {verdict:<26} {s['trials']} trials")
    print(f"{'PASSED' if report['passed'] else 'FAILED'} -- wrote {a.out}/{{report.json, report.md, figures, report.html}}")
    return 0 if report["passed"] else 1


if __name__ == "__main__":
    sys.exit(main())
