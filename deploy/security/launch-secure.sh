# Sourced by deploy/launch.sh for --secure (docs/security.md, "Running it"): the certificates of
# the run and each service's secure profile. Uses launch.sh's $root, $out, $certs and die.

# The run's certificates: those of --certs DIR, checked; otherwise new ones in OUT/security
# (a CA of the run's own: no participant of another run can join it).
secure_setup() {
  if [ -n "$certs" ]; then
    "$root/deploy/security/make-certs.sh" --check "$certs" ||
      die "--certs $certs: the DDS Security material does not check (deploy/security/make-certs.sh --check)"
    certs=$(cd "$certs" && pwd)
  else
    certs=$out/security
    "$root/deploy/security/make-certs.sh" --force "$certs" ||
      { echo "launch.sh: could not make the run's certificates in $certs" >&2; exit 1; }
  fi
  mkdir -p "$out/security/profiles"
}

# secure_profile SERVICE BASE_PROFILE: prints the path of SERVICE's profile, BASE_PROFILE with
# SERVICE's identity and grant (deploy/security/secure-profile.sh).
secure_profile() {
  local p=$out/security/profiles/$1.xml
  "$root/deploy/security/secure-profile.sh" "$certs" "$1" "$2" > "$p" ||
    die "$1: cannot make its secure profile from $2"
  echo "$p"
}
