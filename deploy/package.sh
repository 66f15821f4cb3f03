#!/usr/bin/env bash
# Builds the Debian package of a built tree, gustguard_VERSION_ARCH.deb, with CPack's DEB
# generator (cmake/install.cmake: the install rules, Depends from dpkg-shlibdeps on the programs
# plus what the scripts run), then runs lintian on it and lists what it said.
#
#   deploy/package.sh [--out DIR] [--no-lintian]
#
# The tree is packaged as it is (build first: deploy/build.sh); nothing is rebuilt. --out: where
# the .deb goes (default BUILD/package). Prints the package's path on stdout.
# Environment: GUSTGUARD_BUILD_DIR (default build/).
# Exit codes: 0 built and lintian reported no error (warnings are listed); 1 cpack failed or
# lintian reported an error; 2 bad arguments, or the tree is not built.
# Installing it: README.md, "Installing" (apt-get install ./gustguard_*.deb on each host).
set -euo pipefail
# A command that fails unexpectedly is named on the way out (deliberate exits say why themselves).
trap 'failed="$BASH_COMMAND (line $LINENO)"' ERR
trap 'rc=$?; if [ $rc != 0 ] && [ -n "${failed:-}" ]; then echo "package.sh: failed: $failed" >&2; fi' EXIT
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build="${GUSTGUARD_BUILD_DIR:-$root/build}"
out="" lint=1
die() { echo "package.sh: $*" >&2; exit 2; }
while [ $# -gt 0 ]; do
  case "$1" in
    --out) [ $# -ge 2 ] || die "--out needs a directory"; out=$2; shift 2 ;;
    --no-lintian) lint=0; shift ;;
    -h|--help) sed -n '2,14p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) die "unknown argument '$1' (--help)" ;;
  esac
done
[ -f "$build/CPackConfig.cmake" ] ||
  die "$build/CPackConfig.cmake: not a configured build tree (deploy/build.sh, or GUSTGUARD_BUILD_DIR)"
for exe in sim plant indi nmpc bound logger top linkem; do
  [ -x "$build/bin/gustguard-$exe" ] || die "$build/bin/gustguard-$exe is not built (deploy/build.sh)"
done
command -v dpkg-shlibdeps >/dev/null || die "dpkg-shlibdeps is missing (dpkg-dev; deploy/install-deps.sh)"
[ $lint = 0 ] || command -v lintian >/dev/null || die "lintian is missing (deploy/install-deps.sh)"
out=${out:-$build/package}
mkdir -p "$out"
out=$(cd "$out" && pwd)
log=$out/cpack.log
# CPack stages the install rules in $out/_CPack_Packages and runs dpkg-shlibdeps on the ELF files.
if ! cpack -G DEB -B "$out" --config "$build/CPackConfig.cmake" > "$log" 2>&1; then
  tail -30 "$log" >&2
  echo "package.sh: cpack failed; the whole log: $log" >&2
  exit 1
fi
deb=$(sed -n 's/^CPack: - package: \(.*\.deb\) generated\.$/\1/p' "$log" | tail -1)
[ -n "$deb" ] && [ -f "$deb" ] || { tail -30 "$log" >&2; echo "package.sh: cpack named no .deb ($log)" >&2; exit 1; }
rm -rf "$out/_CPack_Packages"
echo "package.sh: $(basename "$deb"): $(dpkg-deb -f "$deb" Depends)" >&2
if [ $lint = 1 ]; then
  # lintian's own exit code: 1 on an error (its default --fail-on error).
  lint_rc=0
  lintian --tag-display-limit 0 "$deb" > "$out/lintian.txt" 2>&1 || lint_rc=$?
  errors=$(grep -c '^E: ' "$out/lintian.txt" || true)
  warnings=$(grep -c '^W: ' "$out/lintian.txt" || true)
  echo "package.sh: lintian: $errors error(s), $warnings warning(s) ($out/lintian.txt)" >&2
  # Each tag once, with how often it was given.
  sed -n 's/^\([EWIPX]\): [^:]*: \([^ ]*\).*/\1 \2/p' "$out/lintian.txt" | sort | uniq -c | sort -rn |
    sed 's/^/  /' >&2
  if [ "$errors" -gt 0 ] || [ $lint_rc != 0 ]; then
    grep '^E: ' "$out/lintian.txt" >&2 || true
    echo "package.sh: lintian reported errors (exit $lint_rc)" >&2
    exit 1
  fi
fi
echo "$deb"
