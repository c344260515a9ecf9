#!/usr/bin/env bash
# Builds the libFuzzer targets of tests/fuzz (clang-14, ASan + UBSan) in build-fuzz/ and runs each
# for SECONDS (default 60), FUZZ_PARALLEL (default 2) at a time. Seeds: what fuzz_corpus writes
# into build-fuzz/corpus/seeds/ plus the committed tests/fuzz/corpus/<target>/; new inputs go
# to build-fuzz/corpus/new/<target>/ (kept between runs). Exit status 1 on any crash, leak,
# timeout or out-of-memory, naming the reproducer (rerun it: build-fuzz/tests/fuzz/<target>_fuzz
# FILE). Ends with a table of executions per second.
#   scripts/fuzz.sh [SECONDS] [TARGET...]     TARGET: scene mesh frame particle_ply (default all)
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${1:-60}
[[ $# -gt 0 ]] && shift
targets=("$@")
[[ ${#targets[@]} -eq 0 ]] && targets=(scene mesh frame particle_ply)
parallel=${FUZZ_PARALLEL:-2}
build=build-fuzz

scripts/deps.sh
launcher=()
command -v ccache >/dev/null && launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
start=$(date +%s)
cmake -S . -B "$build" -G Ninja -DCMAKE_CXX_COMPILER=clang++-14 -DCMAKE_BUILD_TYPE=None \
  -DMPM_FUZZ=ON -DMPM_BUILD_TESTS=OFF -DMPM_BUILD_BENCH=OFF -DMPM_BUILD_CLIENT=OFF "${launcher[@]}" >/dev/null
cmake --build "$build" --target mpm_fuzz
echo "fuzz.sh: build took $(($(date +%s) - start)) s" >&2

corpus=$build/corpus
rm -rf "$corpus/seeds"
"$build/tests/fuzz/fuzz_corpus" "$corpus/seeds" scenes /usr/share/assimp/models
mkdir -p "$build/artifacts" "$build/logs"
export LSAN_OPTIONS=suppressions=$PWD/tests/fuzz/lsan.supp:print_suppressions=0
export UBSAN_OPTIONS=print_stacktrace=1

# Runs one target; its log (libFuzzer's output and, last, the wall seconds) in logs/.
run() {
  local t=$1 log=$build/logs/$1.log
  mkdir -p "$corpus/new/$t"
  local dirs=("$corpus/new/$t" "$corpus/seeds/$t") dict=()
  [[ -d tests/fuzz/corpus/$t ]] && dirs+=("tests/fuzz/corpus/$t")
  [[ -f tests/fuzz/$t.dict ]] && dict=(-dict="tests/fuzz/$t.dict")
  local begin rc=0
  begin=$(date +%s.%N)
  "$build/tests/fuzz/${t}_fuzz" "${dirs[@]}" "${dict[@]}" \
    -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -detect_leaks=1 -print_final_stats=1 \
    -artifact_prefix="$build/artifacts/$t-" > "$log" 2>&1 || rc=$?
  echo "fuzz.sh: wall $(awk -v a="$begin" -v b="$(date +%s.%N)" 'BEGIN { print b - a }') rc $rc" >> "$log"
}

for t in "${targets[@]}"; do
  [[ -x $build/tests/fuzz/${t}_fuzz ]] || { echo "fuzz.sh: no target $t" >&2; exit 2; }
done
running=0
for t in "${targets[@]}"; do
  if [[ $running -ge $parallel ]]; then
    wait -n || true
    running=$((running - 1))
  fi
  echo "fuzz.sh: $t for $seconds s" >&2
  run "$t" &
  running=$((running + 1))
done
wait

failed=0
printf '\n%-14s %12s %8s %10s  %s\n' target executions seconds 'exec/s' result
for t in "${targets[@]}"; do
  log=$build/logs/$t.log
  units=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)
  read -r wall rc < <(sed -n 's/^fuzz.sh: wall \(.*\) rc \(.*\)$/\1 \2/p' "$log")
  result=ok
  if [[ $rc != 0 ]]; then
    failed=1
    result="FAILED ($(grep -m1 -oE 'ERROR: [A-Za-z]+: [a-z-]+|ERROR: libFuzzer: [a-z -]+' "$log" || echo "exit $rc")):"
    result+=" $(sed -n 's/.*Test unit written to //p' "$log" | tail -1), log $log"
  fi
  printf '%-14s %12s %8.0f %10.0f  %s\n' "$t" "${units:-0}" "$wall" \
    "$(awk -v n="${units:-0}" -v s="$wall" 'BEGIN { print n / s }')" "$result"
done
exit $failed
