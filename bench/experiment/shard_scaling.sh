#!/usr/bin/env bash
# Cost of the sharded experiment (README "Running on a cluster"): each stage's wall time per
# frame or footstep, and the join steps (thresholds, report) against the number of pieces.
# Shards run one after another here, so a stage's total is what N machines would split.
# Usage: bench/experiment/shard_scaling.sh [BIN] [WORK]   (default build/bin/trailpatch, /work/bench-work/shards)
set -euo pipefail
BIN=${1:-build/bin/trailpatch}
WORK=${2:-/work/bench-work/shards}
mkdir -p "$WORK"
BIN=$(realpath "$BIN")

now() { date +%s.%N; }
since() { awk -v a="$1" -v b="$(now)" 'BEGIN { printf "%.2f", b - a }'; }

# The paper-size study (832 frames, 839 footsteps on 514 frames), in pieces of `piece_frames`.
config() {
  cat > "$WORK/config_$1.json" <<JSON
{"recordings": [{"name": "t", "synth": {"frames": 832, "seed": 1, "terrain": "rocks", "subjects": 5, "passes": 3}}],
 "seed": 1, "threads": 2, "scene": "off", "piece_frames": $1}
JSON
  echo "$WORK/config_$1.json"
}

# Each piece_frames has its own DIR, so the first run there generates the data (untimed).
printf "%-12s %6s %9s %11s %9s %11s %9s\n" piece_frames pieces human_s thresholds_s auto_s report_s total_s
for pf in 514 128 32 8; do
  cfg=$(config "$pf")
  out="$WORK/out_$pf"
  rm -rf "$out/pieces" "$out/human" "$out/auto" "$out/report" "$out/thresholds.json"
  "$BIN" experiment "$cfg" --out "$out" --pieces > /dev/null  # Generates (or reuses) the data.
  pieces=$("$BIN" experiment "$cfg" --out "$out" --pieces | awk '$1 == "auto" { print $2 }')
  t0=$(now); "$BIN" experiment "$cfg" --out "$out" --stage human --shard 0/1 > /dev/null 2>&1; h=$(since "$t0")
  t0=$(now); "$BIN" experiment "$cfg" --out "$out" --stage thresholds > /dev/null 2>&1; th=$(since "$t0")
  t0=$(now); "$BIN" experiment "$cfg" --out "$out" --stage auto --shard 0/1 > /dev/null 2>&1; a=$(since "$t0")
  t0=$(now); "$BIN" experiment "$cfg" --out "$out" --stage report > /dev/null 2>&1; r=$(since "$t0")
  printf "%-12s %6s %9s %11s %9s %11s %9s\n" "$pf" "$pieces" "$h" "$th" "$a" "$r" \
    "$(awk -v a="$h" -v b="$th" -v c="$a" -v d="$r" 'BEGIN { printf "%.2f", a + b + c + d }')"
done
# The same study on one machine, no stages, its data already there (out_514's).
t0=$(now); "$BIN" experiment "$(config 514)" --out "$WORK/out_514" > /dev/null 2>&1
echo "one machine, no stages: $(since "$t0") s"
