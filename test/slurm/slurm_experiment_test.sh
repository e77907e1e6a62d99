#!/usr/bin/env bash
# `trailpatch experiment --slurm --submit` on a real one-node Slurm cluster (cluster.sh):
#  1. the joined outputs of the Slurm run are byte-identical to a one-machine run into the same
#     DIR (outputs embed DIR, so the one-machine outputs are moved aside to REF first);
#  2. after losing one auto piece (its .sqlite and .done, as a task killed mid-way) and the
#     report, a resubmission reruns only that piece (the tasks' "N pieces run, M already done"
#     lines) and the outputs are still identical.
# usage: slurm_experiment_test.sh BIN_DIR     (fails, never skips, without Slurm)
set -euo pipefail
HERE=$(cd "$(dirname "$0")" && pwd)
BIN=$(cd "${1:?usage: slurm_experiment_test.sh BIN_DIR}" && pwd)/trailpatch
[[ -x $BIN ]] || { echo "FAIL: no $BIN" >&2; exit 1; }
export PATH="$PATH:/usr/sbin:/sbin"
T0=$SECONDS

CLUSTER=$(mktemp -d /tmp/tps.XXXX)   # short: the munge socket path must stay under 108 bytes
chmod 755 "$CLUSTER"                 # mktemp's 0700 would keep munged (user munge) out
WORK=$(mktemp -d /tmp/tpse.XXXX)
cleanup() {
  "$HERE/cluster.sh" stop "$CLUSTER" >/dev/null 2>&1 || true
  rm -rf "$CLUSTER"
}
trap cleanup EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
say() { echo "slurm_experiment: [$((SECONDS - T0)) s] $*"; }

# A free pair of ports (another test or person may run a cluster on the default ones).
port_busy() { (exec 3<>"/dev/tcp/127.0.0.1/$1") 2>/dev/null; }
port=${TRAILPATCH_SLURM_PORT:-6817}
for _ in $(seq 20); do
  port_busy "$port" || port_busy $((port + 1)) || break
  port=$((port + 10))
done
export TRAILPATCH_SLURM_PORT=$port
started=$("$HERE/cluster.sh" start "$CLUSTER") || fail "cluster.sh start $CLUSTER"
eval "$started"
say "cluster up in $CLUSTER (ports $port/$((port + 1)))"

CFG=$WORK/ci.json
DIR=$WORK/out
REF=$WORK/ref
cat >"$CFG" <<'JSON'
{"recordings": [{"name": "ci", "synth": {"frames": 40, "seed": 3, "terrain": "rocks", "subjects": 1, "passes": 1}}],
 "seed": 1, "threads": 1, "scene": "off", "piece_frames": 3}
JSON

# Waits until job $1 has ended (COMPLETED) and fails on any other end, or after $2 s, printing
# the state and the logs.
wait_job() {
  local id=$1 limit=$2 start=$SECONDS line state reason
  while :; do
    line=$(scontrol show job -o "$id" 2>/dev/null || true)
    state=$(sed -n 's/.*JobState=\([A-Z_]*\).*/\1/p' <<<"$line")
    reason=$(sed -n 's/.*Reason=\([A-Za-z_]*\).*/\1/p' <<<"$line")
    case "$state" in
      COMPLETED) return 0 ;;
      PENDING | RUNNING | CONFIGURING | COMPLETING | "") ;;
      *) break ;;
    esac
    [[ $reason == DependencyNeverSatisfied ]] && break
    ((SECONDS - start < limit)) || { state="$state (timeout after $limit s)"; break; }
    sleep 1
  done
  squeue -a -o '%i %j %T %r' >&2 || true
  tail -n 5 "$DIR"/slurm/*.log >&2 || true
  fail "job $id: $state${reason:+ ($reason)}"
}

# Every file of REF (but the timings) is in DIR with the same bytes, and DIR has no other
# outputs than data/, slurm/, pieces/ and the timings.
compare() {
  local n=0 f
  while IFS= read -r f; do
    cmp "$REF/$f" "$DIR/$f" || fail "$1: $f differs from the one-machine run's"
    n=$((n + 1))
  done < <(cd "$REF" && find . -type f ! -name '*.timings.json' | sort)
  ((n > 0)) || fail "$1: nothing to compare in $REF"
  while IFS= read -r f; do
    [[ -e $REF/$f ]] || fail "$1: $f is in the Slurm run but not in the one-machine run"
  done < <(cd "$DIR" && find . -type f ! -name '*.timings.json' ! -path './data/*' ! -path './slurm/*' \
                                  ! -path './pieces/*' | sort)
  say "$1: $n files identical to the one-machine run's"
}

# Sum of "N pieces run, M already done" over the logs of one stage: "RUN DONE TASKS".
pieces_of() {
  cat "$DIR"/slurm/"$1"-*.log | sed -n 's/.*: \([0-9]*\) pieces run, \([0-9]*\) already done$/\1 \2/p' |
    awk '{r += $1; d += $2; n++} END {print r + 0, d + 0, n + 0}'
}

# Submits and waits for the report job; prints the report job's id.
submit() {
  local out id
  out=$("$BIN" experiment "$CFG" --out "$DIR" --slurm --submit --shards 3 --cpus-per-task 1) ||
    fail "submit: $out"
  echo "$out" >&2
  id=$(sed -n 's/^slurm: report job \([0-9]*\);.*/\1/p' <<<"$out")
  [[ -n $id ]] || fail "no report job id in: $out"
  wait_job "$id" 300
}

