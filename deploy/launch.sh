#!/usr/bin/env bash
# Runs one scenario distributed: the five gustguard services over Fast DDS on this machine
# (loopback and shared memory, unless FASTRTPS_DEFAULT_PROFILES_FILE or --qos-of give another
# profile), on a domain no other run is using; or this host's part of a run across hosts.
#
#   deploy/launch.sh --scenario FILE --out DIR [--clock lockstep|realtime] [--domain N]
#                    [--bin DIR] [--services plant,logger,...] [--log-level LEVEL] [--no-rt] [--no-journal]
#                    [--qos-of svc=FILE[,svc=FILE]] [--netns-of svc=NS[,svc=NS]] [--keep-awake]
#                    [--worker-priority P] [--pin|--no-pin] [--restart LIST] [--restart-delay-s S]
#                    [--secure [--certs DIR]] [--standby] [--view [PORT]]
#                    [--trajectory yes|no|auto] [--compress yes|no|auto]
#                    [--write-run-file F] [--run-file F [--only LIST]]
#                    [--address ADDR [--discovery-server SADDR[:PORT] | --start-discovery-server [PORT]
#                     | --peer ADDR[,ADDR]]]
#
# A run across hosts (docs/architecture.md, "Several hosts"): each host's launcher starts that
# host's services (--services, or --only: the same). --write-run-file F writes the run's domain,
# run key, scenario (name and sha256), clock and security into F once the domain is chosen (mode
# 0600; give it to the other host over ssh); --run-file F takes them from F instead of options
# (the scenario from this launcher's scenarios/ unless --scenario FILE is given, and refused if
# its contents differ), and joins the domain, which the other host's services already use.
# --address ADDR (this host's IPv4 address on the run's interface) with --discovery-server
# SADDR[:PORT] (a running Fast DDS Discovery Server) or --start-discovery-server [PORT] (this
# launcher starts one on ADDR, default port 11811) or --peer ADDR,... (the other hosts; the way
# for --secure): this host's services discover the others through it, UDPv4 on ADDR only, no
# shared memory, no multicast (profile DIR/qos/host.xml); the run file carries the discovery, so
# the other host gives only --address (deploy/launch/discovery.sh).
# The record: before anything starts, the logger states the size of the run's record (log.db
# and trajectory.csv, per hour and for this run, from the scenario) and launch.sh refuses a run
# whose record cannot fit on --out's disk (exit 2), warns when it leaves little to spare.
# --trajectory: write DIR/trajectory.csv (default auto: for runs of at most 600 s; longer ones
# keep log.db as the record, `gustguard-logger --scenario FILE --rebuild DIR` writes the file);
# --compress: log.db to log.db.zst after the run (zstd -3, 2.1 x smaller; auto: runs longer
# than 600 s). docs/decisions/0021-record-for-long-runs.md.
# A scenario with duration_s: until_stopped (realtime) runs until SIGINT/SIGTERM: the first one
# ends the run at the plant's next tick and the record is closed as at a planned end (exit 0); a
# second one stops everything at once (docs/architecture.md, "Long runs").
# --view [PORT]: gustguard-bridge on the run's domain, the run live in a browser and in Foxglove
# on 127.0.0.1:PORT (default 8765, 0: any free one; DIR/logs/bridge.log says which);
# docs/viewing.md.
# --standby adds a second NMPC worker, `gustguard-nmpc --standby` (service "standby", on the
# worker's CPU and priority), and tells every service the run has two (--workers 2): one worker's
# plans drive indi, the other's take over when it stops (docs/architecture.md, "Standby worker").
# --qos-of gives a service a profile of its own (default: FASTRTPS_DEFAULT_PROFILES_FILE, else
# deploy/qos/loopback.xml); --netns-of starts it with `ip netns exec NS` (root; see
# docs/architecture.md "Several hosts" and deploy/qos/make-multihost.sh).
# --keep-awake (realtime only): one SCHED_IDLE busy loop per CPU for the run, so that no vCPU
# halts; on a VM a halted vCPU wakes late (docs/architecture.md, "Keeping the CPUs awake"). It
# takes every idle cycle of the machine, and never a cycle another task wants.
# Realtime runs put plant, indi, bound, the gust sensor and the NMPC worker on SCHED_FIFO (80, 70,
# 60, 60, 50; --no-rt:
# all at normal priority; --worker-priority P: the worker at P, 0 for normal priority). A solve
# stops at its budget (8 ms of each 10), so the worker leaves a CPU at least a fifth of the
# time. The logger stays at normal priority, at nice 19 in both clocks.
# Realtime runs also give the plant, indi and the workers a journal (DIR/journal/): each one's own
# record of every state and truth, command and residue, plan it wrote, filled into log.db by the
# logger where the network lost samples, so the record is complete however loaded the machine (docs/decisions/0024-journal-beside-the-network.md;
# --no-journal: the network's record only).
# Realtime runs also pin (on two CPUs or more; --no-pin: they float, --pin: fail without two):
# plant, indi, bound and the gust sensor on the first CPU this script may use, the worker on the second, the
# logger anywhere. indi is then woken on the plant's CPU, not through another CPU's interrupt,
# and the worker has a CPU of its own (docs/architecture.md, "Pinning").
# --secure (or the scenario's security.dds: true): DDS Security, each service authenticated by a
# certificate of its own and allowed to publish only its own topics; new certificates in
# DIR/security, or those of --certs DIR (deploy/security/make-certs.sh; docs/security.md).
# Supervision: the run lasts as long as the plant. A service that dies before the plant ended (a
# non-zero exit or a signal) is an event of the run, logged with its time: with --restart LIST
# (e.g. nmpc,logger; not plant) it is started again after --restart-delay-s S (default 0.5; a
# restarted logger continues log.db with --append), otherwise it stays lost. Every service gets
# GUSTGUARD_PARENT_PID (this script) and stops on its own when this script is gone, and
# GUSTGUARD_RUN_KEY (fresh per run unless given): only samples of the run's proven writers act.
# Waits for the plant to finish, lets the others finish (they exit on the end of the run; the
# logger, which writes the outputs, up to 120 s and 30 s more per 10 minutes of run, the others
# 15 s), then writes DIR/manifest.json
# (the logger's, plus each service's host, command line, exit code, starts and log),
# DIR/supervision.json (every death and restart with its time, what was lost) and merges the
# latter into summary.json as "supervision". DIR holds log.db, trajectory.csv, summary.json and
# logs/ (a restarted service appends to its log).
# Exit codes: 0 every service ran to the end; 1 the run failed (the plant failed, or the logger
# had not written the outputs 120 s after the run and was stopped; each is named); 2 bad
# options, scenario or QoS profile (each service checks its own with --check-config before
# anything starts: nothing runs, nothing is written outside DIR); 3 the plant ran to the end but
# a service died during the run (restarted or not: summary.json "supervision" says which, when,
# and what was lost); 4 every service ran to the end but the run's record is incomplete
# (summary.json "distributed": "record_complete" false, "missing" says what and how much: truth
# rows, state seqs, the first gaps; the trajectory's figures are then under "over_gaps" only);
# 130 interrupted. Leaves no process and no /dev/shm file of its own
# behind, also when it fails or is interrupted.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/.." && pwd)
# $deploy: the directory of this script and its data (launch/, security/, qos/, scenarios/):
# deploy/ of a checkout, or P/share/gustguard of an installed prefix, whose programs are in
# P/bin (docs/architecture.md, "Several hosts"); a checkout's are in build/bin.
deploy=$here
if [ "$(basename "$here")" = gustguard ] && [ "$(basename "$root")" = share ]; then
  default_bin=$(cd "$root/.." && pwd)/bin
