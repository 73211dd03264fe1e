#!/usr/bin/env bash
# Regenerate the comparison tables in README.md and docs/reproduction.md from
# `xytune reproduce --json` (the blocks between `<!-- figures: … -->` and
# `<!-- figures: end -->`). The same test, without UPDATE_FIGURES, fails when they differ.
set -euo pipefail
cd "$(dirname "$0")/.."
UPDATE_FIGURES=1 cargo test --release -q -p xytune-rig --test figures
