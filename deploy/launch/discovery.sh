# Sourced by deploy/launch.sh: discovery across hosts without multicast (docs/architecture.md,
# "Several hosts"). --address ADDR is this host's IPv4 address on the interface that carries the
# run; with it the launcher writes this host's profile itself (DIR/qos/host.xml, from
# qos/make-multihost.sh: UDPv4 on ADDR only, no shared memory, no multicast) and every service of
# this host uses it:
#   --discovery-server SADDR[:PORT]   a client of the Discovery Server at SADDR:PORT (default port
#                                     11811), one another launcher (or the user) started;
#   --start-discovery-server [PORT]   this launcher starts that server on ADDR:PORT itself (before
#                                     its services; stopped with SIGINT after them);
#   --peer ADDR[,ADDR...]             no server: initial peers, the other hosts' addresses (and
#                                     this host's own); the only way for a --secure run (below).
# The run file carries discovery=server:SADDR:PORT or discovery=peers:ADDR,... (every host's
# address), so the other host's launcher needs only --address.
# DDS Security goes with peers only: the Discovery Server of Fast DDS 2.9.1 has no identity here,
# and secure participants never match through it (tried: every service waited the 30 s out).
# The server is fast-discovery-server (Debian's fastdds-tools), run directly: `fastdds discovery`
# of Fast DDS 2.9.1 is a Python wrapper that first runs the tool once without arguments and then
# again as its child, so a SIGTERM to the wrapper leaves the server running.
# Uses launch.sh's globals (address, discovery, peers, start_ds, secure, out, deploy, die).

ds_pid=""

# discovery_setup: checks the options, writes DIR/qos/{host,server}.xml and points
# FASTRTPS_DEFAULT_PROFILES_FILE at host.xml. Called once DIR exists, before any service starts.
discovery_setup() {
  local port
  if [ -n "$start_ds" ]; then
    [ -n "$address" ] || die "--start-discovery-server needs --address ADDR (this host's, where the server listens)"
    [ -z "$discovery" ] || [ "$discovery" = "$address:$start_ds" ] ||
      die "--start-discovery-server: the run's server is $discovery, not $address:$start_ds"
    discovery=$address:$start_ds
  fi
  [ -z "$discovery" ] || [ -z "$peers" ] || die "--peer and a Discovery Server exclude each other"
  if [ -z "$discovery" ] && [ -z "$peers" ]; then
    [ -z "$address" ] || die "--address goes with --discovery-server, --start-discovery-server or --peer (or a run file that names one)"
    return 0
  fi
  [ -n "$address" ] || die "--discovery-server or --peer needs --address ADDR (this host's address on the run's interface)"
  if [ -n "${FASTRTPS_DEFAULT_PROFILES_FILE:-}" ]; then
    die "--address writes this host's profile: FASTRTPS_DEFAULT_PROFILES_FILE must not be set"
  fi
  local msg
  mkdir -p "$out/qos" || die "--out $out: cannot make $out/qos"
  if [ -n "$peers" ]; then
    local p list=() args=()
    IFS=, read -r -a list <<< "$peers"
    peers=""
    for p in "${list[@]}"; do
      [ "$p" = "$address" ] && continue
      args+=(--peer "$p"); peers+=${peers:+,}$p
    done
    [ -n "$peers" ] || die "--peer: no address but this host's own ($address)"
    msg=$("$deploy/qos/make-multihost.sh" --self "$address" "${args[@]}" 2>&1 > "$out/qos/host.xml") ||
      die "--address $address --peer $peers: ${msg#make-multihost.sh: }"
    export FASTRTPS_DEFAULT_PROFILES_FILE=$out/qos/host.xml
    return 0
  fi
  [ "$secure" = 0 ] ||
    die "--secure with a Discovery Server: secure participants do not match through it (Fast DDS 2.9.1); use --peer"
  case "$discovery" in *:*) ;; *) discovery=$discovery:11811 ;; esac
  port=${discovery##*:}
  [[ $port =~ ^[0-9]{1,5}$ ]] && [ "$port" -ge 1 ] && [ "$port" -le 65535 ] ||
    die "--discovery-server $discovery: '$port' is not a UDP port"
  if [ -n "$start_ds" ]; then
    command -v fast-discovery-server > /dev/null ||
      die "--start-discovery-server: fast-discovery-server is missing (Debian: fastdds-tools)"
  fi
  msg=$("$deploy/qos/make-multihost.sh" --self "$address" --server "$discovery" 2>&1 > "$out/qos/host.xml") ||
    die "--address $address --discovery-server $discovery: ${msg#make-multihost.sh: }"
  if [ -n "$start_ds" ]; then
    msg=$("$deploy/qos/make-multihost.sh" --self "$address" --as-server --port "$start_ds" 2>&1 > "$out/qos/server.xml") ||
      die "--start-discovery-server: ${msg#make-multihost.sh: }"
  fi
  export FASTRTPS_DEFAULT_PROFILES_FILE=$out/qos/host.xml
}

# start_discovery_server: the server, its log in DIR/logs/discovery-server.log; fails (exit 1)
# when it does not listen on ADDR:PORT within 5 s.
start_discovery_server() {
  [ -n "$start_ds" ] || return 0
  fast-discovery-server -i 0 -l "$address" -p "$start_ds" -x "$out/qos/server.xml" \
    > "$out/logs/discovery-server.log" 2>&1 &
  ds_pid=$!
  echo "discovery-server $ds_pid fast-discovery-server -i 0 -l $address -p $start_ds -x $out/qos/server.xml" >> "$out/services.txt"
  local i
  for i in $(seq 1 50); do
    if ss -Huan 2>/dev/null | awk -v a="$address:$start_ds" '$4 == a { f = 1 } END { exit !f }'; then
      echo "launch.sh: Discovery Server on $address:$start_ds (UDP)" >&2
      return 0
    fi
    kill -0 "$ds_pid" 2>/dev/null || break
    sleep 0.1
  done
  echo "launch.sh: the Discovery Server did not listen on $address:$start_ds (UDP); $out/logs/discovery-server.log:" >&2
  tail -5 "$out/logs/discovery-server.log" >&2
  exit 1
}

# stop_discovery_server: SIGINT (its clean stop; SIGTERM ends it with 143), SIGKILL after 3 s.
stop_discovery_server() {
  [ -n "$ds_pid" ] || return 0
  kill -INT "$ds_pid" 2>/dev/null || true
  local i
  for i in $(seq 1 30); do
    kill -0 "$ds_pid" 2>/dev/null || break
    sleep 0.1
  done
  kill -KILL "$ds_pid" 2>/dev/null || true
  wait "$ds_pid" 2>/dev/null || true
  ds_pid=""
}

# The run file's discovery value: server:SADDR:PORT, peers:ADDR,... (every host's), or empty.
discovery_run_value() {
  if [ -n "$discovery" ]; then echo "server:$discovery"
  elif [ -n "$peers" ]; then echo "peers:$address,$peers"
  fi
}

# discovery_from_run_file VALUE: the run file's discovery, unless this launcher was given one.
discovery_from_run_file() {
  local v=$1
  case "$v" in
    '') ;;
    server:*) [ -n "$discovery$peers" ] || discovery=${v#server:} ;;
    peers:*) [ -n "$discovery$peers" ] || peers=${v#peers:} ;;
    *) die "--run-file: discovery: expected server:SADDR:PORT or peers:ADDR,..., not '$v'" ;;
  esac
}
