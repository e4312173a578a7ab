#!/bin/sh
# Check script of the integrity tests (issue 36), registered by tests/cli/integrity.cmake.
# Usage: integrity_check.sh BIN MODE WORK_DIR SCENARIO(tests/support/small.toml) DEV(swarmform-dev)
# Each MODE reproduces one finding of issue 36 and fails (exit 1, a line on stderr) when the
# old behaviour comes back.
BIN="$1"; MODE="$2"; W="$3"; SMALL="$4"; DEV="$5"
rm -rf "$W" && mkdir -p "$W" || exit 1
fail() { echo "integrity $MODE: $*" >&2; exit 1; }
# expect_error RC_FILE ERR_FILE REGEX: exit status 2 and stderr matching REGEX.
expect_error() {
  rc=$(cat "$1")
  [ "$rc" = 2 ] || fail "exit status $rc, expected 2; stderr: $(cat "$2")"
  grep -Eq -- "$3" "$2" || fail "stderr does not match '$3': $(cat "$2")"
}
run2() {  # run2 CMD...: runs it, exit status into $W/rc, stderr into $W/err
  "$@" > "$W/out.txt" 2> "$W/err"; echo $? > "$W/rc"
}
q="--quick --quiet --no-figures"
# A long campaign holding $1 (killed by the caller); waits until it has written its name.
start_holder() {
  "$BIN" reproduce --quiet --jobs 1 --no-figures --out "$1" & holder=$!
  i=0
  while ! grep -q "pid" "$1/.swarmform.lock" 2>/dev/null; do
    i=$((i + 1)); [ $i -gt 600 ] && { kill $holder; fail "the holder never took the lock"; }
    sleep 0.1
  done
}
stop_holder() { kill $holder 2>/dev/null; wait $holder 2>/dev/null; }
# A shard split of level-1 --quick (1 reference + 1 run): shard K of 2 into $W/sK.
shards() { for k in "$@"; do "$BIN" run level-1 $q --shard "$k/2" --out "$W/s$k" > /dev/null || fail "shard $k"; done; }

case "$MODE" in
merge_unfinished)  # a shard killed mid-campaign (end_time null) is refused, named
  shards 1 2
  sed -i 's/"end_time": "[^"]*"/"end_time": null/' "$W/s2/manifest.json"
  run2 "$BIN" merge "$W/s1" "$W/s2" --quiet --no-figures --out "$W/m"
  expect_error "$W/rc" "$W/err" "incomplete campaign: shard 2/2 \(.*/s2\) did not finish .*end_time null"
  [ ! -e "$W/m/runs.jsonl" ] || fail "records written for a refused merge"
  ;;
merge_missing)  # shard 2/2 left out: refused, naming it
  shards 1
  run2 "$BIN" merge "$W/s1" --quiet --no-figures --out "$W/m"
  expect_error "$W/rc" "$W/err" "incomplete campaign: missing shard\(s\) 2/2"
  ;;
merge_partial)  # --allow-partial: every table caption (md, tex, csv) says partial
  shards 1
  "$BIN" merge "$W/s1" --allow-partial --quiet --no-figures --out "$W/m" > /dev/null ||
    fail "merge --allow-partial failed"
  for f in table-3-1.md table-3-1.tex table-3-1.csv summary.md; do
    grep -q "partial: 1 of 2 shards" "$W/m/$f" || fail "$f does not say partial"
  done
  ;;
lock_deleted)  # the lock file deleted mid-campaign: a second writer is still refused
  start_holder "$W/out"
  rm -f "$W/out/.swarmform.lock"
  run2 "$BIN" run example-explicit $q --resume --out "$W/out"
  stop_holder
  expect_error "$W/rc" "$W/err" "output folder '.*/out' is in use by another swarmform process"
  ;;
report_lock)  # report takes the lock: no page of a folder being written
  start_holder "$W/out"
  run2 "$BIN" report "$W/out"
  stop_holder
  expect_error "$W/rc" "$W/err" "folder '.*/out' is in use by another swarmform process"
  ;;
csv_only)  # runs.csv without runs.jsonl is not an empty folder
  "$BIN" run example-explicit $q --out "$W/out" > /dev/null || fail "first run"
  rm "$W/out/runs.jsonl"
  cp "$W/out/runs.csv" "$W/keep.csv"
  run2 "$BIN" run example-explicit $q --out "$W/out"
  expect_error "$W/rc" "$W/err" "already holds records"
  cmp -s "$W/out/runs.csv" "$W/keep.csv" || fail "runs.csv was replaced"
  ;;
