# Sourced by deploy/launch.sh (docs/security.md, "Running it"): whether the scenario asks for DDS
# Security, the certificates of the run and each service's secure profile. Uses launch.sh's
# $deploy, $out, $certs, $services and die.

# True if the scenario FILE says security.dds: true (block or flow style). A form this misses
# (an anchor, say) still cannot run unsecured: each service checks the key itself and refuses a
# profile without DDS Security.
scenario_requires_security() {
  awk '
    /^[^[:space:]#]/ { in_sec = ($0 ~ /^security:[[:space:]]*(#.*)?$/) }
    /^security:[[:space:]]*\{.*dds:[[:space:]]*(true|True|yes)[[:space:]]*[,}]/ { found = 1 }
    in_sec && /^[[:space:]]+dds:[[:space:]]*(true|True|yes)[[:space:]]*(#.*)?$/ { found = 1 }
    END { exit !found }' "$1"
}

# The run's certificates: those of --certs DIR, checked for the services this launcher starts
# (a host's bundle, make-certs.sh --host, holds those only); otherwise new ones in OUT/security
# (a CA of the run's own: no participant of another run can join it).
secure_setup() {
  if [ -n "$certs" ]; then
    "$deploy/security/make-certs.sh" --check "$certs" --services "$services" ||
      die "--certs $certs: the DDS Security material of $services does not check (deploy/security/make-certs.sh --check)"
    certs=$(cd "$certs" && pwd)
  else
    certs=$out/security
    "$deploy/security/make-certs.sh" --force "$certs" ||
      { echo "launch.sh: could not make the run's certificates in $certs" >&2; exit 1; }
  fi
  mkdir -p "$out/security/profiles"
}

# secure_profile SERVICE BASE_PROFILE: prints the path of SERVICE's profile, BASE_PROFILE with
# SERVICE's identity and grant (deploy/security/secure-profile.sh).
secure_profile() {
  local p=$out/security/profiles/$1.xml
  "$deploy/security/secure-profile.sh" "$certs" "$1" "$2" > "$p" ||
    die "$1: cannot make its secure profile from $2"
  echo "$p"
}
