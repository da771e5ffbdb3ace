# shellcheck shell=bash
# Shared by the cluster tests (sourced): the checks on a recipe's outputs, a one-node Slurm cluster
# on this machine and an sshd for two "hosts", each configured and run inside a temporary folder
# (docs/evaluation.md). The caller sets repo, the checkout's root.

die() { echo "FAIL: $*" >&2; exit 1; }
say() { echo "cluster test: $*" >&2; }

need() {
  local c
  for c in "$@"; do
    command -v "$c" >/dev/null || die "$c not found: install the cluster group (scripts/setup cluster)"
  done
}

# docs/evaluation.md shows each recipe file whole, in the first fenced block after the line that
# begins with the file's name in backticks: fail when that block and the file differ.
check_docs_show() {
  local file=$1 doc=${repo:?}/docs/evaluation.md
  awk -v name="\`$file\`" '
    index($0, name) == 1 { found = 1; next }
    found == 1 && /^```/ { found = 2; next }
    found == 2 && /^```/ { exit }
    found == 2 { print }' "$doc" | diff -u - "$repo/$file" >&2 ||
    die "docs/evaluation.md does not show $file as it is (diff above: - docs, + file)"
}

# An evaluation JSON without its timing fields (the ⏱ fields of docs/eval-format.md) and the list of
# merged shards: what must equal between a merge and the same evaluation run unsharded.
untimed() {
  jq 'del(.jobs, .wall_seconds, .episodes_per_second, .merged_from)
      | .planners |= map_values(del(.tick_ms_median, .tick_ms_p99, .episodes_per_second))
      | .trials_detail |= map(del(.tick_ms_median, .tick_ms_p99, .episode_ms))' "$1"
}

# Fails unless MERGED equals REFERENCE in every non-timing field, for TRIALS trials of PLANNERS
# planners merged from SHARDS shard files.
check_merge_equals_unsharded() {
  local merged=$1 reference=$2 trials=$3 planners=$4 shards=$5
  [ "$(jq '.merged_from | length' "$merged")" = "$shards" ] || die "$merged: not merged from $shards shards"
  [ "$(jq .trials_completed "$merged")" = "$trials" ] || die "$merged: not $trials trials"
  untimed "$reference" >"$reference.untimed"
  untimed "$merged" >"$merged.untimed"
  # Guard the filter: it must keep every (trial, planner) record.
  [ "$(jq '.trials_detail | length' "$merged.untimed")" = $((trials * planners)) ] ||
    die "$merged: not $((trials * planners)) episodes once the timings are dropped"
  diff -u "$reference.untimed" "$merged.untimed" >&2 ||
    die "$merged differs from the unsharded $reference outside the timing fields (diff above)"
}

# Fails unless shard I of N holds the trials i < TRIALS with i % N == I: its index, count and the
# number of them, counted here.
check_shard() {
  local file=$1 index=$2 count=$3 trials=$4 i expected=0
  [ -f "$file" ] || die "$file: missing"
  for ((i = index; i < trials; i += count)); do expected=$((expected + 1)); done
  [ "$(jq -c '[.shard.index, .shard.count, .trials_completed, .interrupted]' "$file")" = \
    "[$index,$count,$expected,false]" ] ||
    die "$file: expected shard $index/$count with $expected trials, not interrupted"
}

# A port nothing listens on, below Linux's ephemeral range (32768-60999) so no outgoing connection
# takes it meanwhile.
free_port() {
  local p
  while :; do
    p=$((20000 + RANDOM % 12000))
    (exec 3<>"/dev/tcp/127.0.0.1/$p") 2>/dev/null || { echo "$p"; return; }
  done
}

# Polls COMMAND until it succeeds, for at most SECONDS while the daemon PID runs; fails naming WHAT
# and showing the end of LOG.
wait_for() {
  local what=$1 seconds=$2 pid=$3 log=$4; shift 4
  local deadline=$((SECONDS + seconds))
  until "$@" >/dev/null 2>&1; do
    if ! kill -0 "$pid" 2>/dev/null; then
      tail -n 20 "$log" >&2
      die "$what exited (the end of $log above)"
    fi
    if [ $SECONDS -ge $deadline ]; then
      tail -n 20 "$log" >&2
      die "$what not ready after $seconds s (the end of $log above)"
    fi
    sleep 0.2
  done
}

