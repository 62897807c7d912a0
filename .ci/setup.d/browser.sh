#!/usr/bin/env bash
# The browser of the report tests (crates/nswrist-cli/tests/report.rs): Debian's
# Chromium at /usr/bin/chromium and playwright-core from npm in target/ci-node. Each is
# installed only when absent, so a rerun costs nothing.
set -euo pipefail
cd "$(dirname "$0")/../.."

PLAYWRIGHT_CORE_VERSION=1.66.0

if [ ! -x /usr/bin/chromium ]; then
  echo "installing chromium"
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -q
  apt-get install -y -q --no-install-recommends chromium
fi
/usr/bin/chromium --version || true

if ! command -v node >/dev/null; then
  echo "installing nodejs and npm"
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -q
  apt-get install -y -q --no-install-recommends nodejs npm
fi

dir=target/ci-node
installed=$(node -p "require('./$dir/node_modules/playwright-core/package.json').version" 2>/dev/null || true)
if [ "$installed" != "$PLAYWRIGHT_CORE_VERSION" ]; then
  echo "installing playwright-core $PLAYWRIGHT_CORE_VERSION into $dir"
  mkdir -p "$dir"
  [ -f "$dir/package.json" ] || echo '{"private": true}' > "$dir/package.json"
  (cd "$dir" && npm install --no-audit --no-fund --no-save "playwright-core@$PLAYWRIGHT_CORE_VERSION")
fi
echo "playwright-core $(node -p "require('./$dir/node_modules/playwright-core/package.json').version")"
