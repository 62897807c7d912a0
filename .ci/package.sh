#!/usr/bin/env bash
# The crates as packages: every crate without `publish = false` packs (`cargo package`,
# which resolves the workspace's unpublished crates through a local registry), carries no
# tests, benches, snapshots, proptest regressions or file over 100 kB, builds on its own,
# and its README's example still matches the source it names.
#   .ci/package.sh [--verify]
# Without --verify (CI), "builds on its own" is `cargo check -p CRATE` per crate: its own
# features, no dev-dependencies, as its package sees them; about a minute after the
# workspace's clippy. --verify instead builds every package from its own tarball, as
# crates.io users would: a separate unoptimised build of everything (about 5 minutes on
# two cores), which is why CI does not.
set -euo pipefail
cd "$(dirname "$0")/.."

verify=--no-verify
if [ "${1:-}" = "--verify" ]; then
  verify=
fi
status=0

echo "-- README examples"
# `<!-- example: FILE -->` (relative to the crate) precedes a fenced block whose non-blank
# lines must occur in FILE in the same order, compared without indentation, without a
# `///` or `//!` prefix and without rustdoc's `# ` for hidden lines.
for readme in crates/*/README.md; do
  dir=$(dirname "$readme")
  source=$(sed -n 's/^<!-- example: \(.*\) -->$/\1/p' "$readme")
  if [ -z "$source" ]; then
    echo "$readme: no <!-- example: FILE --> line"
    status=1
    continue
  fi
  if [ ! -f "$dir/$source" ]; then
    echo "$readme: $dir/$source does not exist"
    status=1
    continue
  fi
  awk -v readme="$readme" -v source="$dir/$source" '
    function trim(s) { sub(/^[ \t]+/, "", s); sub(/[ \t]+$/, "", s); return s }
    FNR == NR {
      line = trim($0)
      if (line ~ /^\/\/[\/!]/) {
        line = substr(line, 4)
        sub(/^ /, "", line)
        if (line ~ /^# / || line == "#") line = substr(line, 3)
      }
      src[n++] = trim(line)
      next
    }
    /^<!-- example: / { armed = 1; next }
    armed && !inside && /^```/ { inside = 1; next }
    inside && /^```/ { inside = 0; armed = 0; done = 1; next }
    inside {
      line = trim($0)
      if (line == "") next
      shown++
      while (i < n && src[i] != line) i++
      if (i == n) {
        printf "%s: line %d is not in %s (in this order): %s\n", readme, FNR, source, line
        failed = 1
        exit
      }
      i++
    }
    END {
      if (failed) exit 1
      if (!done || shown == 0) { printf "%s: no example block after the marker\n", readme; exit 1 }
      printf "%s: %d lines found in %s\n", readme, shown, source
    }
  ' "$dir/$source" "$readme" || status=1
done

echo "-- cargo package $verify"
packages=()
for manifest in crates/*/Cargo.toml xtask/Cargo.toml; do
  grep -q '^publish = false' "$manifest" && continue
  packages+=("$(sed -n 's/^name = "\(.*\)"$/\1/p' "$manifest" | head -n 1)")
done
out="${CARGO_TARGET_DIR:-target}/package"
for p in "${packages[@]}"; do
  rm -f "$out/$p"-*.crate
done
args=()
for p in "${packages[@]}"; do
  args+=(-p "$p")
done
# A dirty tree is allowed: CI checks out a commit, and a local run checks what is there.
cargo package --locked --allow-dirty ${verify:+"$verify"} "${args[@]}"

if [ -n "$verify" ]; then
  # A crate that compiles only because another workspace member turns a feature on for a
  # shared dependency fails here (as nswrist-calib once did without geometry's `serde`).
  echo "-- each crate checked alone"
  for p in "${packages[@]}"; do
    cargo check --locked --quiet -p "$p" || { echo "$p does not build on its own"; status=1; }
  done
fi

echo "-- package contents"
for p in "${packages[@]}"; do
  crate=$(ls "$out/$p"-*.crate 2>/dev/null | head -n 1)
  if [ -z "$crate" ]; then
    echo "$p: no .crate file in $out"
    status=1
    continue
  fi
  # tar -tv: permissions, owner, size, date, time, path.
  listing=$(tar -tvzf "$crate")
  bad=$(awk '$3 > 102400 { print "  over 100 kB: " $6 " (" $3 " B)" }
             $6 ~ /\/(tests|benches|proptest-regressions|snapshots)\// || $6 ~ /\.snap$/ {
               print "  not for the package: " $6 }' <<<"$listing")
  for license in LICENSE-MIT LICENSE-APACHE; do
    grep -q "/$license\$" <<<"$listing" || bad+="  no $license (license = \"MIT OR Apache-2.0\")"$'\n'
  done
  files=$(wc -l <<<"$listing")
  echo "$p: $(stat -c %s "$crate") B compressed, $files files"
  if [ -n "$bad" ]; then
    echo "$bad"
    status=1
  fi
done
exit "$status"
