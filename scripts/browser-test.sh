#!/usr/bin/env bash
# The browser tests of the participant page against the real server (docs/EXPERIMENT-PAGE.md,
# "Tests"): Debian's
# chromium, headless, driven by playwright-core, and axe-core for the accessibility audit (both
# installed here from npm into tests/browser/node_modules on first use). Checks the mock
# server's session orders, then for each of tests/browser/api.test.js, session.test.js and
# page.test.js makes a fresh experiment folder, starts `plavis serve` on a free port, runs the
# test against it (PLAVIS_SERVER_URL, PLAVIS_ADMIN_TOKEN), then stops the server.
# Usage: scripts/browser-test.sh BUILD_DIR [WORK_DIR]
set -euo pipefail
build_dir="$(cd "${1:-build}" && pwd)"
work="${2:-$build_dir/browser-test}"
root="$(cd "$(dirname "$0")/.." && pwd)"
plavis="$build_dir/cli/plavis"
rm -rf "$work"
mkdir -p "$work"
cd "$root/tests/browser"
# The pinned versions (package.json: playwright-core 1.61.1, the last one whose engines accept
# Debian 12's Node.js 18; axe-core 4.14.1, engines node >= 4); a node_modules that lacks one or
# holds another version is replaced.
versions() {  # package.json's dependencies as name@version: "pinned" there, or "installed"
  node -e '
    const deps = require("./package.json").dependencies;
    const version = (d) => {
      if (process.argv[1] === "pinned") return deps[d];
      try { return require("./node_modules/" + d + "/package.json").version; }
      catch (e) { return ""; }
    };
    console.log(Object.keys(deps).sort().map((d) => d + "@" + version(d)).join(" "));' "$1"
}
if [[ "$(versions installed)" != "$(versions pinned)" ]]; then
  npm ci --no-audit --no-fund --loglevel=error
fi
echo "browser test: Node.js $(node --version), $(versions pinned), $(chromium --version 2>/dev/null || echo 'chromium ?')"
node mock-orders.test.js
server_pid=""
stop_server() { [[ -n "$server_pid" ]] && kill "$server_pid" 2>/dev/null && wait "$server_pid" || true; server_pid=""; }
trap stop_server EXIT
run_against_server() {  # test file
  local exp="$work/exp-$1"
  node make-experiment.js "$exp" >/dev/null
  : >"$work/serve-$1.log"  # exists before the background child opens it
  "$plavis" serve "$exp" --port 0 2>"$work/serve-$1.log" &
  server_pid=$!
  local port="" admin=""
  for _ in $(seq 100); do
    port=$(sed -n 's|.*listening on http://127.0.0.1:\([0-9]*\)/.*|\1|p' "$work/serve-$1.log")
    admin=$(sed -n 's|.*admin token: \([0-9a-f]*\).*|\1|p' "$work/serve-$1.log")
    [[ -n "$port" && -n "$admin" ]] && break
    sleep 0.1
  done
  [[ -n "$port" ]] || { cat "$work/serve-$1.log" >&2; exit 1; }
  echo "== $1 against plavis serve on port $port"
  PLAVIS_SERVER_URL="http://127.0.0.1:$port" PLAVIS_ADMIN_TOKEN="$admin" \
    PLAVIS_SCREENSHOT="$work/experiment-page.png" PLAVIS_SCREENSHOT_DIR="$work" node "$1"
  stop_server
}
run_against_server api.test.js
run_against_server session.test.js
run_against_server page.test.js
