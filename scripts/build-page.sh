#!/usr/bin/env bash
# Release build of the dashboard into dist/, then print the size of the .wasm.
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/env.sh
trunk build --release --offline
# The page's module (xytune-web-<hash>_bg.wasm) and the simulation worker's.
for wasm in dist/xytune-web-*_bg.wasm dist/xytune-worker_bg.wasm; do
  raw=$(stat -c %s "$wasm")
  gz=$(gzip -9 -c "$wasm" | wc -c)
  awk -v f="$(basename "$wasm")" -v r="$raw" -v g="$gz" \
    'BEGIN { printf "wasm size: %s raw %d bytes (%.0f KiB), gzip -9 %d bytes (%.0f KiB)\n", f, r, r/1024, g, g/1024 }'
done
