#!/usr/bin/env bash
# Everything the project checks, in one command (`make test`): setup, lint, native tests,
# headless-browser wasm tests, the release page build, end-to-end tests in Chromium.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
source scripts/env.sh

stage_start=0
stage() { stage_start=$(date +%s); printf '\n=== %s ===\n' "$*"; }
done_stage() { printf '=== %s: %d s ===\n' "$1" $(( $(date +%s) - stage_start )); }

stage "format and lint"
cargo fmt --all --check
cargo clippy --offline --workspace --all-targets -- -D warnings
cargo clippy --offline --workspace --all-targets --target wasm32-unknown-unknown -- -D warnings
done_stage "lint"

stage "native tests (xytune-core, xytune-rig, xytune-web state logic)"
cargo test --offline -p xytune-core -p xytune-rig -p xytune-web
done_stage "native tests"

stage "wasm tests in headless Chromium (wasm-pack)"
wasm-pack test --headless --chrome . --offline
done_stage "wasm tests"

stage "release page build (trunk + wasm-opt)"
bash scripts/build-page.sh
done_stage "page build"

stage "end-to-end tests in Chromium"
node --test --test-reporter=spec tests/e2e/
done_stage "e2e"
