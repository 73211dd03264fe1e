#!/usr/bin/env bash
# Release build of the dashboard into dist-prof/ with wasm function names kept (wasm-opt -g),
# for CPU profiles that name Rust functions (bench/profile-edits.mjs). Same optimisation
# levels as scripts/build-page.sh; the names only make the .wasm larger.
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/env.sh
html=index-profiling.html
trap 'rm -f "$html"' EXIT
sed -e 's/data-wasm-opt="\([z0-9]\)" \/>/data-wasm-opt="\1" data-wasm-opt-params="-g" \/>/' index.html > "$html"
[ "$(grep -c 'data-wasm-opt-params="-g"' "$html")" = 2 ] || { echo "index.html's rust links changed: update $0" >&2; exit 1; }
trunk build --release --dist dist-prof "$html"   # offline: TRUNK_OFFLINE from env.sh
