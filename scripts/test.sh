#!/usr/bin/env bash
# Installs what is missing, builds everything (Release) and runs every test with ctest.
#   scripts/test.sh [extra cmake -D options]
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/deps.sh
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release -DMPM_BUILD_TESTS=ON -DMPM_BUILD_BENCH=ON "$@" >/dev/null
cmake --build build
ctest --test-dir build --output-on-failure
