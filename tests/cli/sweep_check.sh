#!/bin/sh
# End-to-end checks of `swarmform sweep` (issue 10), registered by tests/cli/sweep.cmake.
# Usage: sweep_check.sh BIN MODE WORK_DIR
#   grid     a 2 x 2 grid (n = 10,4 and formation.columns = 2:3): sweep.{md,csv,tex} with the
#            swept keys first and one row per point in numeric order, runs.csv with its
#            sweep.n / sweep.formation.columns columns in numeric order (n = 4 before n = 10,
#            which the names "...-n-10" < "...-n-4" would not give), the three figures, the
#            computed description, no per-variant time-vs-robots figure
#   rules    --rules text keeps the swept values (the variants are re-read)
#   replay   a failed run of a sweep variant (a stratified scenario, the strata scaled to
#            --runs) is replayed by the command its record carries, to the same record
#   bad      every bad --set / --runs / --max-points: exit 2, "swarmform: error:" naming the
#            argument, and no output folder
set -u
BIN="$1"; MODE="$2"; W="$3"
rm -rf "$W"; mkdir -p "$W"
fail() { echo "sweep_check $MODE: $*" >&2; exit 1; }

case "$MODE" in
grid)
  "$BIN" sweep random-nc4 --set n=10,4 --set formation.columns=2:3 --runs 2 --jobs 2 --quiet \
    --out "$W/g" > "$W/stdout" || fail "exit status $?"
  for f in sweep.md sweep.csv sweep.tex fig-sweep-time.svg fig-sweep-ratio.svg fig-sweep-wall.svg; do
    [ -s "$W/g/$f" ] || fail "$f missing"
  done
  ls "$W/g" | grep -q '^fig-time-vs-robots' && fail "a per-variant time-vs-robots figure was written"
  head -1 "$W/g/sweep.csv" | grep -q '^n,formation.columns,runs,n_min,n_max,' ||
    fail "sweep.csv header: $(head -1 "$W/g/sweep.csv")"
  keys=$(tail -n +2 "$W/g/sweep.csv" | cut -d, -f1,2,3 | tr '\n' ' ')
  [ "$keys" = "4,2,2 4,3,2 10,2,2 10,3,2 " ] || fail "sweep.csv rows: $keys"
  header=$(head -1 "$W/g/runs.csv")
  echo "$header" | grep -q ',wall_time_s,' || fail "runs.csv header: $header"
  echo "$header" | grep -q ',paired_wall_time_s,' || fail "runs.csv header: $header"
  echo "$header" | grep -q ',sweep.n,sweep.formation.columns$' || fail "runs.csv header: $header"
  order=$(tail -n +2 "$W/g/runs.csv" | awk -F, '{print $(NF-1) "/" $NF}' | uniq | tr '\n' ' ')
  [ "$order" = "4/2 4/3 10/2 10/3 " ] || fail "runs.csv order: $order"
  grep -q '"sweep":{"n":4,"formation.columns":2}' "$W/g/runs.jsonl" || fail "runs.jsonl sweep object"
  grep -q 'random-nc4, n = 10, formation.columns = 3 (sweep)' "$W/g/manifest.json" ||
    fail "computed description missing from the manifest"
  grep -q '10 to 80\|4 to 80' "$W/g/manifest.json" && fail "the base's stale description is still there"
  grep -q 'Sweep over n = 4, 10; formation.columns = 2, 3: 4 grid points' "$W/stdout" ||
    fail "stdout: $(cat "$W/stdout")"
  ;;
rules)
  # --rules re-reads every scenario: the variants must keep their swept values.
  "$BIN" sweep random-nc4 --set n=4,5 --runs 1 --rules text --quiet --no-figures --out "$W/r" \
    > "$W/stdout" || fail "exit status $?"
  [ "$(tail -n +2 "$W/r/sweep.csv" | cut -d, -f1 | tr '\n' ' ')" = "4 5 " ] ||
    fail "sweep.csv: $(cat "$W/r/sweep.csv")"
  ;;
replay)
  "$BIN" sweep random-nc4 --set simulation.time_limit_s=1.5,2 --runs 5 --jobs 2 --quiet \
    --no-figures --out "$W/s" > /dev/null || fail "exit status $?"
  rec=$(grep '"run":3,' "$W/s/runs.jsonl" | grep 'time_limit_s-2"' | grep '"policy":"local"')
  [ -n "$rec" ] || fail "no record of run 3 at time_limit_s = 2"
  cmd=$(echo "$rec" | sed 's/.*"replay":"\([^"]*\)".*/\1/')
  echo "$cmd" | grep -q '^swarmform sweep random-nc4 --set simulation.time_limit_s=2 --runs 5 ' ||
    fail "replay command: $cmd"
  # Run it as printed, with this build and into the work folder, quietly.
  args=$(echo "$cmd" | sed 's/^swarmform //; s/--out [^ ]*$//')
  (cd "$W" && "$BIN" $args --quiet --no-figures --out "$W/replay" > /dev/null) ||
    fail "the replay command failed: $cmd"
  strip() { sed 's/,"\(wall_time_s\|solve_time_s\|paired_wall_time_s\|peak_memory_mb\)":[^,}]*//g'; }
  want=$(echo "$rec" | strip)
  got=$(grep '"policy":"local"' "$W/replay/runs.jsonl" | strip)
  [ "$want" = "$got" ] || fail "replayed record differs:
  $want
  $got"
  ;;
bad)
  for args in "--set n=10:5" "--set n=10:60:0" "--set n=ten" "--set n=" "--set robots.colour=1:2" \
              "--set n=1:2000 --runs 1" "--set n=1:20 --set formation.columns=1:20 --max-points 100" \
              "--set n=4,4" "--set n=4:8:x1" "--set n=4 --set n=5" "--set n=4 --runs 0" \
              "--set n=4 --max-points 0" "--set n=-4"; do
    "$BIN" sweep random-nc4 $args --quiet --out "$W/out" > "$W/stdout" 2> "$W/stderr"
    rc=$?
    [ "$rc" = 2 ] || fail "$args: exit status $rc, expected 2"
    grep -q '^swarmform: error: .*--\(set\|runs\|max-points\)' "$W/stderr" ||
      fail "$args: stderr: $(cat "$W/stderr")"
    [ -e "$W/out" ] && fail "$args: the output folder was created"
  done
  ;;
*) fail "unknown MODE" ;;
esac
echo "sweep_check $MODE: ok"
