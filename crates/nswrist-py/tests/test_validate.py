"""validate(): shards merged equal one run; the report files equal the CLI's."""

import json

import pytest

import nswrist
from conftest import mask_wall_clock, run_cli

SAMPLES = 8
SEED = 3


def strip_wall_clock(report):
    text = json.dumps(report, sort_keys=True).encode()
    return json.loads(mask_wall_clock(text).decode().replace("<wall clock>", '"<wall clock>"'))


def test_shards_merged_equal_one_run():
    whole = nswrist.validate(samples=SAMPLES, seed=SEED, quick=True)
    parts = [nswrist.validate(samples=SAMPLES, seed=SEED, quick=True, shard=(i, 3)) for i in range(3)]
    assert all(p["shards"] == [i] for i, p in enumerate(parts))
    merged = nswrist.merge(reversed(parts))
    # The merge names its parts in shard order, each with its digest; the rest is the run.
    provenance = merged.pop("merged_from")
    assert [(m["origin"], m["shards"]) for m in provenance] == [
        ("partials[2]", [0]), ("partials[1]", [1]), ("partials[0]", [2]),
    ]
    assert [m["digest"] for m in provenance] == [p["digest"] for p in parts]
    assert "merged_from" not in whole
    assert strip_wall_clock(merged) == strip_wall_clock(whole)
    assert merged["passed"] is True


def test_report_files_equal_cli(cli, tmp_path):
    run_cli(
        cli, "validate", "--samples", str(SAMPLES), "--seed", str(SEED), "--quick",
        "--out", str(tmp_path / "cli"),
    )
    part = nswrist.validate(samples=SAMPLES, seed=SEED, quick=True, shard=(0, 1))
    names = nswrist.write_report(part, tmp_path / "py")
    assert names[:2] == ["report.json", "report.md"]
    cli_names = sorted(p.name for p in (tmp_path / "cli").iterdir())
    assert sorted(names) == cli_names
    for name in names:
        a = (tmp_path / "py" / name).read_bytes()
        b = (tmp_path / "cli" / name).read_bytes()
        assert mask_wall_clock(a) == mask_wall_clock(b), name

    # A symlink among the targets: refused before anything is written, as the CLI does.
    out = tmp_path / "linked"
    out.mkdir()
    victim = tmp_path / "victim.md"
    victim.write_text("keep")
    (out / "report.md").symlink_to(victim)
    with pytest.raises(ValueError, match="report.md: it is a symbolic link"):
        nswrist.write_report(part, out)
    assert victim.read_text() == "keep"
    assert [p.name for p in out.iterdir()] == ["report.md"]