no_manifest_resume|no_manifest_merge)  # records of another scenario text (n_c 3 vs 2), no manifest
  "$BIN" run "$SMALL" --quiet --no-figures --out "$W/out" > /dev/null || fail "first run"
  rm "$W/out/manifest.json"
  sed 's/^columns = 3/columns = 2/' "$SMALL" > "$W/edited.toml"
  if [ "$MODE" = no_manifest_resume ]; then
    run2 "$BIN" run "$W/edited.toml" --quiet --no-figures --resume --out "$W/out"
  else
    run2 "$BIN" merge "$W/out" --scenario "$W/edited.toml" --quiet --no-figures --out "$W/m"
  fi
  expect_error "$W/rc" "$W/err" "n_c = 3 but the scenario text \(.*edited.toml\) gives n = 6, n_c = 2"
  ;;
overwrite_traces)  # --overwrite removes the old traces too
  "$BIN" run "$SMALL" --quiet --no-figures --run 0 --trace "$W/out/traces" --out "$W/out" > /dev/null ||
    fail "first run"
  cp "$W/out/traces/browser-small-run0-local.csv" "$W/out/traces/browser-small-run7-local.csv"
  "$BIN" run "$SMALL" --quiet --no-figures --overwrite --out "$W/out" > /dev/null || fail "overwrite"
  [ ! -e "$W/out/traces/browser-small-run7-local.csv" ] || fail "old trace kept by --overwrite"
  ;;
symlink_lock)  # a symlink planted as the lock: refused, the target untouched
  mkdir -p "$W/out" && echo keep > "$W/victim"
  ln -s "$W/victim" "$W/out/.swarmform.lock"
  run2 "$BIN" run example-explicit $q --out "$W/out"
  expect_error "$W/rc" "$W/err" "\.swarmform\.lock: is a symbolic link: refused"
  [ "$(cat "$W/victim")" = keep ] || fail "the link's target was written"
  ;;
symlink_tmp)  # symlinks planted as NAME.tmp: the targets outside the folder untouched
  mkdir -p "$W/out" && echo keep > "$W/victim"
  for f in runs.csv.tmp runs.jsonl.tmp manifest.json.tmp summary.md.tmp; do
    ln -s "$W/victim" "$W/out/$f"
  done
  "$BIN" run example-explicit $q --out "$W/out" > /dev/null || fail "the run failed"
  [ "$(cat "$W/victim")" = keep ] || fail "a link's target was written: $(head -c 80 "$W/victim")"
  [ -s "$W/out/runs.jsonl" ] || fail "no records"
  ;;
trace_goal|trace_robot|trace_bomb)  # a tiny trace that would take gigabytes (or an index
  # past int's range, undefined to convert): refused fast and small
  "$BIN" run "$SMALL" --quiet --no-figures --out "$W/out" > /dev/null || fail "first run"
  mkdir -p "$W/out/traces"
  header="t_s,robot,x_m,y_m,heading_rad,speed_mps,goal_i,goal_j,status,link_top,link_left,link_down,link_right"
  if [ "$MODE" = trace_goal ]; then
    printf '%s\n0.0000,0,0,0,0,0,100000000,0,MOVING,,,,\n' "$header" > "$W/out/traces/browser-small-run0-local.csv"
    expect="goal_i': 100000000 is not an integer in \[-1, 1000000\]"
  elif [ "$MODE" = trace_robot ]; then  # found by fuzz_trace: 3.3e101 cast to int
    printf '%s\n0.0000,3.33333e+101,0,0,0,0,0,0,MOVING,,,,\n' "$header" > "$W/out/traces/browser-small-run0-local.csv"
    expect="robot': 3.33333e\+101 is not an integer in \[0, 1000000\]"
  else
    { printf '%s\n' "$header"; head -c 200000000 /dev/zero; } | gzip -1 > "$W/out/traces/browser-small-run0-local.csv.gz"
    expect="more than 64 MiB of trace text \(decompressed\), refused"
  fi
  start=$(date +%s%N)
  if [ -x /usr/bin/time ]; then
    /usr/bin/time -f "%M" -o "$W/rss" "$BIN" report "$W/out" > /dev/null 2> "$W/err"; echo $? > "$W/rc"
  else
    run2 "$BIN" report "$W/out"; echo 0 > "$W/rss"
  fi
  ms=$(( ($(date +%s%N) - start) / 1000000 ))
  expect_error "$W/rc" "$W/err" "$expect"
  rss_kb=$(tail -n 1 "$W/rss")
  echo "integrity $MODE: refused in $ms ms, peak RSS $rss_kb KiB" >&2
  limit_kb=${SWARMFORM_TEST_RSS_LIMIT_KB:-102400}  # 100 MB; more under ASan (integrity.cmake)
  [ "$rss_kb" -lt "$limit_kb" ] || fail "peak RSS $rss_kb KiB, limit $limit_kb KiB"
  [ "$ms" -lt 5000 ] || fail "took $ms ms"  # under a second unloaded; slack for a busy CI box
  ;;
