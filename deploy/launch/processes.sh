# Sourced by deploy/launch.sh: the services' processes. Finding a free domain, starting a
# service (again), reaping and stopping them, the --keep-awake loops, the run's clock and its
# event record, and removing the /dev/shm files the run left. Uses launch.sh's globals (pid, rc,
# cmd, starts, spin_pids, domain, out, bin, scenario, clock, ... and die).

# A fresh domain: one no participant listens on. Participant i binds its metatraffic and user
# unicast ports 7400 + 250 d + 10 + 2i and + 11 + 2i together; a single port of the range may be
# any process's ephemeral socket (32768..60999 overlaps domains 102 and up), so only both ports
# of one participant count (tests/system/system_helpers.cpp applies the same rule).
domain_in_use() {
  local base=$((7400 + 250 * $1))
  ss -Huan 2>/dev/null | awk -v b=$base '{ n = split($4, a, ":"); p = a[n] + 0; if (p >= b + 10 && p < b + 250) bound[p] = 1 }
    END { for (p = b + 10; p + 1 < b + 250; p += 2) if ((p in bound) && ((p + 1) in bound)) exit 0; exit 1 }'
}
cleanup_shm() {
  # Files Fast DDS made during this run that no live process uses any more (a service that
  # was killed leaves its segments behind).
  # Port files of this run's domain (fastrtps_port<port>, ports 7400 + 250 d + 0..249) are ours
  # whenever they appeared.
  # "Uses" means maps or holds open: a segment's lock file (<segment>_el) is never mapped, only
  # held open and flock()ed by its owner; removing it under a live owner (say, a run beside this
  # one) would let others take the segment for dead.
  local f p lo=$((7400 + 250 * domain)) hi=$((7400 + 250 * domain + 249))
  local files in_use
  [ $shm_listed = 1 ] || return 0
  files=$(ls -1 /dev/shm 2>/dev/null | grep -E '^(fastrtps_|fast_datasharing_|sem\.fastrtps_)' || true)
  # Listed before the snapshot of what is in use: a file made in between is in use when seen.
  in_use=$({ find /proc/[0-9]*/fd -maxdepth 1 -lname '/dev/shm/*' -printf '%l\n' 2>/dev/null
             cat /proc/[0-9]*/maps 2>/dev/null | grep -o '/dev/shm/.*' || true; } | sort -u)
  for f in $files; do
    if [[ $f =~ ^(sem\.)?fastrtps_port([0-9]+) ]]; then
      p=${BASH_REMATCH[2]}
      { [ "$p" -ge $lo ] && [ "$p" -le $hi ]; } || continue
    elif grep -qxF "$f" <<<"$shm_before"; then
      continue
    fi
    if ! grep -qxF "/dev/shm/$f" <<<"$in_use"; then rm -f "/dev/shm/$f"; fi
  done
  shm_listed=0
}
# reap SVC: if SVC's process has ended, records its exit code in rc[SVC]; fails while it runs.
reap() {
  local code=0
  kill -0 "${pid[$1]}" 2>/dev/null && return 1
  wait "${pid[$1]}" || code=$?
  rc[$1]=$code
}
stop_all() {
  local s alive
  for s in "${!pid[@]}"; do
    if [ -z "${rc[$s]:-}" ]; then kill -TERM "${pid[$s]}" 2>/dev/null || true; fi
  done
  for _ in $(seq 1 30); do
    alive=0
    for s in "${!pid[@]}"; do
      if [ -z "${rc[$s]:-}" ] && ! reap "$s"; then alive=1; fi
    done
    [ $alive = 0 ] && return 0
    sleep 0.1
  done
  for s in "${!pid[@]}"; do
    if [ -z "${rc[$s]:-}" ]; then
      echo "launch.sh: $s did not stop within 3 s of SIGTERM: killed" >&2
      kill -KILL "${pid[$s]}" 2>/dev/null || true
      wait "${pid[$s]}" 2>/dev/null || true
      rc[$s]=137
    fi
  done
}
# --keep-awake's busy loops, one per CPU, named after the domain (ps shows gustguard-keep-awake-D).
start_spinners() {
  local i n
  n=$(nproc)
  for i in $(seq 1 "$n"); do
    chrt -i 0 bash -c 'while :; do :; done' "gustguard-keep-awake-$domain" </dev/null >/dev/null 2>&1 &
    spin_pids+=($!)
  done
  echo "launch.sh: --keep-awake: $n SCHED_IDLE busy loops" >&2
}
stop_spinners() {
  [ ${#spin_pids[@]} -gt 0 ] || return 0
  kill -KILL "${spin_pids[@]}" 2>/dev/null || true
  wait "${spin_pids[@]}" 2>/dev/null || true
  spin_pids=()
}
# start_service SVC: starts SVC (again), its output to DIR/logs/SVC.log (appended on a restart).
start_service() {
  local s=$1 n=${starts[$1]:-0}
  local -a args env
  args=("$bin/gustguard-$(exe_of "$s")" --scenario "$scenario" --domain "$domain" --clock "$clock" --log-level "$log_level")
  if [ "$s" = standby ]; then args+=(--standby); fi
  if [ $workers -gt 1 ]; then args+=(--workers "$workers"); fi
  # The logger is off the control path: at nice 19 it takes a core only when the controllers
  # leave one (its backlog waits in the reliable keep-all histories; decision 0009).
  if [ "$s" = logger ]; then args+=(--out "$out" --nice 19 --trajectory "$record_trajectory"); fi
  if [ "$s" = logger ] && [ "$n" -gt 0 ] && [ $logger_appends = 1 ]; then args+=(--append); fi
  # Realtime: the plant's own record of what it wrote, merged by the logger (decision 0024);
  # indi's of its commands and residues, the workers' of their plans, merged the same way.
  if [ "$clock" = realtime ] && [ $journal = 1 ]; then
    case "$s" in plant|indi|nmpc|standby) args+=(--journal "$out/journal") ;; esac
  fi
  if [ "$clock" = realtime ] && [ $rt = 1 ]; then
    case "$s" in plant) args+=(--rt-priority 80) ;; indi) args+=(--rt-priority 70) ;; bound|gustsensor) args+=(--rt-priority 60) ;; nmpc|standby) if [ "$worker_prio" -gt 0 ]; then args+=(--rt-priority "$worker_prio"); else args+=(--lock-memory); fi ;; esac
  fi
  # ip netns exec execs the service (same pid): signals and exit codes are the service's.
  if [ -n "${svc_netns[$s]:-}" ]; then args=(ip netns exec "${svc_netns[$s]}" "${args[@]}"); fi
  # taskset execs as well: affinity and pid carry over to the service.
  if [ -n "${svc_cpu[$s]:-}" ]; then args=(taskset -c "${svc_cpu[$s]}" "${args[@]}"); fi
  env=(FASTRTPS_DEFAULT_PROFILES_FILE="${svc_profiles[$s]}" GUSTGUARD_PARENT_PID=$$)
  if [ -n "${svc_participant[$s]}" ]; then env+=(GUSTGUARD_PARTICIPANT_PROFILE="${svc_participant[$s]}"); fi
  # A restarted service talks over UDP: after a SIGKILL, Fast DDS 2.9's shared-memory port of
  # the dead process leaves a new participant deaf to the others' shared-memory traffic (seen:
  # a restarted logger received nothing; over UDP it received every later sample).
  if [ "$n" -gt 0 ] && [ -z "${svc_participant[$s]}" ] && [ "${svc_profiles[$s]}" = "$deploy/qos/loopback.xml" ]; then
    env+=(GUSTGUARD_PARTICIPANT_PROFILE=gg.participant.loopback.udp)
  fi
  if [ "$n" = 0 ]; then
    env "${env[@]}" "${args[@]}" > "$out/logs/$s.log" 2>&1 &
  else
    echo "=== launch.sh: restart $n at t = $(since_start) s" >> "$out/logs/$s.log"
    env "${env[@]}" "${args[@]}" >> "$out/logs/$s.log" 2>&1 &
  fi
  pid[$s]=$!
  unset 'rc[$s]'
  starts[$s]=$((n + 1))
  cmd[$s]="${args[*]}"
  echo "$s ${pid[$s]} ${cmd[$s]}" >> "$out/services.txt"
}
now_ms() { local t=${EPOCHREALTIME/[.,]/}; echo $((t / 1000)); }
since_start() {  # [s] since the services were started, to the ms
  local ms=$(($(now_ms) - start_ms))
  printf '%d.%03d' $((ms / 1000)) $((ms % 1000))
}
describe_exit() {  # describe_exit CODE
  if [ "$1" -gt 128 ] && [ "$1" -lt 160 ]; then
    echo "killed by signal $(($1 - 128)) (SIG$(kill -l $(($1 - 128)) 2>/dev/null || echo '?'))"
  else
    echo "exit $1"
  fi
}
record() {  # record SERVICE EVENT CODE DETAIL
  local t
  t=$(since_start)
  events+=("$t"$'\t'"$(date -u +%Y-%m-%dT%H:%M:%S.%3NZ)"$'\t'"$1"$'\t'"$2"$'\t'"$3"$'\t'"$4")
  echo "launch.sh: t = $t s: $1 $2${4:+: $4}" >&2
}
