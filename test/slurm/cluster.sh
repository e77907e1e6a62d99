#!/usr/bin/env bash
# A one-node Slurm cluster (Debian 12: slurm-wlm 22.05 + munge) for tests, run
# as root without systemd. Everything it writes lives under DIR.
#
#   eval "$(test/slurm/cluster.sh start DIR)"   # prints: export SLURM_CONF=DIR/slurm.conf
#   test/slurm/cluster.sh stop DIR              # idempotent; leaves nothing running
#
# Ports: TRAILPATCH_SLURM_PORT (default 6817) for slurmctld, the next one for
# slurmd; set it to run two clusters at once.
# Progress and errors go to stderr; stdout carries only the export line.
set -euo pipefail
export PATH="$PATH:/usr/sbin:/sbin"
HERE=$(cd "$(dirname "$0")" && pwd)
MUNGE_KEY=/etc/munge/munge.key
DAEMONS=(slurmd slurmctld munged)   # stop order; start is the reverse
CTLD_PORT=${TRAILPATCH_SLURM_PORT:-6817}
SLURMD_PORT=$((CTLD_PORT + 1))

die() { echo "cluster.sh: $*" >&2; exit 1; }
say() { echo "cluster.sh: $*" >&2; }

# Each binary and the Debian package that ships it.
check_tools() {
  local t
  for t in slurmctld:slurmctld slurmd:slurmd munged:munge sbatch:slurm-client; do
    command -v "${t%%:*}" >/dev/null || die "${t%%:*} not found: install Debian package" \
      "${t#*:} (apt-get install --no-install-recommends slurm-wlm munge)"
  done
}

pidfile() {   # pidfile NAME -> where that daemon writes its pid
  case $1 in munged) echo "$DIR/munge/munged.pid" ;; *) echo "$DIR/$1.pid" ;; esac
}

# pid of daemon NAME if it is running (not a zombie, and really NAME), else fail.
running_pid() {
  local pid stat comm
  pid=$(cat "$(pidfile "$1")" 2>/dev/null) || return 1
  read -r stat comm < <(ps -o stat=,comm= -p "$pid" 2>/dev/null) || return 1
  [[ $stat != Z* && $comm == "$1" ]] && echo "$pid"
}

# stop_daemon NAME: SIGTERM, up to 10 s of grace, then SIGKILL.
stop_daemon() {
  local pid i
  pid=$(running_pid "$1") || { rm -f "$(pidfile "$1")"; return 0; }
  kill "$pid" 2>/dev/null || true
  for ((i = 0; i < 100; i++)); do running_pid "$1" >/dev/null || break; sleep 0.1; done
  if running_pid "$1" >/dev/null; then
    say "$1 (pid $pid) ignored SIGTERM for 10 s: SIGKILL"
    kill -9 "$pid" 2>/dev/null || true
    for ((i = 0; i < 50; i++)); do running_pid "$1" >/dev/null || break; sleep 0.1; done
  fi
  rm -f "$(pidfile "$1")"
}

# Job steps (slurmstepd) outlive slurmd: cancel the jobs while slurmctld runs,
# then kill any slurmstepd still started by this cluster's slurmd.
stop_jobs() {
  local i pid
  if running_pid slurmctld >/dev/null; then
    squeue -h -o %A 2>/dev/null | xargs -r scancel 2>/dev/null || true
    for ((i = 0; i < 100; i++)); do
      [[ -z $(squeue -h -o %i 2>/dev/null) ]] && break; sleep 0.1
    done
  fi
  for pid in $(pgrep -x slurmstepd || true); do
    if grep -qzxF "SLURM_CONF=$SLURM_CONF" "/proc/$pid/environ" 2>/dev/null; then
      kill -9 "$pid" 2>/dev/null || true
    fi
  done
}

stop() {
  local d
  stop_jobs
  for d in "${DAEMONS[@]}"; do stop_daemon "$d"; done
}

# Does something listen on 127.0.0.1:PORT (another cluster's daemon)?
port_busy() { (exec 3<>"/dev/tcp/127.0.0.1/$1") 2>/dev/null; }

logs_tail() {
  local f
  for f in "$DIR/munge/munged.log" "$DIR/slurmctld.log" "$DIR/slurmd.log"; do
    [[ -f $f ]] && { echo "--- tail $f" >&2; tail -n 15 "$f" >&2; }
  done
  return 0
}

