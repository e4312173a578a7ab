#!/bin/sh
# The README's GNU parallel recipe run for real (issue 10), registered by tests/cli/parallel.cmake:
# 3 shards of a small sweep started by GNU parallel (2 jobs at a time, --jobs 1 each), merged
# with `swarmform merge`, compared with the same sweep run in one process: the records must be
# identical except the non-deterministic fields (wall times, solve time, peak memory), and the
# deterministic columns of sweep.csv identical.
# Usage: parallel_check.sh BIN WORK_DIR
set -u
BIN="$1"; W="$2"
rm -rf "$W"; mkdir -p "$W"
fail() { echo "parallel_check: $*" >&2; exit 1; }
command -v parallel > /dev/null || fail "GNU parallel is not installed (ci/setup installs it)"
SWEEP="sweep random-nc4 --set n=4,6,9 --set local.delay_full_s=2.8,2 --runs 2 --quiet --no-figures"
export BIN SWEEP W
parallel --will-cite -j 2 --halt now,fail=1 \
  '"$BIN" $SWEEP --shard {}/3 --jobs 1 --out "$W/shards/{}" > /dev/null' ::: 1 2 3 ||
  fail "a shard failed"
"$BIN" merge "$W"/shards/1 "$W"/shards/2 "$W"/shards/3 --quiet --no-figures --out "$W/merged" \
  > "$W/merged.txt" || fail "merge failed"
"$BIN" $SWEEP --jobs 2 --out "$W/one" > "$W/one.txt" || fail "the one-process run failed"
# runs.jsonl without the non-deterministic fields.
strip() {
  sed -E 's/"(wall_time_s|solve_time_s|paired_wall_time_s|peak_memory_mb)":[^,}]*,?//g' "$1"
}
strip "$W/merged/runs.jsonl" > "$W/merged.jsonl"
strip "$W/one/runs.jsonl" > "$W/one.jsonl"
[ "$(wc -l < "$W/one.jsonl")" -eq 12 ] || fail "expected 12 records, got $(wc -l < "$W/one.jsonl")"
cmp -s "$W/merged.jsonl" "$W/one.jsonl" || { diff "$W/merged.jsonl" "$W/one.jsonl" | head >&2; fail "records differ"; }
# sweep.csv: the columns up to ratio_ci_high (the 19th field with two keys) are deterministic.
cut -d, -f1-19 "$W/merged/sweep.csv" > "$W/merged.csv"
cut -d, -f1-19 "$W/one/sweep.csv" > "$W/one.csv"
cmp -s "$W/merged.csv" "$W/one.csv" || { diff "$W/merged.csv" "$W/one.csv" >&2; fail "sweep.csv differs"; }
[ "$(wc -l < "$W/one.csv")" -eq 7 ] || fail "sweep.csv: expected 6 grid points"
echo "parallel_check: 3 shards by GNU parallel + merge = one process (12 records, 6 grid points)"
