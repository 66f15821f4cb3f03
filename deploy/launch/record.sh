# Sourced by deploy/launch.sh: the run's record against the disk, before anything starts, and
# its compression after the run (decision 0021). Uses launch.sh's globals (bin, scenario, clock,
# out, workers, record_trajectory, record_compress, logger_wait_s).

# record_check: the logger states the record's size per hour and for this run and checks it
# against the free space of --out's filesystem; a record that cannot fit stops the launch
# (exit 2), one that leaves little to spare is a warning. Sets record_trajectory and
# record_compress to yes or no (auto: decided by the run's length), and the time the logger is
# given to write the outputs after the run (longer runs take longer to rebuild), and
# record_until_stopped (yes: duration_s until_stopped, a signal ends the run at the plant).
record_check() {
  local verdict=0 line lines dur=0
  lines=$("$bin/gustguard-logger" --scenario "$scenario" --clock "$clock" --workers "$workers" \
          --out "$out" --trajectory "$record_trajectory" --compress "$record_compress" \
          --log-level warn --record-size 2>&1) || verdict=$?
  while IFS= read -r line; do
    case "$line" in
      trajectory=*)
        local kv
        for kv in $line; do
          case "$kv" in
            trajectory=*) record_trajectory=${kv#*=} ;;
            compress=*) record_compress=${kv#*=} ;;
            duration_s=*) dur=${kv#*=} ;;
            until_stopped=*) record_until_stopped=${kv#*=} ;;
          esac
        done ;;
      *) echo "launch.sh: $line" >&2 ;;
    esac
  done <<< "$lines"
  case $verdict in
    0|1) ;;
    5) die "--out $out: the run's record does not fit on its disk (above); shorten duration_s or free space" ;;
    *) die "gustguard-logger --record-size failed (exit $verdict)" ;;
  esac
  # [s] the logger's rebuild reads the whole record: 120 s, and 30 s more per 10 minutes run.
  logger_wait_s=$(awk -v d="$dur" 'BEGIN { printf "%d", 120 + 30 * d / 600 }')
}

# record_pack: after the run, log.db to log.db.zst when the record is to be compressed.
record_pack() {
  [ "$record_compress" = yes ] && [ -f "$out/log.db" ] || return 0
  if ! command -v zstd > /dev/null; then
    echo "launch.sh: no zstd (deploy/install-deps.sh installs it): log.db left as it is" >&2
    return 0
  fi
  # The logger closed the database: its write-ahead log is empty (checkpointed) or gone.
  if [ -s "$out/log.db-wal" ]; then
    echo "launch.sh: log.db-wal is not empty (the logger did not close log.db): log.db left as it is" >&2
    return 0
  fi
  rm -f -- "$out/log.db-wal" "$out/log.db-shm"
  # -o before --: after it every word is an input (the output name too, compressed again).
  if zstd -q -3 -T0 --rm -f -o "$out/log.db.zst" -- "$out/log.db"; then
    echo "launch.sh: log.db compressed to log.db.zst ($(du -h "$out/log.db.zst" | cut -f1)); zstd -d $out/log.db.zst gives it back" >&2
  fi
}
