# Sourced by deploy/launch.sh: what it writes beside the logger's outputs once the run is over.
# Uses launch.sh's globals (out, services, svc_list, lost, starts, restart, restart_delay, pid,
# rc, svc_profiles, svc_participant, svc_cpu, cmd, domain, clock, start, end, keep_awake, pin).

# supervision.json: what happened to the services during the run.
write_supervision() {
printf '%s\n' "${events[@]}" | python3 -c '
import json, sys
path, names, lost = sys.argv[1], sys.argv[2].split(","), [s for s in sys.argv[3].split(",") if s]
starts = dict(kv.split("=") for kv in sys.argv[4].split(",") if kv)
events = []
for line in sys.stdin:
    line = line.rstrip("\n")
    if not line:
        continue
    t, utc, svc, ev, code, detail = line.split("\t", 5)
    e = {"t_s": float(t), "utc": utc, "service": svc, "event": ev}
    if code:
        e["exit_code"] = int(code)
    if detail:
        e["detail"] = detail
    events.append(e)
sup = {"time_base": "s since launch.sh started the services",
       "restart": [s for s in sys.argv[5].split(",") if s], "restart_delay_s": float(sys.argv[6]),
       "lost": sorted(set(lost)),
       "services": {s: {"starts": int(starts.get(s, 0)),
                        "deaths": sum(1 for e in events if e["service"] == s and e["event"] == "died")}
                    for s in names},
       "events": events}
json.dump(sup, open(path, "w"), indent=2); open(path, "a").write("\n")
' "$out/supervision.json" "$services" "$(IFS=,; echo "${lost[*]}")" \
  "$(for s in "${svc_list[@]}"; do printf '%s=%s,' "$s" "${starts[$s]:-0}"; done)" \
  "$restart" "$restart_delay"

}

# manifest.json: the logger's, plus what only the launcher knows; the supervision record merged
# into summary.json.
write_manifest() {
manifest_in="$out/manifest.json"
[ -f "$manifest_in" ] || echo '{}' > "$manifest_in"
{
  for s in "${svc_list[@]}"; do printf '%s\t%s\t%s\t%s\t%s\t%s\t%s\n' "$s" "${pid[$s]}" "${rc[$s]}" "${svc_profiles[$s]}" "${svc_participant[$s]:-default}" "${svc_cpu[$s]:--1}" "${cmd[$s]}"; done
} | python3 -c '
import json, sys, socket
path, domain, clock, wall, host = sys.argv[1], int(sys.argv[2]), sys.argv[3], float(sys.argv[4]), socket.gethostname()
keep_awake = int(sys.argv[6])
m = json.load(open(path))
svcs = m.setdefault("services", {})
sup = json.load(open(sys.argv[8]))
for line in sys.stdin:
    name, pid, rc, qos, participant, cpu, cmd = line.rstrip("\n").split("\t", 6)
    e = svcs.setdefault(name, {})
    e.update({"host": e.get("host", host), "pid": int(pid), "exit_code": int(rc),
              "command_line": cmd, "log": "logs/%s.log" % name, "qos_profiles": qos,
              "participant_profile": participant})
    e.update(sup["services"].get(name, {}))
    if int(cpu) >= 0:
        e["cpu"] = int(cpu)
m["launcher"] = {"script": "deploy/launch.sh", "domain": domain, "clock": clock,
                 "wall_time_s": wall, "qos_profiles": sys.argv[5],
                 "keep_awake_loops": keep_awake, "pinned": sys.argv[7] == "1"}
m["supervision"] = sup
json.dump(m, open(path + ".tmp", "w"), indent=2); open(path + ".tmp", "a").write("\n")
import os; os.replace(path + ".tmp", path)
# summary.json (the logger wrote it): what the run lost, beside its figures.
summary = os.path.join(os.path.dirname(path), "summary.json")
if os.path.exists(summary):
    sm = json.load(open(summary))
    sm["supervision"] = sup
    json.dump(sm, open(summary + ".tmp", "w"), indent=2); open(summary + ".tmp", "a").write("\n")
    os.replace(summary + ".tmp", summary)
' "$manifest_in" "$domain" "$clock" "$(python3 -c "print($end-$start)")" "$FASTRTPS_DEFAULT_PROFILES_FILE" "$([ $keep_awake = 1 ] && nproc || echo 0)" "$pin" "$out/supervision.json"

}