# Ends PID (a daemon this test started) with SIGTERM, then SIGKILL after 10 s.
stop_pid() {
  local pid=$1 i
  kill -0 "$pid" 2>/dev/null || return 0
  kill -TERM "$pid" 2>/dev/null || true
  for ((i = 0; i < 50; i++)); do kill -0 "$pid" 2>/dev/null || return 0; sleep 0.2; done
  kill -KILL "$pid" 2>/dev/null || true
}

# --- A one-node Slurm cluster in DIR -------------------------------------------------------------
# munged with its own key and socket, slurmctld and slurmd, in the foreground as children of this
# shell, every file under DIR (whose parents everyone may enter), listening on 127.0.0.1 only. The
# node has this machine's CPUs.
# This machine's sandbox (gVisor) mounts cgroup v1 hierarchies whose controllers lack their files
# (no freezer.state): Slurm's cgroup plugins fail there ("cgroup namespace 'freezer' not mounted"),
# so processes are tracked by parent pid (proctrack/linuxproc) and tasks are not bound (task/none).
slurm_pids=()

start_slurm() {
  local dir=$1 user ctld_port slurmd_port
  user=$(id -un)
  ctld_port=$(free_port)
  slurmd_port=$(free_port)
  while [ "$slurmd_port" = "$ctld_port" ]; do slurmd_port=$(free_port); done
  mkdir -p "$dir"/{state,spool,log}
  # munged refuses a socket in a folder that not everyone may enter (mktemp -d makes them 0700):
  # the caller makes DIR's parents so, this makes DIR.
  chmod 755 "$dir"
  mkdir -m 755 "$dir/munge"
  mungekey --create --keyfile="$dir/munge/munge.key"
  munged --foreground --socket="$dir/munge/socket" --key-file="$dir/munge/munge.key" \
    --pid-file="$dir/munge/munged.pid" --seed-file="$dir/munge/munged.seed" \
    --log-file="$dir/log/munged.log" >"$dir/log/munged.out" 2>&1 &
  slurm_pids+=($!)
  wait_for munged 20 $! "$dir/log/munged.out" \
    bash -c "munge -n -S '$dir/munge/socket' | unmunge -S '$dir/munge/socket'"

  cat >"$dir/slurm.conf" <<EOF
ClusterName=bc-test
SlurmctldHost=localhost(127.0.0.1)
SlurmctldPort=$ctld_port
SlurmdPort=$slurmd_port
CommunicationParameters=NoCtldInAddrAny,NoInAddrAny
SlurmUser=$user
SlurmdUser=$user
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$dir/munge/socket
StateSaveLocation=$dir/state
SlurmdSpoolDir=$dir/spool
SlurmctldPidFile=$dir/slurmctld.pid
SlurmdPidFile=$dir/slurmd.pid
SlurmctldLogFile=$dir/log/slurmctld.log
SlurmdLogFile=$dir/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
MpiDefault=none
MailProg=/bin/true
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
ReturnToService=2
DependencyParameters=kill_invalid_depend
NodeName=bc-node NodeAddr=127.0.0.1 NodeHostname=localhost CPUs=$(nproc) State=UNKNOWN
PartitionName=test Nodes=bc-node Default=YES MaxTime=INFINITE State=UP
EOF
  export SLURM_CONF=$dir/slurm.conf
  slurmctld -D >"$dir/log/slurmctld.out" 2>&1 &
  slurm_pids+=($!)
  wait_for slurmctld 30 $! "$dir/log/slurmctld.log" scontrol ping
  slurmd -D -N bc-node >"$dir/log/slurmd.out" 2>&1 &
  slurm_pids+=($!)
  # shellcheck disable=SC2016 # expanded by that bash, at each poll
  wait_for "the node" 30 $! "$dir/log/slurmd.log" bash -c '[ "$(sinfo -h -N -o %t)" = idle ]'
}