else
  default_bin=$root/build/bin
fi

scenario="" out="" clock=lockstep domain="" log_level=info rt=1
bin="${GUSTGUARD_BIN:-$default_bin}"
services="logger,bound,nmpc,indi,plant"
qos_of="" netns_of="" keep_awake=0 worker_prio=50 pin=auto restart="" restart_delay=0.5
secure=0 certs="" standby=0 view=""
run_file="" write_run_file="" clock_given=0
address="" discovery="" start_ds="" peers=""
record_trajectory=auto record_compress=auto logger_wait_s=120
journal=1
usage() { awk 'NR > 1 && /^#/ { sub(/^# ?/, ""); print; next } NR > 1 { exit }' "$0"; }
die() { echo "launch.sh: $*" >&2; exit 2; }
while [ $# -gt 0 ]; do
  case "$1" in
    --scenario|--out|--clock|--domain|--bin|--services|--log-level|--worker-priority|--qos-of|--netns-of|--restart|--restart-delay-s|--certs|--trajectory|--compress|--run-file|--write-run-file|--only|--address|--discovery-server|--peer)
      [ $# -ge 2 ] || die "$1 needs a value (--help lists the options)" ;;
  esac
  case "$1" in
    --scenario) scenario=$2; shift 2 ;;
    --out) out=$2; shift 2 ;;
    --clock) clock=$2; clock_given=1; shift 2 ;;
    --domain) domain=$2; shift 2 ;;
    --bin) bin=$2; shift 2 ;;
    --services|--only) services=$2; shift 2 ;;
    --run-file) run_file=$2; shift 2 ;;
    --write-run-file) write_run_file=$2; shift 2 ;;
    --address) address=$2; shift 2 ;;
    --discovery-server) discovery=$2; shift 2 ;;
    --peer) peers=$2; shift 2 ;;
    --start-discovery-server) if [[ ${2:-} =~ ^[0-9]+$ ]]; then start_ds=$2; shift 2; else start_ds=11811; shift; fi ;;
    --log-level) log_level=$2; shift 2 ;;
    --no-rt) rt=0; shift ;;
    --no-journal) journal=0; shift ;;
    --standby) standby=1; shift ;;
    --view) if [[ ${2:-} =~ ^[0-9]+$ ]]; then view=$2; shift 2; else view=8765; shift; fi ;;
    --keep-awake) keep_awake=1; shift ;;
    --worker-priority) worker_prio=$2; shift 2 ;;
    --pin) pin=1; shift ;;
    --no-pin) pin=0; shift ;;
    --qos-of) qos_of=$2; shift 2 ;;
    --netns-of) netns_of=$2; shift 2 ;;
    --secure) secure=1; shift ;;
    --certs) certs=$2; secure=1; shift 2 ;;
    --restart) restart=$2; shift 2 ;;
    --restart-delay-s) restart_delay=$2; shift 2 ;;
    --trajectory) record_trajectory=$2; shift 2 ;;
    --compress) record_compress=$2; shift 2 ;;
    -h|--help) usage; exit 0 ;;
    *) usage >&2; die "unknown argument '$1'" ;;
  esac
