#!/usr/bin/env bash
# The Python package: build crates/nswrist-py into target/ci-venv and run its pytest
# suite (which compares with the release `nswrist` built by .ci/run before the suites).
# Prints "suite result: N passed; M failed"; exits non-zero on any failure.
set -euo pipefail
cd "$(dirname "$0")/../.."

venv=target/ci-venv
if [ ! -x "$venv/bin/python" ]; then
  python3 -m venv "$venv"
fi
# Installs are skipped when present, so reruns are fast.
if ! "$venv/bin/python" -c "import maturin, numpy, pytest, dask, distributed, pandas" 2>/dev/null; then
  "$venv/bin/python" -m pip install --quiet --disable-pip-version-check \
    maturin numpy pytest dask distributed pandas
fi
# The wheel is built into target/, so the workspace's release artifacts are reused.
rm -rf target/wheels
"$venv/bin/maturin" build --release --locked -m crates/nswrist-py/Cargo.toml --out target/wheels
"$venv/bin/python" -m pip install --quiet --disable-pip-version-check --force-reinstall --no-deps target/wheels/nswrist-*.whl
cargo build --release --locked -p nswrist-cli

log=$(mktemp)
trap 'rm -f "$log"' EXIT
set +e
(cd crates/nswrist-py && NSWRIST_BIN="$PWD/../../target/release/nswrist" "../../$venv/bin/python" -m pytest -q -p no:cacheprovider tests) 2>&1 | tee "$log"
status=${PIPESTATUS[0]}
set -e
summary=$(grep -E '[0-9]+ (passed|failed|errors?)' "$log" | tail -n 1 || true)
passed=$(printf '%s\n' "$summary" | grep -oE '[0-9]+ passed' | grep -oE '[0-9]+' || echo 0)
failed=$(printf '%s\n' "$summary" | grep -oE '[0-9]+ failed' | grep -oE '[0-9]+' || echo 0)
errors=$(printf '%s\n' "$summary" | grep -oE '[0-9]+ errors?' | grep -oE '[0-9]+' || echo 0)
failed=$((failed + errors))
if [ "$status" -ne 0 ] && [ "$failed" -eq 0 ]; then
  failed=1
fi
echo "suite result: ${passed:-0} passed; ${failed} failed"
exit "$status"
