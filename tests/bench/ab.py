#!/usr/bin/python3
"""Same-run A/B of mpm_bench builds: runs each binary in turn, ROUNDS times (A, B, A, B, ...),
so that a shared machine's slow minutes fall on every build alike, and prints per scenario and
thread count the median and minimum ms per substep of each build, with the split of the
median run.

  tests/bench/ab.py ROUNDS SCENARIO "MPM_BENCH ARGS" BINARY [BINARY ...]
  tests/bench/ab.py 3 seed "--threads 1,2" build/tests/bench/mpm_bench /tmp/base/mpm_bench
  tests/bench/ab.py 2 all "--state-cache /tmp/seed-late.ckpt" build/tests/bench/mpm_bench old/mpm_bench

A baseline binary comes from building another commit (e.g. in a git worktree). Prints nothing
about which build is faster: read the medians; never a test.
"""
import re
import statistics
import subprocess
import sys

LINE = re.compile(r"(\S+)\s+threads=(\d+).*?([\d.]+) ms/substep.*\[(.*)\]")


def main(argv):
    if len(argv) < 5:
        sys.exit(__doc__)
    rounds, scenario, extra, binaries = int(argv[1]), argv[2], argv[3].split(), argv[4:]
    results = {}  # (binary, scenario line, threads) -> [(ms, split)]
    for _ in range(rounds):
        for binary in binaries:
            run = subprocess.run([binary, "--scenario", scenario] + extra, capture_output=True, text=True)
            if run.returncode != 0:
                sys.exit(f"{binary} failed ({run.returncode}):\n{run.stdout}{run.stderr}")
            for line in run.stdout.splitlines():
                m = LINE.match(line)
                if m:
                    results.setdefault((binary, m.group(1), int(m.group(2))), []).append(
                        (float(m.group(3)), m.group(4)))
    for key in sorted(results, key=lambda k: (k[1], k[2], binaries.index(k[0]))):
        runs = sorted(results[key])
        ms = [r[0] for r in runs]
        print(f"{key[1]:16s} threads={key[2]} {key[0]:40s} median {statistics.median(ms):8.3f}"
              f"  min {ms[0]:8.3f}  [{runs[len(runs) // 2][1]}]")


if __name__ == "__main__":
    main(sys.argv)
