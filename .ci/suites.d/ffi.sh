#!/usr/bin/env bash
# nswrist-ffi and nswrist-fmu beyond cargo test: the C ABI from C (gcc against the static
# library), the header check, the FMU, and FMPy (a client no one here wrote) simulating it.
# Prints "suite result: N passed; M failed" per part; exits non-zero on any failure.
set -uo pipefail
cd "$(dirname "$0")/../.."

total_failed=0
result() { # name passed failed
  echo "suite result: $2 passed; $3 failed ($1)"
  total_failed=$((total_failed + $3))
}

echo "-- build: libnswrist_ffi.{a,so}, libnswrist_fmu.so and nswrist (release)"
cargo build --release --locked -p nswrist-ffi -p nswrist-fmu -p nswrist-cli || exit 1

echo "-- header: include/nswrist.h is what cbindgen generates"
if cargo test --locked -p nswrist-ffi --test header -q 2>&1 | tail -3; then
  result header 1 0
else
  result header 0 1
fi

out=target/ffi
mkdir -p "$out"
echo "-- the C program: replay of robot-smc's and robot-plan-track's limb lengths (and robot-smc's under the chattering-free laws, and with the predictive estimator through dropouts), dropout loops, every error code, stack"
target/release/nswrist simulate --scenario robot-smc --out "$out/robot-smc" >/dev/null || exit 1
target/release/nswrist simulate --scenario robot-plan-track --out "$out/robot-plan-track" >/dev/null || exit 1
kinds=()
for kind in implicit-smc super-twisting-smc; do
  target/release/nswrist simulate --scenario robot-smc --set controller.kind=$kind \
    --out "$out/robot-smc-$kind" >/dev/null || exit 1
  kinds+=("$kind" "$out/robot-smc-$kind/trace.csv")
done
# Bursts of up to 20 missing readings under the predictive estimator (the C test of a dropout).
target/release/nswrist simulate --scenario robot-smc --set sensor.fk=predictive \
  --set sensor.dropout=0.01 --set sensor.dropout_burst=20 \
  --out "$out/robot-smc-dropouts" >/dev/null || exit 1
kinds+=(--predictive "$out/robot-smc-dropouts/trace.csv")
gcc -std=gnu11 -O2 -Wall -Wextra -Werror -Iinclude crates/nswrist-ffi/tests/c/replay.c \
  target/release/libnswrist_ffi.a -lpthread -ldl -lm -o "$out/replay" || exit 1
"$out/replay" "$out/robot-smc/trace.csv" "$out/robot-plan-track/trace.csv" "${kinds[@]}" | tee "$out/replay.log"
c_status=${PIPESTATUS[0]}
c_passed=$(grep -c '^ok ' "$out/replay.log")
c_failed=$(grep -c '^FAILED ' "$out/replay.log")
if [ "$c_status" -ne 0 ] && [ "$c_failed" -eq 0 ]; then c_failed=1; fi
result c-replay "$c_passed" "$c_failed"

echo "-- FMPy: validate_fmu, simulate_fmu against nswrist simulate"
venv=target/ci-venv
[ -x "$venv/bin/python" ] || python3 -m venv "$venv" || exit 1
"$venv/bin/python" -c 'import fmpy, pytest' 2>/dev/null ||
  "$venv/bin/pip" install -q fmpy pytest || exit 1
rm -rf "$out/fmpy"
NSWRIST=target/release/nswrist NSWRIST_OUT="$out/fmpy" \
  "$venv/bin/python" -m pytest -q -p no:cacheprovider crates/nswrist-fmu/tests/fmpy/test_fmu.py \
  | tee "$out/fmpy.log"
py_status=${PIPESTATUS[0]}
py_passed=$(grep -oE '[0-9]+ passed' "$out/fmpy.log" | tail -1 | grep -oE '[0-9]+' || echo 0)
py_failed=$(grep -oE '[0-9]+ (failed|errors?)' "$out/fmpy.log" | awk '{ s += $1 } END { print s + 0 }')
if [ "$py_status" -ne 0 ] && [ "$py_failed" -eq 0 ]; then py_failed=1; fi
result fmpy "${py_passed:-0}" "$py_failed"

[ "$total_failed" -eq 0 ]