done
. "$deploy/launch/run-file.sh"
. "$deploy/launch/discovery.sh"
if [ -n "$run_file" ]; then read_run_file "$run_file"; fi
[ -n "$scenario" ] || die "--scenario FILE is required (--help lists the options)"
[ -n "$out" ] || die "--out DIR is required (--help lists the options)"
[ -e "$scenario" ] || die "--scenario $scenario: no such file"
[ -f "$scenario" ] || die "--scenario $scenario: not a file (a directory?)"
[ -r "$scenario" ] || die "--scenario $scenario: not readable"
case "$clock" in lockstep|realtime) ;; *) die "--clock takes lockstep or realtime, not '$clock'" ;; esac
case "$record_trajectory" in yes|no|auto) ;; *) die "--trajectory takes yes, no or auto, not '$record_trajectory'" ;; esac
case "$record_compress" in yes|no|auto) ;; *) die "--compress takes yes, no or auto, not '$record_compress'" ;; esac
# A DDS domain id: the RTPS ports 7400 + 250 d + 0..249 must be below 65536.
[[ $domain =~ ^[0-9]{0,3}$ ]] && { [ -z "$domain" ] || [ "$domain" -le 232 ]; } ||
  die "--domain takes a DDS domain id 0..232, not '$domain'"
[ -z "$domain" ] || domain=$((10#$domain))
case "$log_level" in trace|debug|info|warn|error|critical|off) ;;
  *) die "--log-level takes trace, debug, info, warn, error, critical or off, not '$log_level'" ;; esac
