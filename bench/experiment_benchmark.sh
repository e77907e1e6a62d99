#!/usr/bin/env bash
# Wall time of the whole `trailpatch experiment` (human patches, thresholds, auto on the same
# frames, report with Fig. 6 and the 3D scene) over the paper-size synthetic trail of
# datasets/synth_table1.json: 832 frames, 5 subjects x 3 passes. The recording is generated once
# (not timed); each timed run reuses it (experiment regenerates only when the synth parameters
# differ), so the figure is the experiment alone. Target: <= 15 s on 2 cores.
#
# Usage: bench/experiment_benchmark.sh [BUILD_DIR (default build)] [RUNS (default 3)]
# Env:   TRAILPATCH_BENCH_OUT (default ${TMPDIR:-/tmp}/trailpatch_bench_experiment), THREADS (default 2).
# Needs an X display for the scene; without one it starts itself under xvfb-run -a.
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD=${1:-build}
RUNS=${2:-3}
THREADS=${THREADS:-2}
OUT=${TRAILPATCH_BENCH_OUT:-${TMPDIR:-/tmp}/trailpatch_bench_experiment}
CLI="$BUILD/bin/trailpatch"
CONFIG=datasets/synth_table1.json

if [[ -z "${DISPLAY:-}" ]]; then
  command -v xvfb-run >/dev/null || { echo "experiment_benchmark: no DISPLAY and no xvfb-run (apt-get install xvfb xauth)" >&2; exit 1; }
  exec xvfb-run -a -s "-screen 0 1280x1024x24" "$0" "$@"
fi
[[ -x "$CLI" ]] || { echo "experiment_benchmark: $CLI not found (run scripts/build)" >&2; exit 1; }

# Generation (untimed): the first experiment run writes OUT/data/table1 and is discarded.
if ! "$CLI" experiment "$CONFIG" --out "$OUT" --threads "$THREADS" >"$OUT.warmup.log" 2>&1; then
  cat "$OUT.warmup.log" >&2
  exit 1
fi
grep -E '^experiment: ' "$OUT.warmup.log" | head -1
if ! grep -q '"rendered": true' "$OUT/report/report.json"; then
  echo "experiment_benchmark: the scene was not rendered: the timing would leave it out" >&2
  exit 1
fi

best=""
for ((i = 1; i <= RUNS; ++i)); do
  t0=$(date +%s%N)
  "$CLI" experiment "$CONFIG" --out "$OUT" --threads "$THREADS" >"$OUT.run.log" 2>&1 || { cat "$OUT.run.log" >&2; exit 1; }
  t1=$(date +%s%N)
  if grep -q 'generating' "$OUT.run.log"; then
    echo "experiment_benchmark: run $i regenerated the recording; the timing is void" >&2
    exit 1
  fi
  ms=$(((t1 - t0) / 1000000))
  printf 'run %d: %d.%03d s wall  (%s)\n' "$i" $((ms / 1000)) $((ms % 1000)) \
    "$(grep -E '^experiment: .* in ' "$OUT.run.log" | sed 's/^experiment: //')"
  if [[ -z "$best" ]] || ((ms < best)); then best=$ms; fi
done
printf 'experiment_benchmark: best of %d: %d.%03d s wall on %s threads (target <= 15 s), %s\n' \
  "$RUNS" $((best / 1000)) $((best % 1000)) "$THREADS" "$(grep -E 'human patches' "$OUT.run.log" | sed 's/ in .*//;s/^experiment: //')"
echo "experiment_benchmark: report at $OUT/report/index.html"
