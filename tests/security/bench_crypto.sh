#!/usr/bin/env bash
# Where a secure lockstep run's extra time goes: how many OpenSSL operations the services make,
# and what each costs on this machine (docs/benchmarks.md, "DDS Security").
#   tests/security/bench_crypto.sh BUILD_DIR
# 1. gustguard-bench-session-key: a session-key derivation (HMAC-SHA256 through EVP_PKEY, as
#    Fast DDS 2.9.1's AES-GCM-GMAC plugin does it for every message it decodes) against one GMAC.
# 2. As root with perf: uprobes on libcrypto count, over one `launch.sh --secure` run of the
#    headline scenario (lockstep), the session-key derivations (EVP_PKEY_new_mac_key), the
#    encryptions/signatures (EVP_EncryptInit) and decryptions/verifications (EVP_DecryptInit),
#    per plant sample and per process, and their CPU time at step 1's medians. Without root or perf: step 1 only,
#    with the reason. The probes are removed on the way out.
# stdout: one JSON object.
set -euo pipefail
# A command that fails unexpectedly is named on the way out (deliberate exits say why themselves).
trap 'failed="$BASH_COMMAND (line $LINENO)"' ERR
root=$(cd "$(dirname "$0")/../.." && pwd)
build=$(cd "${1:?build dir}" && pwd)
out=$(mktemp -d /tmp/gg-bench-crypto-XXXXXX)
libcrypto=$(ldconfig -p | awk '/libcrypto\.so\.3 .*x86-64/ {print $NF; exit}')
funcs=(EVP_PKEY_new_mac_key EVP_EncryptInit EVP_DecryptInit)
probes=0
cleanup() {
  local rc=$?
  if [ $probes = 1 ]; then perf probe -q -d 'probe_libcrypto:*' 2>/dev/null || true; fi
  if [ $rc != 0 ] && [ -n "${failed:-}" ]; then echo "bench_crypto.sh: failed: $failed" >&2; fi
}
trap cleanup EXIT
"$build/bin/gustguard-bench-session-key" > "$out/unit.json"
skip=""
if [ "$(id -u)" != 0 ]; then skip="not root (uprobes need it)"
elif ! command -v perf > /dev/null; then skip="no perf (Debian package linux-perf)"
elif [ -z "$libcrypto" ]; then skip="no libcrypto.so.3 in ldconfig"
fi
if [ -z "$skip" ]; then
  probes=1
  for f in "${funcs[@]}"; do perf probe -q -x "$libcrypto" --add "$f" > /dev/null; done
  "$root/deploy/security/make-certs.sh" "$out/certs" 2> /dev/null
  events=()
  for f in "${funcs[@]}"; do events+=(-e "probe_libcrypto:$f"); done
  perf record -q -a "${events[@]}" -o "$out/perf.data" -- \
    "$root/deploy/launch.sh" --scenario "$root/deploy/scenarios/indi_robust_nmpc_online_g4.yaml" \
    --out "$out/run" --bin "$build/bin" --log-level info --certs "$out/certs" 2> "$out/launch.err"
  # One line per call: the process (comm, 15 characters) and the probe.
  perf script -i "$out/perf.data" -F comm,event 2> /dev/null | awk '{print $1, $2}' > "$out/calls.txt"
fi
python3 - "$out" "$skip" <<'PY'
import json, os, sys
out, skip = sys.argv[1], sys.argv[2]
unit = json.load(open(f"{out}/unit.json"))
report = {"dir": out, "unit": unit}
if skip:
    report["counts"] = {"skipped": skip}
else:
    counts, by_service = {}, {}
    for line in open(f"{out}/calls.txt"):
        comm, _, event = line.strip().partition(" ")
        name = event.rstrip(":").split(":")[-1]
        counts[name] = counts.get(name, 0) + 1
        # comm is cut to 15 characters (gustguard-logge): the executable it is the start of.
        full = next((f"gustguard-{n}" for n in ("plant", "indi", "nmpc", "bound", "logger")
                     if f"gustguard-{n}"[:15] == comm), comm)
        svc = by_service.setdefault(full, {})
        svc[name] = svc.get(name, 0) + 1
    s = json.load(open(f"{out}/run/summary.json"))["distributed"]
    states = s["samples"]["state"]
    sk, gm = unit["session_key_us"]["median"], unit["gmac_us"]["median"]
    ops = counts.get("EVP_EncryptInit", 0) + counts.get("EVP_DecryptInit", 0)
    report["counts"] = {
        "run_wall_s": s["run_wall_s"], "plant_samples": states, "calls": counts,
        "calls_by_process": by_service,
        "per_plant_sample": {k: round(v / states, 2) for k, v in counts.items()},
        "session_key_cpu_ms": round(counts.get("EVP_PKEY_new_mac_key", 0) * sk / 1000, 1),
        "cipher_cpu_ms": round(ops * gm / 1000, 1),
        "note": "launch.sh's whole run: discovery and authentication included"}
print(json.dumps(report, indent=1))
PY