page_escape)  # names, descriptions and foreign SVGs cannot put markup or script in the page
  sed 's|^description = .*|description = "</script><script>alert(1)</script><!--<script>"|' "$SMALL" > "$W/evil.toml"
  "$BIN" run "$W/evil.toml" --quiet --out "$W/out" --run 0 --trace "$W/out/traces" > /dev/null || fail "run"
  printf '<svg xmlns="http://www.w3.org/2000/svg"><script>alert(2)</script></svg>' > "$W/out/evil.svg"
  cp "$W/out/evil.svg" "$W/out/fig-evil.svg"
  cp "$W/out/evil.svg" "$W/out/fig-3-1-not-a-scenario.svg"
  cp "$W/out/evil.svg" "$W/out/fig-3-1-browser-small.svg"  # a name swarmform writes: as an image
  "$BIN" report "$W/out" > /dev/null || fail "report"
  page="$W/out/index.html"
  [ "$(grep -o '<script' "$page" | wc -l)" = 1 ] || fail "more than the page's own <script> in index.html"
  grep -q 'alert' "$page" && ! grep -q '\\u003c/script\\u003e\\u003cscript\\u003ealert(1)' "$page" &&
    fail "the description reached the page unescaped"
  grep -q 'http-equiv="Content-Security-Policy" content="default-src '"'"'none'"'"'' "$page" ||
    fail "no Content-Security-Policy"
  ! grep -Eq 'evil.svg|not-a-scenario' "$page" || fail "a foreign SVG was embedded"
  grep -q 'alt="fig-3-1-browser-small.svg" src="data:image/svg+xml;base64,' "$page" ||
    fail "swarmform's own figure is missing"
  grep -q '<svg xmlns="http://www.w3.org/2000/svg"><script>' "$page" && fail "an SVG was inlined"
  ;;
version_full|help_full)  # --version / --help into a full disk: not exit 0
  flag=--version; [ "$MODE" = help_full ] && flag=--help
  "$BIN" $flag > /dev/full 2> "$W/err"; echo $? > "$W/rc"
  expect_error "$W/rc" "$W/err" "standard output: write error"
  ;;
stderr_closed)  # with stderr closed, no message lands in the lock or a data file
  # (one run: a second one would rewrite the lock file and hide what the first wrote there)
  "$BIN" run example-explicit --quick --no-figures --out "$W/out" > /dev/null 2>&-
  ! grep -rl "swarmform:" "$W/out" > "$W/hits" || fail "messages written into $(cat "$W/hits")"
  "$BIN" run example-explicit --quick --no-figures --out "$W/out" > /dev/null 2>&-  # an error
  ! grep -rl "swarmform:" "$W/out" > "$W/hits" || fail "messages written into $(cat "$W/hits")"
  ;;
golden_empty)  # science-check with an empty golden file: an error (2), not "moved" (1)
  mkdir -p "$W/golden" && : > "$W/golden/runs.jsonl"
  run2 "$DEV" science-check --golden "$W/golden"
  expect_error "$W/rc" "$W/err" "golden/runs.jsonl: holds no records"
  ;;
