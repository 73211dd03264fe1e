#!/usr/bin/env bash
# Idempotent setup: installs what xytune needs on a fresh machine of this kind and skips
# whatever is already present at the right version. Called by `make serve` and `make test`.
# See ../shared/TOOLCHAIN.md for why each step is done this way.
set -euo pipefail
cd "$(dirname "$0")/.."

WASM_BINDGEN_VERSION=0.2.130   # must equal the `=` pin of wasm-bindgen in Cargo.toml
TRUNK_VERSION=0.21.14          # 0.22 needs a newer rustc than the machine's 1.95
WASM_PACK_VERSION=0.15.1

log() { printf '[setup] %s\n' "$*"; }
start=$(date +%s)

if ! rustup target list --installed | grep -qx wasm32-unknown-unknown; then
  log "adding the wasm32-unknown-unknown target"
  rustup target add wasm32-unknown-unknown
fi

have_version() { # tool, expected version
  command -v "$1" >/dev/null 2>&1 && "$1" --version 2>/dev/null | grep -q "$2"
}

# The three tools are compiled unoptimised (--debug): that takes about 630 CPU-seconds less
# than optimising them, and costs about 25 s in the wasm tests (wasm-bindgen-test-runner) and
# nothing measurable elsewhere, so a first run is shorter (docs/performance.md#first-run).
# An already installed optimised build of the right version is kept.
if ! have_version wasm-bindgen "$WASM_BINDGEN_VERSION"; then
  log "installing wasm-bindgen-cli $WASM_BINDGEN_VERSION (compiles from source, ~3-5 min)"
  # Not --locked: its lockfile pins a crate version the registry lacks.
  cargo install --debug wasm-bindgen-cli --version "$WASM_BINDGEN_VERSION" --force
fi

if ! have_version trunk "$TRUNK_VERSION"; then
  log "installing trunk $TRUNK_VERSION (compiles from source, ~4-7 min)"
  cargo install --debug trunk --version "$TRUNK_VERSION" --locked --force
fi

if ! have_version wasm-pack "$WASM_PACK_VERSION"; then
  log "installing wasm-pack $WASM_PACK_VERSION (compiles from source, ~1-3 min)"
  cargo install --debug wasm-pack --version "$WASM_PACK_VERSION" --locked --force
fi

# GNU parallel fans a study's shards out (scripts/cluster/study-parallel.sh; tested).
if ! command -v parallel >/dev/null 2>&1; then
  log "installing Debian's GNU parallel"
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq
  apt-get install -y -qq parallel >/dev/null
fi

if ! command -v chromium >/dev/null 2>&1 || ! command -v chromedriver >/dev/null 2>&1; then
  log "installing Debian's chromium and chromium-driver"
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq
  apt-get install -y -qq chromium chromium-driver >/dev/null
fi

# npm tools: a working wasm-opt (binaryen 132, never Debian's 108), playwright-core and
# axe-core (the accessibility audit of the end-to-end tests).
if [ ! -x node_modules/.bin/wasm-opt ] || [ ! -d node_modules/playwright-core ] \
   || [ ! -f node_modules/axe-core/axe.min.js ] \
   || [ package-lock.json -nt node_modules/.package-lock.json ]; then
  log "installing npm packages (binaryen, playwright-core, axe-core)"
  npm ci --no-audit --no-fund --loglevel=error
fi

# Crates for offline builds (trunk --offline passes --offline to cargo).
cargo fetch --quiet
cargo fetch --quiet --target wasm32-unknown-unknown

log "done in $(( $(date +%s) - start )) s"
