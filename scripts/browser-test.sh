#!/usr/bin/env bash
# The browser tests of the participant page against the real server (issue 5): Debian's
# chromium, headless, driven by playwright-core (installed here from npm into
# tests/browser/node_modules on first use). Makes the tests' experiment folder, starts
# `plavis serve` on a free port, runs tests/browser/api.test.js and session.test.js against it
# (PLAVIS_SERVER_URL, PLAVIS_ADMIN_TOKEN), then stops the server.
# Usage: scripts/browser-test.sh BUILD_DIR [WORK_DIR]
set -euo pipefail
build_dir="$(cd "${1:-build}" && pwd)"
work="${2:-$build_dir/browser-test}"
root="$(cd "$(dirname "$0")/.." && pwd)"
plavis="$build_dir/cli/plavis"
rm -rf "$work"
mkdir -p "$work"
cd "$root/tests/browser"
# The pinned playwright-core (package.json: 1.61.1, the last one whose engines accept Debian 12's
# Node.js 18); a node_modules left by another version is replaced.
pinned=$(node -p "require('./package.json').dependencies['playwright-core']")
installed=$(node -p "try { require('./node_modules/playwright-core/package.json').version } catch (e) { '' }")
if [[ "$installed" != "$pinned" ]]; then
  npm ci --no-audit --no-fund --loglevel=error
fi
echo "browser test: Node.js $(node --version), playwright-core $pinned, $(chromium --version 2>/dev/null || echo 'chromium ?')"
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
    PLAVIS_SCREENSHOT="$work/experiment-page.png" node "$1"
  stop_server
}
run_against_server api.test.js
run_against_server session.test.js