# Cancels what is left in the queue (the job processes end through slurmd), then stops the daemons
# in reverse order. Safe to call twice and after a partial start.
stop_slurm() {
  local i
  if [ ${#slurm_pids[@]} -ge 2 ] && kill -0 "${slurm_pids[1]}" 2>/dev/null; then
    scancel --user="$(id -un)" 2>/dev/null || true
    for ((i = 0; i < 100; i++)); do
      [ -z "$(squeue -h -o %i 2>/dev/null)" ] && break
      sleep 0.2
    done
  fi
  for ((i = ${#slurm_pids[@]} - 1; i >= 0; i--)); do stop_pid "${slurm_pids[i]}"; done
}

# Fails if a daemon of start_slurm still runs.
check_slurm_stopped() {
  local pid
  for pid in "${slurm_pids[@]}"; do
    ! kill -0 "$pid" 2>/dev/null || die "daemon $pid still runs after stop_slurm"
  done
}

# JobState and ExitCode of every record of job JID (one per array task): "COMPLETED 0:0" lines.
job_states() {
  scontrol show job -o "$1" | sed -E 's/.*JobState=([A-Z_]+).*ExitCode=([0-9:]+).*/\1 \2/'
}

# Waits until job JID left the queue's active states, for at most SECONDS.
wait_job() {
  local jid=$1 seconds=$2 deadline=$((SECONDS + $2))
  while job_states "$jid" | grep -qE '^(PENDING|CONFIGURING|RUNNING|COMPLETING|REQUEUED|RESIZING|SUSPENDED) '; do
    [ $SECONDS -lt $deadline ] ||
      die "job $jid not finished after $seconds s; the queue: $(squeue -h -o '%i %T %r' | tr '\n' ',')"
    sleep 0.5
  done
}

# --- Two ssh "hosts" for GNU parallel ------------------------------------------------------------
# sshd on a free port of 127.0.0.1 with its own host key, and in DIR a client config naming two hosts,
# bc-host1 and bc-host2, both this sshd, logged into with a key of DIR as the current user. Remote
# commands get BINDIR first on their PATH, as if balloon were installed there.
sshd_pid=

start_sshd() {
  local dir=$1 bindir=$2 port sshd
  sshd=$(command -v sshd || echo /usr/sbin/sshd)
  port=$(free_port)
  mkdir -m 700 "$dir"
  ssh-keygen -q -t ed25519 -N '' -f "$dir/host_key"
  ssh-keygen -q -t ed25519 -N '' -f "$dir/user_key"
  cp "$dir/user_key.pub" "$dir/authorized_keys"
  # StrictModes would refuse keys under /tmp, a folder everyone may write to.
  cat >"$dir/sshd_config" <<EOF2
Port $port
ListenAddress 127.0.0.1
HostKey $dir/host_key
AuthorizedKeysFile $dir/authorized_keys
PidFile $dir/sshd.pid
PasswordAuthentication no
KbdInteractiveAuthentication no
PermitRootLogin prohibit-password
StrictModes no
SetEnv PATH=$bindir:/usr/local/bin:/usr/bin:/bin
EOF2
  cat >"$dir/config" <<EOF2
Host bc-host1 bc-host2
  HostName 127.0.0.1
  Port $port
  User $(id -un)
  IdentityFile $dir/user_key
  IdentitiesOnly yes
  UserKnownHostsFile $dir/known_hosts
  StrictHostKeyChecking yes
  BatchMode yes
EOF2
  echo "[127.0.0.1]:$port $(cut -d' ' -f1,2 "$dir/host_key.pub")" >"$dir/known_hosts"
  # sshd's privilege separation needs this folder; Debian's service creates it when it starts.
  [ -d /run/sshd ] || mkdir -m 755 /run/sshd
  # sshd re-executes itself for each connection, so it must be started by its absolute path.
  "$sshd" -D -e -f "$dir/sshd_config" >"$dir/sshd.log" 2>&1 &
  sshd_pid=$!
  wait_for sshd 30 $sshd_pid "$dir/sshd.log" ssh -F "$dir/config" bc-host1 true
}
