#!/usr/bin/env bash
# The format check of CI: every C++ file git tracks must be as clang-format (Debian's, the
# repository's .clang-format) writes it. Prints the files that are not and exits 1; fix them with
#   clang-format -i FILE...
#   deploy/check-format.sh [--fix]     (--fix: rewrites them in place)
set -euo pipefail
trap 'failed="$BASH_COMMAND (line $LINENO)"' ERR
trap 'rc=$?; if [ $rc != 0 ] && [ -n "${failed:-}" ]; then echo "check-format.sh: failed: $failed" >&2; fi' EXIT
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
fix=0
case "${1:-}" in
  "") ;;
  --fix) fix=1 ;;
  *) echo "check-format.sh: unknown argument '$1' (expected --fix or nothing)" >&2; exit 2 ;;
esac
command -v clang-format >/dev/null || { echo "check-format.sh: no clang-format (deploy/install-deps.sh installs it)" >&2; exit 2; }
cd "$root"
mapfile -d '' files < <(git ls-files -z -- '*.cpp' '*.hpp' '*.h' '*.cc' '*.cxx')
# One run over every file; each violation is reported as "FILE:LINE:COL: error: ...".
report=$(clang-format --dry-run --Werror "${files[@]}" 2>&1 || true)
mapfile -t bad < <(grep -oE '^[^:]+:[0-9]+:[0-9]+: error' <<< "$report" | cut -d: -f1 | sort -u || true)
if [ ${#bad[@]} -eq 0 ] && [ -n "$report" ]; then
  echo "$report" >&2
  echo "check-format.sh: clang-format failed" >&2
  exit 2
fi
if [ ${#bad[@]} -eq 0 ]; then
  echo "check-format.sh: ${#files[@]} files, all formatted ($(clang-format --version | sed 's/ *$//'))" >&2
  exit 0
fi
if [ $fix = 1 ]; then
  clang-format -i "${bad[@]}"
  printf 'check-format.sh: reformatted %s\n' "${bad[@]}" >&2
  exit 0
fi
printf 'check-format.sh: not formatted: %s\n' "${bad[@]}" >&2
echo "check-format.sh: ${#bad[@]} of ${#files[@]} files differ from clang-format; run deploy/check-format.sh --fix" >&2
exit 1