[[ $worker_prio =~ ^[0-9]{1,2}$ ]] || die "--worker-priority takes 0..99, not '$worker_prio'"
[ -z "$certs" ] || [ -d "$certs" ] ||
  die "--certs $certs: not a directory (deploy/security/make-certs.sh OUTDIR makes one)"
. "$deploy/security/launch-secure.sh"
. "$deploy/launch/processes.sh"
. "$deploy/launch/outputs.sh"
. "$deploy/launch/record.sh"
if scenario_requires_security "$scenario"; then secure=1; fi
. "$here/view/launch-view.sh"
if [ -n "$view" ]; then check_view; fi
if [ $keep_awake = 1 ] && [ "$clock" != realtime ]; then
  die "--keep-awake is for --clock realtime (in lockstep the loops only slowed the run)"
fi
if [ $pin = 1 ] && [ "$clock" != realtime ]; then
  die "--pin is for --clock realtime (lockstep was slower pinned: docs/architecture.md)"
fi
# The services: known names, each once.
known_services=" logger bound nmpc indi plant "
IFS=, read -r -a svc_list <<< "$services"
[ ${#svc_list[@]} -gt 0 ] || die "--services lists none of: $known_services"
declare -A seen=()
for s in "${svc_list[@]}"; do
  [[ $known_services == *" $s "* ]] || die "--services: '$s' is not one of:$known_services"
  [ -z "${seen[$s]:-}" ] || die "--services: '$s' given twice"
  seen[$s]=1
done
# --standby: a second worker (gustguard-nmpc --standby, service "standby"); every service is told
# the run has two (--workers 2).
workers=1
if [ $standby = 1 ]; then
  [ -n "${seen[nmpc]:-}" ] || die "--standby needs the nmpc worker in --services"
  svc_list+=(standby); seen[standby]=1; services="$services,standby"; workers=2
fi
# A scenario with a gust sensor (sensors.gust_preview, scheme preview_nmpc): its service,
# gustguard-gustsensor, beside the worker (the sensor itself says whether the scenario has one).
if [ -n "${seen[nmpc]:-}" ] && [ -x "$bin/gustguard-gustsensor" ] &&
   "$bin/gustguard-gustsensor" --scenario "$scenario" --in-scenario --log-level off > /dev/null 2>&1; then
  svc_list+=(gustsensor); seen[gustsensor]=1; services="$services,gustsensor"
fi
exe_of() { if [ "$1" = standby ]; then echo nmpc; else echo "$1"; fi; }
# --restart: services of this run, not the plant (the run is the plant's).
declare -A restartable=()
if [ -n "$restart" ]; then
  IFS=, read -r -a restart_list <<< "$restart"
  for s in "${restart_list[@]}"; do
    [ -n "${seen[$s]:-}" ] || die "--restart: '$s' is not one of --services $services"
    [ "$s" != plant ] || die "--restart: plant cannot be restarted (the run ends with it)"
    restartable[$s]=1
  done
fi
[[ $restart_delay =~ ^[0-9]{1,2}(\.[0-9]{1,3})?$ ]] ||
  die "--restart-delay-s takes seconds 0..99 (at most 3 decimals), not '$restart_delay'"
restart_delay_ms=$((10#${restart_delay%.*} * 1000))
if [[ $restart_delay == *.* ]]; then
  frac=${restart_delay#*.}000
  restart_delay_ms=$((restart_delay_ms + 10#${frac:0:3}))
fi
[ -d "$bin" ] || die "--bin $bin: not a directory (build first, or --bin DIR)"
for s in "${svc_list[@]}"; do
  [ -x "$bin/gustguard-$(exe_of "$s")" ] || die "no executable $bin/gustguard-$(exe_of "$s") (build first, or --bin DIR)"
done
# Pinning: --pin needs two CPUs; by default a realtime run with SCHED_FIFO pins when it can.
pin_asked=$pin
if [ $pin = auto ]; then
  if [ "$clock" = realtime ] && [ $rt = 1 ]; then pin=1; else pin=0; fi
fi
declare -A svc_cpu=()
if [ $pin = 1 ]; then
  read -r cpu_control cpu_worker < <(python3 -c 'import os; c = sorted(os.sched_getaffinity(0)); print(*c[:2])')
  if [ -n "${cpu_worker:-}" ]; then
    svc_cpu=([plant]=$cpu_control [indi]=$cpu_control [bound]=$cpu_control [gustsensor]=$cpu_control [nmpc]=$cpu_worker [standby]=$cpu_worker)
  elif [ "$pin_asked" = 1 ]; then
    die "--pin needs two CPUs; this process may use only CPU ${cpu_control:-?}"
  else
    echo "launch.sh: one CPU only: the services are not pinned" >&2; pin=0
  fi
fi
scenario=$(cd "$(dirname "$scenario")" && pwd)/$(basename "$scenario")
discovery_setup
export FASTRTPS_DEFAULT_PROFILES_FILE="${FASTRTPS_DEFAULT_PROFILES_FILE:-$deploy/qos/loopback.xml}"
[ -f "$FASTRTPS_DEFAULT_PROFILES_FILE" ] ||
  die "FASTRTPS_DEFAULT_PROFILES_FILE=$FASTRTPS_DEFAULT_PROFILES_FILE: not a file (deploy/qos/loopback.xml is one)"
# The run key (docs/security.md, "The run key"): every service of this run gets it in its
# environment, and then acts only on samples of writers whose participant proved with it the role
# the input expects. GUSTGUARD_RUN_KEY given (32 hex digits) is used as it is, so that a service
# started by hand, or on another host, can join this run; otherwise a fresh one per run.
if [ -z "${GUSTGUARD_RUN_KEY:-}" ]; then
  GUSTGUARD_RUN_KEY=$(od -An -N16 -tx1 /dev/urandom | tr -d ' \n')
fi
[[ "$GUSTGUARD_RUN_KEY" =~ ^[0-9a-fA-F]{32}$ ]] ||
  die "GUSTGUARD_RUN_KEY: expected a run key of 32 hex digits (128 bits), got ${#GUSTGUARD_RUN_KEY} characters"
export GUSTGUARD_RUN_KEY
# Per-service profile and network namespace: "svc=VALUE,svc=VALUE".
declare -A svc_qos=() svc_netns=()
parse_map() {  # parse_map OPTION LIST ARRAY
  local item k v items
  local -n map=$3
  IFS=, read -r -a items <<< "$2"
  for item in "${items[@]}"; do
    k=${item%%=*} v=${item#*=}
    if [ "$k" = "$item" ] || [ -z "$k" ] || [ -z "$v" ]; then die "$1 svc=VALUE[,svc=VALUE], not '$item'"; fi
    [ -n "${seen[$k]:-}" ] || die "$1 $k: not one of --services $services"
    map[$k]=$v
  done
}
if [ -n "$qos_of" ]; then parse_map --qos-of "$qos_of" svc_qos; fi
if [ -n "$netns_of" ]; then parse_map --netns-of "$netns_of" svc_netns; fi
for s in "${!svc_qos[@]}"; do
  [ -f "${svc_qos[$s]}" ] || die "--qos-of $s: no file ${svc_qos[$s]}"
  svc_qos[$s]=$(cd "$(dirname "${svc_qos[$s]}")" && pwd)/$(basename "${svc_qos[$s]}")
done
if [ -n "$netns_of" ]; then
  [ "$(id -u)" = 0 ] || die "--netns-of needs root (ip netns exec)"
  for s in "${!svc_netns[@]}"; do
    [ -e "/run/netns/${svc_netns[$s]}" ] || die "--netns-of $s: no network namespace ${svc_netns[$s]} (ip netns add)"
  done
fi

# Each service's command line, profile file and participant profile.
declare -A svc_profiles=() svc_participant=()
for s in "${svc_list[@]}"; do
  profiles=$FASTRTPS_DEFAULT_PROFILES_FILE
  participant=""
  # Realtime with SCHED_FIFO: the worker and the logger talk over UDP, not shared memory
  # (deploy/qos/loopback.xml, profile gg.participant.loopback.udp, says why).
  if [ "$clock" = realtime ] && [ $rt = 1 ] && [ "$profiles" = "$deploy/qos/loopback.xml" ]; then
    case "$s" in nmpc|standby|logger) participant=gg.participant.loopback.udp ;; esac
  fi
  if [ -n "${svc_qos[$s]:-}" ]; then profiles=${svc_qos[$s]}; participant=""; fi
  svc_profiles[$s]=$profiles
  svc_participant[$s]=$participant
done

# Nothing runs on a configuration a service would refuse: each service checks its options, the
# scenario and its QoS profile (--check-config: no DDS entity, exit 2 with the reason).
check_config() {  # check_config SVC: the service's verdict on its own command line
  local s=$1 msg code=0
  local -a env=(FASTRTPS_DEFAULT_PROFILES_FILE="${svc_profiles[$s]}")
  if [ -n "${svc_participant[$s]}" ]; then env+=(GUSTGUARD_PARTICIPANT_PROFILE="${svc_participant[$s]}"); fi
  local -a extra=()
  if [ "$s" = standby ]; then extra=(--standby); fi
  msg=$(env "${env[@]}" "$bin/gustguard-$(exe_of "$s")" --scenario "$scenario" --clock "$clock" \
        --log-level warn "${extra[@]}" --check-config 2>&1) || code=$?
  if [ $code != 0 ]; then
    echo "$msg" >&2
    die "gustguard-$s refuses this configuration (exit $code); nothing was started"
  fi
}
# A secure run's profiles are made in DIR/security (below): its services check those.
if [ $secure = 0 ]; then for s in "${svc_list[@]}"; do check_config "$s"; done; fi

# --out: a directory this script can write, made here; nothing is written anywhere else.
if [ -e "$out" ] && [ ! -d "$out" ]; then die "--out $out: exists and is not a directory"; fi
mkdir_err=$(mkdir -p -- "$out/logs" 2>&1) || die "--out $out: cannot make the run directory (${mkdir_err#mkdir: })"
out=$(cd -- "$out" && pwd -P) || die "--out: cannot enter the run directory"
[ -w "$out" ] && [ -w "$out/logs" ] || die "--out $out: not writable"
if ! : 2> /dev/null > "$out/services.txt"; then die "--out $out: cannot write $out/services.txt"; fi
if [ -n "${seen[logger]:-}" ]; then record_check; fi
# --secure: each service's profile with its own identity and grant (docs/security.md).
if [ $secure = 1 ]; then
  secure_setup
  for s in "${svc_list[@]}"; do
    svc_profiles[$s]=$(secure_profile "$s" "${svc_profiles[$s]}")
    check_config "$s"
  done
fi

# Picked from 180..232: the tests take theirs below 180 (tests/system/system_helpers.cpp).
if [ -z "$domain" ]; then
  for try in $(seq 0 52); do
    d=$(( ( $$ + try * 37 ) % 53 + 180 ))
    if ! domain_in_use $d; then domain=$d; break; fi
  done
  [ -n "$domain" ] || { echo "launch.sh: no free domain in 180..232" >&2; exit 1; }
elif [ -z "$run_file" ] && domain_in_use "$domain"; then
  echo "launch.sh: domain $domain is in use by another run" >&2; exit 1
fi

if [ -n "$write_run_file" ]; then write_run_file "$write_run_file"; fi

rm -rf -- "$out/journal"
rm -f -- "$out/log.db" "$out/log.db-wal" "$out/log.db-shm" "$out/log.db.zst" "$out/summary.json" "$out/trajectory.csv" "$out/manifest.json"
shm_before=$(ls -1 /dev/shm 2>/dev/null || true)
shm_listed=1

declare -A pid=() cmd=() rc=()
spin_pids=()  # --keep-awake's busy loops
# Whatever ends this script (the end of the run, an error, a signal) stops what it started.
on_exit() {
  local code=$?
  trap - EXIT INT TERM
  stop_all
  stop_discovery_server
  stop_view
  stop_spinners
  cleanup_shm
  exit $code
}
trap on_exit EXIT
# An until_stopped run: the first SIGINT/SIGTERM goes to the plant, which ends the run at its next
# tick; the others end on its last sample and the logger closes the record as at a planned end.
# A second signal (or any signal to another run) stops everything at once.
on_signal() {
  if [ "${record_until_stopped:-no}" = yes ] && [ -z "${end_asked:-}" ] &&
     [ -n "${pid[plant]:-}" ] && [ -z "${rc[plant]:-}" ]; then
    end_asked=1
    echo "launch.sh: stop asked: the plant ends the run at its next tick (signal again to stop at once)" >&2
    kill -TERM "${pid[plant]}" 2>/dev/null || true
    return 0
  fi
  echo "launch.sh: interrupted, stopping the services" >&2
  exit 130
}
trap on_signal INT TERM

if [ $keep_awake = 1 ]; then start_spinners; fi
start=$(date +%s.%N)
echo "launch.sh: $(basename "$scenario") on domain $domain, $clock clock, services ${services}; logs in $out/logs" >&2
# A restarted logger continues the run's log.db (--append), once the logger has the option.
logger_appends=0
if [ -n "${restartable[logger]:-}" ]; then
  if "$bin/gustguard-logger" --help 2>/dev/null | grep -q -- '--append'; then
    logger_appends=1
  else
    echo "launch.sh: this gustguard-logger has no --append: a restarted logger starts log.db anew" >&2
  fi
fi
declare -A starts=()
start_ms=$(now_ms)
if [ -n "$view" ]; then start_view; fi
start_discovery_server
for s in "${svc_list[@]}"; do start_service "$s"; done

# Supervision until the plant ends (or, without a plant, until every service has): a death is
# an event (TAB-separated: t_s, service, event, exit code, what follows), then a restart or a
# loss. Restarts per service are capped: a service that cannot start would otherwise be started
# for ever.
max_restarts=10
events=() lost=()
declare -A restart_due=() restarts=() deaths=()
has_plant=0
for s in "${svc_list[@]}"; do if [ "$s" = plant ]; then has_plant=1; fi; done
while :; do
  for s in "${svc_list[@]}"; do
    [ -z "${rc[$s]:-}" ] || continue
    reap "$s" || continue
    # The plant's end is the run's end (below); an exit 0 is a service's own end of the run.
    if [ "$s" = plant ] || [ "${rc[$s]}" = 0 ]; then continue; fi
    deaths[$s]=$((${deaths[$s]:-0} + 1))
    if [ -n "${restartable[$s]:-}" ] && [ "${restarts[$s]:-0}" -lt $max_restarts ]; then
      restart_due[$s]=$(($(now_ms) + restart_delay_ms))
      record "$s" died "${rc[$s]}" "$(describe_exit "${rc[$s]}"); restarting in $restart_delay s"
    else
      lost+=("$s")
      record "$s" died "${rc[$s]}" "$(describe_exit "${rc[$s]}"); not restarted, lost for the rest of the run"
    fi
  done
  if [ $has_plant = 1 ] && [ -n "${rc[plant]:-}" ]; then break; fi
  for s in "${!restart_due[@]}"; do
    if [ "$(now_ms)" -ge "${restart_due[$s]}" ]; then
      unset 'restart_due[$s]'
      start_service "$s"
      restarts[$s]=$((${restarts[$s]:-0} + 1))
      record "$s" restarted "" "pid ${pid[$s]}, start ${starts[$s]}"
    fi
  done
  if [ $has_plant = 0 ] && [ ${#restart_due[@]} = 0 ]; then
    alive=0
    for s in "${svc_list[@]}"; do if [ -z "${rc[$s]:-}" ]; then alive=1; fi; done
    [ $alive = 0 ] && break
  fi
  sleep 0.1
done
# A restart still waiting when the run ended does not happen.
for s in "${!restart_due[@]}"; do
  lost+=("$s")
  record "$s" "not restarted" "" "the run ended first"
done
restart_due=()

stopped=()
if [ $has_plant = 1 ] && [ "${rc[plant]}" != 0 ]; then
  echo "launch.sh: the plant failed ($(describe_exit "${rc[plant]}")); stopping the rest" >&2
else
  # The others exit on the end of the run; the logger after it has every last sample and has
  # written the outputs (a loaded machine leaves it, at nice 19, little CPU to do that in).
  for i in $(seq 1 $((logger_wait_s * 10))); do
    alive=0
    for s in "${svc_list[@]}"; do
      if [ -n "${rc[$s]:-}" ] || reap "$s"; then continue; fi
      # Past the plant the others only wait for its end; the outputs are the logger's.
      if [ "$s" != logger ] && [ "$i" -gt 150 ]; then
        record "$s" stopped "" "still running 15 s after the end of the run"
        kill -TERM "${pid[$s]}" 2>/dev/null || true
        rc[$s]=stopping
        continue
      fi
      alive=1
    done
    [ $alive = 0 ] && break
    sleep 0.1
  done
  if [ -z "${rc[logger]:-}" ] && [ -n "${seen[logger]:-}" ]; then
    stopped+=(logger)
    record logger stopped "" "still running $logger_wait_s s after the end of the run: its outputs may be partial"
  fi
fi
for s in "${svc_list[@]}"; do if [ "${rc[$s]:-}" = stopping ]; then unset 'rc[$s]'; fi; done
stop_all
stop_discovery_server
stop_view
stop_spinners
failed=()
if [ $has_plant = 1 ] && [ "${rc[plant]}" != 0 ]; then failed+=(plant); fi
for s in "${stopped[@]}"; do failed+=("$s"); done
if [ $has_plant = 1 ] && [ "${rc[plant]}" != 0 ]; then
  # The run failed: every service that did not end well is named.
  for s in "${svc_list[@]}"; do
    if [ "$s" != plant ] && [ "${rc[$s]}" != 0 ]; then failed+=("$s"); fi
  done
fi
end=$(date +%s.%N)

write_supervision
write_manifest
record_pack
cleanup_shm
if [ ${#failed[@]} -gt 0 ]; then
  for s in "${failed[@]}"; do echo "launch.sh: FAILED: $s ($(describe_exit "${rc[$s]}")), see $out/logs/$s.log" >&2; done
  exit 1
fi
if [ ${#deaths[@]} -gt 0 ]; then
  for s in "${svc_list[@]}"; do
    if [ "${deaths[$s]:-0}" -gt 0 ]; then
      if [[ " ${lost[*]} " == *" $s "* ]]; then what="lost"; else what="restarted ${restarts[$s]:-0} time(s)"; fi
      echo "launch.sh: LOST: $s died ${deaths[$s]} time(s) during the run, $what; see $out/supervision.json" >&2
    fi
  done
  exit 3
fi
# Incomplete is loud: a record with gaps is not a run that ended well (docs/architecture.md).
if [ -n "${seen[logger]:-}" ] && [ -f "$out/summary.json" ]; then
  missing=$(python3 -c '
import json, sys
d = json.load(open(sys.argv[1])).get("distributed", {})
if d.get("record_complete", True) is False:
    m = d.get("missing", {})
    end = "" if d.get("end_of_run_seen", True) else "; the end of the run never arrived"
    print("missing %s truth rows, %s state seqs, %s command ticks, %s residue ticks, %s plans%s"
          " (first truth gaps %s)" % (m.get("truth_rows"), m.get("state_seqs"),
                                      m.get("command_ticks"), m.get("residue_ticks"),
                                      m.get("plans"), end, m.get("first_truth_gaps")))
' "$out/summary.json")
  if [ -n "$missing" ]; then
    echo "launch.sh: INCOMPLETE record: $missing; see $out/summary.json" >&2
    exit 4
  fi
fi
outputs=()
for f in log.db log.db.zst trajectory.csv summary.json manifest.json; do
  if [ -e "$out/$f" ]; then outputs+=("$f"); fi
done
echo "launch.sh: done; $out/{$(IFS=,; echo "${outputs[*]}")}" >&2
exit 0
