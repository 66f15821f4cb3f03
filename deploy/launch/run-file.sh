# Sourced by deploy/launch.sh: the run file, the facts of one run that every host's launcher must
# share (docs/architecture.md, "Several hosts"). The launcher of the host with the plant writes
# it (--write-run-file F) once the domain is chosen; another host's launcher reads it
# (--run-file F) instead of being given each fact. It holds the run key: it is written mode 0600
# and goes to the other host over ssh, never over DDS. Lines KEY=VALUE, read as data (never
# sourced): domain, run_key, scenario (the file's name), scenario_sha256, clock, secure, and
# discovery (server:SADDR:PORT or peers:ADDR,...; empty: the profile is this host's business;
# optional on reading).
# Uses launch.sh's globals (domain, clock, clock_given, scenario, secure, certs, deploy, die).

sha256_of() { sha256sum "$1" | cut -d' ' -f1; }

# write_run_file F: the run's facts, written atomically.
write_run_file() {
  local f=$1 tmp
  tmp=$(dirname "$f")/.$(basename "$f").tmp.$$
  ( umask 077
    { echo "# gustguard run file (deploy/launch.sh --write-run-file); holds the run key: over ssh only"
      echo "domain=$domain"
      echo "run_key=$GUSTGUARD_RUN_KEY"
      echo "scenario=$(basename "$scenario")"
      echo "scenario_sha256=$(sha256_of "$scenario")"
      echo "clock=$clock"
      echo "secure=$secure"
      echo "discovery=$(discovery_run_value)"
    } > "$tmp" ) || die "--write-run-file $f: cannot write it"
  mv -f -- "$tmp" "$f" || die "--write-run-file $f: cannot write it"
}

# read_run_file F: sets domain, clock, secure, the run key and (unless --scenario was given) the
# scenario, from the installed scenarios; refuses a scenario whose contents differ from the run's.
read_run_file() {
  local f=$1 line k v
  [ -f "$f" ] && [ -r "$f" ] || die "--run-file $f: no such readable file"
  declare -A rf=()
  while IFS= read -r line || [ -n "$line" ]; do
    case "$line" in ''|'#'*) continue ;; esac
    [[ $line == *=* ]] || die "--run-file $f: '$line' is not KEY=VALUE"
    k=${line%%=*} v=${line#*=}
    case "$k" in domain|run_key|scenario|scenario_sha256|clock|secure|discovery) rf[$k]=$v ;;
      *) die "--run-file $f: unknown key '$k' (domain, run_key, scenario, scenario_sha256, clock, secure, discovery)" ;;
    esac
  done < "$f"
  for k in domain run_key scenario scenario_sha256 clock secure; do
    [ -n "${rf[$k]:-}" ] || die "--run-file $f: key '$k' is missing"
  done
  [[ ${rf[domain]} =~ ^[0-9]{1,3}$ ]] || die "--run-file $f: domain: expected 0..232, not '${rf[domain]}'"
  [ -z "$domain" ] || [ "$((10#$domain))" = "$((10#${rf[domain]}))" ] ||
    die "--domain $domain: the run file says domain ${rf[domain]}"
  domain=${rf[domain]}
  [ "$clock_given" = 0 ] || [ "$clock" = "${rf[clock]}" ] ||
    die "--clock $clock: the run file says clock ${rf[clock]}"
  clock=${rf[clock]}
  case "${rf[secure]}" in 0) ;; 1) secure=1 ;; *) die "--run-file $f: secure: expected 0 or 1" ;; esac
  if [ "$secure" = 1 ] && [ -z "$certs" ]; then
    die "--run-file $f: the run is secure: give this host's bundle, --certs DIR (make-certs.sh --host)"
  fi
  if [ -n "${GUSTGUARD_RUN_KEY:-}" ] && [ "$GUSTGUARD_RUN_KEY" != "${rf[run_key]}" ]; then
    die "GUSTGUARD_RUN_KEY differs from the run file's run key"
  fi
  GUSTGUARD_RUN_KEY=${rf[run_key]}
  discovery_from_run_file "${rf[discovery]:-}"
  if [ -z "$scenario" ]; then
    scenario=$deploy/scenarios/${rf[scenario]}
    [ -f "$scenario" ] ||
      die "--run-file $f: scenario ${rf[scenario]} is not in $deploy/scenarios (copy it here, --scenario FILE)"
  fi
  [ -f "$scenario" ] || die "--scenario $scenario: no such file"
  [ "$(sha256_of "$scenario")" = "${rf[scenario_sha256]}" ] ||
    die "--scenario $scenario: not the run's scenario ${rf[scenario]} (its sha256 differs from the run file's)"
}
