# Sourced by deploy/launch.sh for --view [PORT]: gustguard-bridge on the run's domain
# (docs/viewing.md), started before the services so that a client sees the run from its first
# sample, stopped after them. It is an observer, not a service of the run: not supervised, not
# in services.txt or the manifest; its output goes to DIR/logs/bridge.log, whose first line says
# where to connect. GUSTGUARD_VIEW_ARGS: more options for gustguard-bridge (e.g.
# "--max-rate-hz 50", "--address 0.0.0.0"), split at spaces. Uses launch.sh's globals (bin,
# domain, clock, rt, log_level, out, view, secure, here, die).
view_pid=""
check_view() {  # before anything starts: what --view needs
  [[ $view =~ ^[0-9]{1,5}$ ]] && [ "$view" -le 65535 ] || die "--view takes a TCP port 0..65535 (0: any free one), not '$view'"
  [ -x "$bin/gustguard-bridge" ] || die "--view: no executable $bin/gustguard-bridge (build first, or --bin DIR)"
  [ "$secure" = 0 ] || die "--view: the bridge has no identity of its own in a --secure run (yet)"
}
start_view() {
  local -a env=(GUSTGUARD_PARENT_PID=$$) extra=()
  read -r -a extra <<< "${GUSTGUARD_VIEW_ARGS:-}"
  # Like the logger: at normal priority beside SCHED_FIFO services, over UDP (loopback.xml says why).
  if [ "$clock" = realtime ] && [ "$rt" = 1 ] && [ "$FASTRTPS_DEFAULT_PROFILES_FILE" = "$here/qos/loopback.xml" ]; then
    env+=(GUSTGUARD_PARTICIPANT_PROFILE=gg.participant.loopback.udp)
  fi
  env "${env[@]}" nice -n 10 "$bin/gustguard-bridge" --domain "$domain" --port "$view" \
    --log-level "$log_level" "${extra[@]}" > "$out/logs/bridge.log" 2>&1 &
  view_pid=$!
  local i
  for i in $(seq 1 50); do  # its address, once it listens (at most 5 s)
    if grep -q 'ws://' "$out/logs/bridge.log" 2>/dev/null; then
      echo "launch.sh: --view: $(grep -o 'page http://[^ ]*' "$out/logs/bridge.log" | head -1), Foxglove $(grep -o 'ws://[^ ]*' "$out/logs/bridge.log" | head -1)" >&2
      return 0
    fi
    kill -0 "$view_pid" 2>/dev/null || { wait "$view_pid" || true; view_pid=""; echo "launch.sh: --view: gustguard-bridge failed, see $out/logs/bridge.log; the run goes on" >&2; return 0; }
    sleep 0.1
  done
}
stop_view() {
  [ -n "$view_pid" ] || return 0
  kill -TERM "$view_pid" 2>/dev/null || true
  local i
  for i in $(seq 1 30); do kill -0 "$view_pid" 2>/dev/null || break; sleep 0.1; done
  kill -KILL "$view_pid" 2>/dev/null || true
  wait "$view_pid" 2>/dev/null || true
  view_pid=""
}
