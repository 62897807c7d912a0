#!/usr/bin/env bash
# Deterministic benchmarks: instruction counts (valgrind --tool=callgrind) of the FK
# step, the controller step, one chain sample, one robot sample, one paper-smc run and
# one continuous-mode run (paper-discontinuous without disturbance),
# each measured inside `callgrind_workload` of `nswrist bench --workload NAME`. A count
# more than 10% over benches/instructions.baseline.json fails.
#
#   bash .ci/suites.d/instructions.sh            # compare with the baseline
#   bash .ci/suites.d/instructions.sh --update   # measure and write a new baseline
#
# The counts depend on the compiler, the libm of the machine and the CPU features that
# valgrind reports: regenerate the baseline (and say why in the commit) after a
# deliberate change of the code measured, or of the toolchain.
set -euo pipefail
cd "$(dirname "$0")/../.."

baseline=benches/instructions.baseline.json
update=0
if [ "${1:-}" = "--update" ]; then
  update=1
fi

if ! command -v valgrind >/dev/null 2>&1; then
  echo "valgrind not found: installing it"
  apt-get install -y -q valgrind >/dev/null 2>&1 ||
    { apt-get update -q >/dev/null && apt-get install -y -q valgrind >/dev/null; }
fi

cargo build --release --locked -q -p nswrist-cli --bin nswrist
binary=target/release/nswrist
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT

# workload iterations
workloads="fk-step 2000
controller-step 2000
chain-sample 2000
robot-sample 2000
paper-smc-run 2
continuous-run 20"

results="$out/results.txt"
: >"$results"
while read -r name iterations; do
  valgrind --tool=callgrind --toggle-collect='*callgrind_workload*' \
    --callgrind-out-file="$out/$name.out" \
    "$binary" bench --workload "$name" --iterations "$iterations" 2>"$out/$name.log"
  collected=$(sed -n 's/.*Collected : \([0-9]*\).*/\1/p' "$out/$name.log" | tail -1)
  if [ -z "$collected" ]; then
    echo "no instruction count for $name:"
    cat "$out/$name.log"
    exit 1
  fi
  echo "$name $iterations $collected" >>"$results"
done <<<"$workloads"

python3 - "$results" "$baseline" "$update" <<'PY'
import json, sys

results, baseline, update = sys.argv[1], sys.argv[2], sys.argv[3] == "1"
measured = {}
for line in open(results):
    name, iterations, collected = line.split()
    measured[name] = {
        "iterations": int(iterations),
        "instructions_per_iteration": round(int(collected) / int(iterations)),
    }
if update:
    doc = {
        "about": "instructions per operation, valgrind --tool=callgrind inside "
        "callgrind_workload of `nswrist bench --workload NAME`; "
        "regenerate with `bash .ci/suites.d/instructions.sh --update`",
        "tolerance": 0.10,
        "workloads": measured,
    }
    with open(baseline, "w") as f:
        json.dump(doc, f, indent=2)
        f.write("\n")
    for name, m in measured.items():
        print(f"{name:<16} {m['instructions_per_iteration']:>12}")
    print(f"wrote {baseline}")
    sys.exit(0)

doc = json.load(open(baseline))
tolerance = doc["tolerance"]
passed = failed = 0
print(f"{'workload':<16} {'baseline':>12} {'now':>12} {'change':>8}")
for name, base in doc["workloads"].items():
    b = base["instructions_per_iteration"]
    m = measured.get(name)
    if m is None:
        print(f"{name:<16} {b:>12} {'missing':>12}  FAIL")
        failed += 1
        continue
    now = m["instructions_per_iteration"]
    change = now / b - 1.0
    ok = now <= b * (1.0 + tolerance)
    print(f"{name:<16} {b:>12} {now:>12} {change:>+8.1%}  {'ok' if ok else 'FAIL'}")
    passed += ok
    failed += not ok
for name in measured.keys() - doc["workloads"].keys():
    print(f"{name:<16} not in the baseline  FAIL")
    failed += 1
print(f"suite result: {passed} passed; {failed} failed")
sys.exit(1 if failed else 0)
PY