long_name)  # a 255-character name: refused before the first record, naming the field
  name=$(printf 'n%.0s' $(seq 255))
  # level-1 (Table 3.1, so a figure named after the scenario): the name fits the records but
  # not the figure's file name
  "$BIN" show level-1 | sed "s/^name = .*/name = \"$name\"/" > "$W/long.toml"
  run2 "$BIN" run "$W/long.toml" --quick --quiet --out "$W/out"
  expect_error "$W/rc" "$W/err" "long.toml: field 'name': scenario name of 255 characters is too long"
  [ ! -e "$W/out/runs.jsonl" ] || fail "records committed before the refusal"
  ;;
trace_dir)  # a bad --trace DIR: refused before the first record, naming the option
  run2 "$BIN" run "$SMALL" --quiet --run 0 --trace /dev/null/traces --out "$W/out"
  expect_error "$W/rc" "$W/err" "--trace '/dev/null/traces': cannot be made a folder"
  [ ! -e "$W/out/runs.jsonl" ] || fail "records committed before the refusal"
  ;;
resume_rules)  # the resume refusal caused by --rules names --rules
  "$BIN" run "$SMALL" --quiet --no-figures --out "$W/out" > /dev/null || fail "first run"
  run2 "$BIN" run "$SMALL" --quiet --no-figures --resume --rules engine --out "$W/out"
  expect_error "$W/rc" "$W/err" "different text.*--rules"
  ;;
orca_agents)  # a scene of 20,001 agents: refused with the limit, not hours of work
  awk 'BEGIN { print "scene,agent,px,py,vx,vy,pref_vx,pref_vy,radius,max_speed,time_horizon,time_step";
               for (k = 0; k <= 20000; ++k) printf "0,%d,%d,0,0,0,1,0,0.3,1.1,1,0.01\n", k, k }' > "$W/in.csv"
  run2 "$DEV" orca --input "$W/in.csv"
  expect_error "$W/rc" "$W/err" "in.csv:2: .*scene '0' has 20001 agents .*more than the limit of 20000 agents per scene"
  ;;
trace_rate)  # a huge --trace-rate is printed as 1e+308, not 309 digits
  run2 "$BIN" run "$SMALL" --quiet --run 0 --trace "$W/t" --trace-rate 1e308 --out "$W/out"
  expect_error "$W/rc" "$W/err" "^swarmform: error: (run: )?--trace-rate 1e\+308: allowed \(0, 1000\]"
  ;;
bom)  # a UTF-8 byte-order mark before the TOML text is not an error
  printf '\357\273\277' > "$W/bom.toml" && cat "$SMALL" >> "$W/bom.toml"
  "$BIN" run "$W/bom.toml" --quiet --no-figures --out "$W/out" > /dev/null 2> "$W/err" ||
    fail "a scenario file with a BOM was refused: $(cat "$W/err")"
  ;;
region_capacity)  # a region too small for its robots: file:line, key, and 0.8 (not 0.800000)
  cat > "$W/crowded.toml" <<'TOML'
name = "crowded"
description = "20 robots in a 1 m square"
[robots]
generator = "regions"
[[robots.region]]
count = 20
centre = [0.0, 5.0]
size = [1.0, 1.0]
TOML
  run2 "$BIN" run "$W/crowded.toml" --quiet --no-figures --out "$W/out"
  expect_error "$W/rc" "$W/err" "crowded.toml:6: robots.region\[1\].count: the region cannot hold 20 robots at min_separation_m = 0.8 m"
  ;;
scenario_folder)  # `run NAME` where NAME is a folder or a FIFO here: named as such, not "no built-in"
  mkdir -p "$W/sub" && mkfifo "$W/pipe"
  (cd "$W" && "$BIN" run sub --quiet --out "$W/out") > /dev/null 2> "$W/err"; echo $? > "$W/rc"
  expect_error "$W/rc" "$W/err" "error: sub: is a directory, not a scenario file"
  (sleep 1; cat "$SMALL" > "$W/pipe") &
  (cd "$W" && "$BIN" run pipe --quiet --no-figures --out "$W/out") > /dev/null 2> "$W/err" ||
    fail "a scenario from a FIFO was refused: $(cat "$W/err")"
  mkdir -p "$W/example-explicit"  # a folder named like a built-in (an --out): the built-in wins
  (cd "$W" && "$BIN" run example-explicit --quick --quiet --no-figures --out "$W/o2") > /dev/null 2> "$W/err" ||
    fail "the built-in beside a folder of its name was refused: $(cat "$W/err")"
  ;;
*) fail "unknown mode" ;;
esac
echo "integrity $MODE: ok" >&2