# Debian 12's munge postinst creates the key with mungekey; make one if it did not.
ensure_munge_key() {
  [[ -s $MUNGE_KEY ]] && return 0
  say "no $MUNGE_KEY: creating one"
  install -d -o munge -g munge -m 0700 "$(dirname "$MUNGE_KEY")"
  mungekey --create --keyfile="$MUNGE_KEY"
  chown munge:munge "$MUNGE_KEY"; chmod 0600 "$MUNGE_KEY"
}

# slurmd 22.05 initialises its cgroup plugin whatever the task and proctrack plugins are, so
# it needs the machine's cgroup filesystem at /sys/fs/cgroup. Every machine has it; a chroot
# whose /sys was bind-mounted without its submounts does not (and a cgroup2 mounted there by
# hand clashes with a v1 host's hierarchy: "Hybrid mode is not supported").
ensure_cgroup() {
  awk '$2 ~ "^/sys/fs/cgroup" { found = 1 } END { exit !found }' /proc/mounts ||
    die "slurmd needs the machine's cgroup filesystem at /sys/fs/cgroup, and none is mounted" \
      "(in a chroot: mount --rbind /sys DIR/sys)"
}

start() {
  local d sock="$DIR/munge/munge.socket.2" t0=$SECONDS state=""
  check_tools
  for d in "${DAEMONS[@]}"; do
    running_pid "$d" >/dev/null && die "$d already running for $DIR (pid" \
      "$(running_pid "$d")): run 'cluster.sh stop $DIR' first"
  done
  for d in "$CTLD_PORT" "$SLURMD_PORT"; do
    port_busy "$d" && die "port $d is in use (another Slurm cluster?):" \
      "stop it or set TRAILPATCH_SLURM_PORT"
  done
  (( ${#sock} < 108 )) || die "DIR too long: munge socket path $sock exceeds 107 bytes"
  ensure_munge_key
  ensure_cgroup

  # munged refuses a key not owned by its own user, so it runs as munge (like
  # the package's unit) with its socket, pid, log and seed in a munge-owned dir.
  install -d -o munge -g munge -m 0755 "$DIR/munge"
  install -d -m 0700 "$DIR/state" "$DIR/spool"
  sed -e "s|@DIR@|$DIR|g" -e "s|@CTLD_PORT@|$CTLD_PORT|g" \
    -e "s|@SLURMD_PORT@|$SLURMD_PORT|g" "$HERE/slurm.conf.in" >"$DIR/slurm.conf"

  runuser -u munge -- munged --socket="$sock" --pid-file="$DIR/munge/munged.pid" \
    --log-file="$DIR/munge/munged.log" --seed-file="$DIR/munge/munged.seed" ||
    { logs_tail; die "munged failed to start"; }
  munge -n -S "$sock" | unmunge -S "$sock" >/dev/null ||
    { logs_tail; stop; die "munge credential round trip failed"; }

  # -c: cold start, no jobs or node state from an earlier run in DIR.
  # -N localhost: slurmd is node "localhost" whatever the hostname is.
  slurmctld -c || { logs_tail; stop; die "slurmctld failed to start"; }
  slurmd -N localhost || { logs_tail; stop; die "slurmd failed to start"; }

  while (( SECONDS - t0 < 30 )); do
    for d in slurmctld slurmd; do   # a pid file whose daemon is gone: it died
      [[ -f $(pidfile $d) ]] && ! running_pid $d >/dev/null && state="$d exited"
    done
    [[ $state == *exited ]] && break
    state=$(sinfo -h -n localhost -o %T 2>/dev/null || true)
    [[ $state == idle || $state == inval || $state == drain* ]] && break
    sleep 0.5
  done
  if [[ $state != idle ]]; then
    say "node localhost not idle after $((SECONDS - t0)) s (state: '${state:-no answer}')"
    logs_tail; stop; exit 1
  fi
  say "cluster up in $((SECONDS - t0)) s (slurmctld pid $(running_pid slurmctld)," \
    "slurmd pid $(running_pid slurmd), munged pid $(running_pid munged))"
  echo "export SLURM_CONF=$SLURM_CONF"
}

[[ $# -eq 2 && ($1 == start || $1 == stop) ]] || die "usage: cluster.sh start|stop DIR"
[[ $(id -u) -eq 0 ]] || die "must run as root (daemons run as root/munge)"
[[ $1 == stop && ! -d $2 ]] && exit 0   # nothing was ever started there
mkdir -p "$2"
DIR=$(cd "$2" && pwd)
export SLURM_CONF="$DIR/slurm.conf"
"$1"
