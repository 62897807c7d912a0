"""Shared fixtures: the `nswrist` CLI the Python results are compared with."""

import os
import pathlib
import re
import subprocess

import pytest

REPO = pathlib.Path(__file__).resolve().parents[3]

# The wall-clock figures of the `throughput` section: the only bytes of a validation
# report that differ between two runs with the same seed (pretty JSON in report.json,
# compact JSON inside report.html).
WALL_CLOCK = re.compile(
    rb'"(speedup_1_to_2_threads|trials_per_second_1_thread|trials_per_second_2_threads)": ?'
    rb"(?:[-+0-9.eE]+|null)"
)


def mask_wall_clock(data: bytes) -> bytes:
    """`data` with the wall-clock figures replaced by a placeholder."""
    return WALL_CLOCK.sub(lambda m: b'"' + m.group(1) + b'": <wall clock>', data)


# Where a merged report lists the shard files it was made from (their names and digests):
# pretty JSON in report.json, compact sorted JSON inside report.html, a list in report.md.
PROVENANCE = [
    re.compile(rb',\n  "merged_from": \[\n.*?\n  \]', re.S),
    re.compile(rb'"merged_from":\[(?:\{[^{}]*\},?)+\],'),
    re.compile(rb"Merged from:\n\n(?:- [^\n]*\n)+\n"),
]


def mask_provenance(data: bytes) -> bytes:
    """`data` without the list of merged shard files, which only a merged report has;
    fails if `data` holds such a list in none of the known forms."""
    for pattern in PROVENANCE:
        data = pattern.sub(b"", data)
    assert b"merged_from" not in data and b"Merged from" not in data
    return data


@pytest.fixture(scope="session")
def cli() -> str:
    """Path of the release `nswrist` binary ($NSWRIST_BIN, else target/release/nswrist)."""
    path = os.environ.get("NSWRIST_BIN", str(REPO / "target" / "release" / "nswrist"))
    if not os.access(path, os.X_OK):
        pytest.fail(
            f"{path} is missing: build it with `cargo build --release -p nswrist-cli` "
            "or set NSWRIST_BIN"
        )
    return path


def run_cli(cli: str, *args: str, ok: bool = True) -> subprocess.CompletedProcess:
    """Run the CLI; with ok=True it must succeed."""
    p = subprocess.run([cli, *args], capture_output=True, text=True)
    if ok and p.returncode != 0:
        raise AssertionError(f"nswrist {' '.join(args)} failed: {p.stderr}")
    return p


def cli_error(cli: str, *args: str) -> str:
    """The one-line message of a CLI run refused for bad input (exit code 2)."""
    p = run_cli(cli, *args, ok=False)
    assert p.returncode == 2, (p.returncode, p.stderr)
    line = p.stderr.strip()
    assert line.startswith("nswrist: error: "), line
    return line[len("nswrist: error: "):]
