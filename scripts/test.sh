#!/usr/bin/env bash
# Installs what is missing, builds everything (Release) and runs every test with ctest, then
# every libFuzzer target for MPM_FUZZ_SECONDS (default 60; 0 skips them) through
# scripts/fuzz.sh, which builds its own clang tree (build-fuzz/). This is what CI runs.
#   scripts/test.sh [extra cmake -D options]
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/deps.sh
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release -DMPM_BUILD_TESTS=ON -DMPM_BUILD_BENCH=ON "$@" >/dev/null
cmake --build build
ctest --test-dir build --output-on-failure
fuzz_seconds=${MPM_FUZZ_SECONDS:-60}
if [[ $fuzz_seconds -gt 0 ]]; then scripts/fuzz.sh "$fuzz_seconds"; fi