# --- the one-machine reference, in the same DIR --------------------------------------------
"$BIN" experiment "$CFG" --out "$DIR" >"$WORK/one_machine.log" 2>&1 || { cat "$WORK/one_machine.log"; fail "one-machine run"; }
mkdir "$REF"
for f in "$DIR"/* "$DIR"/.[!.]*; do
  [[ -e $f && $(basename "$f") != data ]] && mv "$f" "$REF/"
done
read -r HUMAN_PIECES AUTO_PIECES < <("$BIN" experiment "$CFG" --out "$DIR" --pieces | awk '{print $2}' | paste -sd' ')
say "one-machine run done; $HUMAN_PIECES human, $AUTO_PIECES auto pieces"
((AUTO_PIECES >= 2)) || fail "expected at least 2 auto pieces, got $AUTO_PIECES"

# --- 1. a fresh Slurm run --------------------------------------------------------------------
submit
for s in human.sbatch thresholds.sbatch auto.sbatch report.sbatch submit.sh; do
  [[ -f $DIR/slurm/$s ]] || fail "no DIR/slurm/$s"
done
read -r run done tasks < <(pieces_of human)
[[ "$run $done $tasks" == "$HUMAN_PIECES 0 3" ]] || fail "human: $run run, $done done in $tasks tasks (expected $HUMAN_PIECES 0 3)"
read -r run done tasks < <(pieces_of auto)
[[ "$run $done $tasks" == "$AUTO_PIECES 0 3" ]] || fail "auto: $run run, $done done in $tasks tasks (expected $AUTO_PIECES 0 3)"
ls "$DIR"/slurm/thresholds-*.log "$DIR"/slurm/report-*.log >/dev/null || fail "no thresholds or report log"
compare "first run"

# --- 2. one auto piece lost: the resubmission reruns it alone --------------------------------
victim=$(ls "$DIR"/pieces/auto/*.sqlite | sed -n 2p)
rm -f "$victim" "$victim.done" "$DIR/experiment.json"
rm -rf "$DIR/report"
status=$("$BIN" experiment "$CFG" --out "$DIR" --status)
grep -q "^auto .* $(basename "$victim" .sqlite) *missing" <<<"$status" || { echo "$status"; fail "--status does not show $(basename "$victim") missing"; }
mkdir "$DIR/slurm/run1" && mv "$DIR"/slurm/*.log "$DIR/slurm/run1/"
submit
read -r run done tasks < <(pieces_of human)
[[ "$run $done $tasks" == "0 $HUMAN_PIECES 3" ]] || fail "rerun human: $run run, $done done in $tasks tasks (expected 0 $HUMAN_PIECES 3)"
read -r run done tasks < <(pieces_of auto)
[[ "$run $done $tasks" == "1 $((AUTO_PIECES - 1)) 3" ]] || fail "rerun auto: $run run, $done done in $tasks tasks (expected 1 $((AUTO_PIECES - 1)) 3)"
[[ -f $victim && -f $victim.done ]] || fail "$victim not remade"
status=$("$BIN" experiment "$CFG" --out "$DIR" --status)
grep -q "pieces and steps done" <<<"$status" && ! grep -Eq ' (missing|failed|stale)( |$)' <<<"$status" ||
  { echo "$status"; fail "--status after the rerun"; }
compare "rerun of $(basename "$victim")"

say "passed"
rm -rf "$WORK"
