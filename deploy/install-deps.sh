#!/usr/bin/env bash
# Installs every Debian 12 package gustguard needs to build, test, run and plot. Idempotent and
# quiet when everything is present; uses sudo when not root; waits while another process holds
# the dpkg lock.
set -euo pipefail
# A command that fails unexpectedly is named on the way out (deliberate exits say why themselves).
trap 'failed="$BASH_COMMAND (line $LINENO)"' ERR
trap 'rc=$?; if [ $rc != 0 ] && [ -n "${failed:-}" ]; then echo "install-deps.sh: failed: $failed" >&2; fi' EXIT

PACKAGES=(
  build-essential cmake pkg-config git clang-format
  clang-14 libfuzzer-14-dev libclang-rt-14-dev
  libfastrtps-dev libfastcdr-dev fastddsgen fastdds-tools
  coinor-libipopt-dev libeigen3-dev
  libspdlog-dev libyaml-cpp-dev libcli11-dev nlohmann-json3-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  libsqlite3-dev sqlite3 zstd
  iproute2 procps iptables libnetfilter-queue-dev openssl libssl-dev
  python3 python3-numpy python3-matplotlib
  parallel stress-ng
  lintian
)
# The view (docs/viewing.md): Chromium for the page's test; node and npm for deploy/view/setup.sh's
# packages, unless a node with its npm is there (NodeSource's nodejs bundles npm and conflicts
# with Debian's npm package).
PACKAGES+=(chromium)
command -v npm >/dev/null || PACKAGES+=(nodejs npm)

missing=()
for p in "${PACKAGES[@]}"; do
  status=$(dpkg-query -W -f='${Status}' "$p" 2>/dev/null || true)
  [[ "$status" == "install ok installed" ]] || missing+=("$p")
done
[[ ${#missing[@]} -eq 0 ]] && exit 0

SUDO=()
if [[ $(id -u) -ne 0 ]]; then
  command -v sudo >/dev/null || { echo "install-deps: need root or sudo to install: ${missing[*]}" >&2; exit 1; }
  SUDO=(sudo)
fi

echo "install-deps: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
# Another apt/dpkg process (unattended upgrades on a fresh machine) may hold the lock for a while.
retry() {
  local tries=0
  until "$@"; do
    tries=$((tries + 1))
    if [[ $tries -ge 60 ]]; then
      echo "install-deps: '$*' kept failing (dpkg lock held?)" >&2
      return 1
    fi
    echo "install-deps: apt busy or failed, retrying in 5 s ($tries/60)" >&2
    sleep 5
  done
}
retry "${SUDO[@]}" apt-get -o DPkg::Lock::Timeout=60 update -qq
retry "${SUDO[@]}" apt-get -o DPkg::Lock::Timeout=60 install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
echo "install-deps: done"
