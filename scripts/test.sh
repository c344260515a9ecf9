#!/usr/bin/env bash
# Installs what is missing, builds and tests. This is what CI runs (with no arguments).
#   scripts/test.sh [extra cmake -D options]   1. Release tree (build/): every test with ctest;
#                                              2. every libFuzzer target for MPM_FUZZ_SECONDS
#                                                 (default 60; 0 skips) through scripts/fuzz.sh;
#                                              3. the sanitizer trees, as --sanitize
#                                                 (MPM_SANITIZE_TESTS=0 skips them)
#   scripts/test.sh --sanitize [cmake -D ...]  only the sanitizer trees: the threaded tests
#                                              (session layer, gRPC service) under ASan +
#                                              UBSan (build-asan/) and TSan (build-tsan/,
#                                              libomp with Archer), both clang 14
set -euo pipefail
cd "$(dirname "$0")/.."

test_release() {
  cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release -DMPM_BUILD_TESTS=ON -DMPM_BUILD_BENCH=ON "$@" >/dev/null
  cmake --build build
  ctest --test-dir build --output-on-failure
}

# The sanitizer trees build and run the tests whose code runs on several threads of ours: the
# session layer (workers, scheduler, frame store, recovery) and the gRPC service (a real daemon
# on loopback in the test process, its handlers, streams, shutdown). The rest runs on one
# thread of ours or through processes these tests already cover (runner, mpmctl against mpmd:
# the Release tree); the single-threaded libraries (geometry, scene, wire, ...) are fuzzed under
# ASan + UBSan instead (scripts/fuzz.sh). Chosen to keep CI's whole run under 45 minutes on
# the slowest machines.
sanitize_targets=(mpmd
  session_frame_store_test session_session_manager_test session_data_dir_test
  session_scene_recipe_test session_progress_rate_test session_session_id_test
  service_lifecycle_test service_building_test service_streaming_test service_flow_test
  service_errors_test service_security_test service_daemon_test service_bad_values_test
  service_request_parse_test service_nodes_test service_peers_test service_session_list_test)
sanitize_select='^(session_|service_)'

# Configures, builds and tests one sanitizer tree: sanitize_tree DIR MPM_SANITIZE CMAKE-ARGS...
# Reports of every process (mpmd and mpmctl started by tests included) land in
# DIR/sanitizer-reports; any there fails the run.
sanitize_tree() {
  local dir=$1 kind=$2 start
  shift 2
  start=$(date +%s)
  local launcher=()
  command -v ccache >/dev/null && launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
  cmake -S . -B "$dir" -G Ninja -DCMAKE_CXX_COMPILER=clang++-14 -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g1 -DNDEBUG" -DMPM_SANITIZE="$kind" \
    -DMPM_BUILD_TESTS=ON -DMPM_BUILD_BENCH=OFF "${launcher[@]}" "$@" >/dev/null || return
  cmake --build "$dir" --target "${sanitize_targets[@]}" || return
  echo "test.sh: $kind tree built in $(($(date +%s) - start)) s" >&2
  rm -rf "$dir/sanitizer-reports"
  mkdir -p "$dir/sanitizer-reports"
  local rc=0
  ctest --test-dir "$dir" --output-on-failure -j2 -R "$sanitize_select" || rc=$?
  if compgen -G "$dir/sanitizer-reports/*" >/dev/null; then
    echo "test.sh: $kind sanitizer reports in $dir/sanitizer-reports:" >&2
    cat "$dir"/sanitizer-reports/* >&2
    rc=1
  fi
  echo "test.sh: $kind tree built and tested in $(($(date +%s) - start)) s" >&2
  return $rc
}

test_sanitized() {
  local rc=0
  sanitize_tree build-asan address "$@" || rc=$?
  sanitize_tree build-tsan thread "$@" || rc=$?
  return $rc
}

scripts/deps.sh
if [[ "${1:-}" == "--sanitize" ]]; then
  shift
  test_sanitized "$@"
  exit
fi
test_release "$@"
fuzz_seconds=${MPM_FUZZ_SECONDS:-60}
if [[ $fuzz_seconds -gt 0 ]]; then scripts/fuzz.sh "$fuzz_seconds"; fi
if [[ ${MPM_SANITIZE_TESTS:-1} != 0 ]]; then test_sanitized "$@"; fi
