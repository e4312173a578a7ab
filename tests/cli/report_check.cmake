# Script mode (cmake -P) body of the tests in report.cmake: BIN (swarmform), CHECK
# (report_png_check), SCENARIO (tests/support/small.toml), WORK_DIR, MODE.

# tests/CMakeLists.txt includes every tests/cli/*.cmake at configure time: this file is a
# script, not a test list, so it does nothing unless run with -P.
if(NOT CMAKE_SCRIPT_MODE_FILE)
  return()
endif()
file(REMOVE_RECURSE ${WORK_DIR})
file(MAKE_DIRECTORY ${WORK_DIR})
set(out ${WORK_DIR}/out)

function(must_run)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE o ERROR_VARIABLE e)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "${ARGN}\nexit ${rc}\n${o}\n${e}")
  endif()
  set(last_out "${o}" PARENT_SCOPE)
endfunction()

function(must_fail expect)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE o ERROR_VARIABLE e)
  if(NOT rc EQUAL 2)
    message(FATAL_ERROR "${ARGN}: exit ${rc}, expected 2\n${o}\n${e}")
  endif()
  string(FIND "${e}" "swarmform: error: ${expect}" at)
  if(at LESS 0)
    message(FATAL_ERROR "${ARGN}: stderr lacks 'swarmform: error: ${expect}':\n${e}")
  endif()
endfunction()

if(MODE STREQUAL "campaign_page")
  # Issue 37: a campaign ends with its page (before, only `swarmform report` or ci/main wrote
  # one), made after the tables and the manifest it shows; --no-page skips it.
  must_run(${BIN} run ${SCENARIO} --out ${out} --run 0 --trace ${out}/traces --quiet)
  if(NOT EXISTS ${out}/index.html)
    message(FATAL_ERROR "run wrote no ${out}/index.html")
  endif()
  file(READ ${out}/index.html html)
  file(STRINGS ${out}/summary.md summary_lines REGEX "browser-small")
  list(GET summary_lines 0 summary_line)
  string(REGEX MATCH "[0-9]+\\.[0-9]+" number "${summary_line}")
  foreach(needle "const TRACES = [{\"name\":\"browser-small-run0-local\"" "${number}")
    string(FIND "${html}" "${needle}" at)
    if(needle STREQUAL "" OR at LESS 0)
      message(FATAL_ERROR "the campaign's index.html lacks '${needle}' (summary: ${summary_line})")
    endif()
  endforeach()
  # The manifest's end time is written before the page: the page shows it, not "-".
  if("${html}" MATCHES "start / end \\(UTC\\)</th><td>[^<]* / -</td>")
    message(FATAL_ERROR "the page was written before the manifest's end time")
  endif()
  # Without traces: still a page, no players.
  must_run(${BIN} run ${SCENARIO} --out ${WORK_DIR}/plain --quiet)
  if(NOT EXISTS ${WORK_DIR}/plain/index.html)
    message(FATAL_ERROR "run without --trace wrote no index.html")
  endif()
  must_run(${BIN} run ${SCENARIO} --out ${WORK_DIR}/nopage --quiet --no-page)
  if(EXISTS ${WORK_DIR}/nopage/index.html OR NOT EXISTS ${WORK_DIR}/nopage/summary.md)
    message(FATAL_ERROR "--no-page: index.html written or summary.md missing")
  endif()
  # Issue 37: a paired run under the engine profile records baseline "centred" where the file
  # says nothing (row-major): summary.md and the page's provenance say so, and why.
  file(READ ${SCENARIO} text)
  string(REPLACE "pairing = \"none\"" "pairing = \"paired\"" text "${text}")
  file(WRITE ${WORK_DIR}/paired.toml "${text}")
  must_run(${BIN} run ${WORK_DIR}/paired.toml --out ${WORK_DIR}/paired --quiet)
  file(READ ${WORK_DIR}/paired/runs.jsonl recs)
  if(NOT recs MATCHES "\"baseline\":\"centred\"")
    message(FATAL_ERROR "paired records do not say baseline centred:\n${recs}")
  endif()
  file(READ ${WORK_DIR}/paired/summary.md summary)
  file(READ ${WORK_DIR}/paired/index.html html)
  foreach(where summary html)
    string(FIND "${${where}}" "leaves the default" a)
    string(FIND "${${where}}" "engine rules profile (rules.optimal_last_row =" b)
    if(a LESS 0 OR b LESS 0)
      message(FATAL_ERROR "${where} does not say why the baseline is centred:\n${${where}}")
    endif()
  endforeach()
  must_run(${BIN} run ${WORK_DIR}/paired.toml --out ${WORK_DIR}/paired-text --quiet --rules text)
  file(READ ${WORK_DIR}/paired-text/summary.md summary)
  string(FIND "${summary}" "engine rules profile" a)
  if(NOT a LESS 0)
    message(FATAL_ERROR "--rules text keeps row-major, yet summary.md has the note:\n${summary}")
  endif()
  # `report` afterwards still writes it (as ci/main once did).
  must_run(${BIN} report ${WORK_DIR}/nopage)
  if(NOT EXISTS ${WORK_DIR}/nopage/index.html)
    message(FATAL_ERROR "report after --no-page wrote no index.html")
  endif()
  return()
endif()

if(MODE STREQUAL "trace_errors")
  must_fail("--trace DIR needs --run I" ${BIN} run ${SCENARIO} --out ${out} --trace ${out}/t)
  must_fail("--trace-runs needs --trace DIR" ${BIN} run ${SCENARIO} --out ${out} --trace-runs 0)
  must_fail("--trace-runs '0,x'" ${BIN} run ${SCENARIO} --out ${out} --trace ${out}/t --trace-runs 0,x)
  must_fail("--trace-rate" ${BIN} run ${SCENARIO} --out ${out} --trace ${out}/t --run 0 --trace-rate 0)
  must_fail("--trace with --run I traces run I" ${BIN} run ${SCENARIO} --out ${out} --trace ${out}/t
            --run 0 --trace-runs 0)
  must_fail("report: " ${BIN} report)
  must_fail("'${WORK_DIR}/none' is not a folder" ${BIN} report ${WORK_DIR}/none)
  # Issue 37: a --traces folder that does not exist is an error, and the page already there (with
  # its player) is left as it was (it was silently replaced by one without players).
  must_run(${BIN} run ${SCENARIO} --out ${out} --run 0 --trace ${out}/traces --quiet)
  must_run(${BIN} report ${out})
  file(SHA256 ${out}/index.html before)
  must_fail("--traces '${WORK_DIR}/nonexist': not a folder" ${BIN} report ${out} --traces
            ${WORK_DIR}/nonexist)
  file(SHA256 ${out}/index.html after)
  if(NOT before STREQUAL after)
    message(FATAL_ERROR "report --traces nonexist changed ${out}/index.html")
  endif()
  # Issue 37: --resume --trace on a finished campaign re-runs nothing, so it traces nothing: it
  # must say so (it said nothing, exit 0).
  execute_process(COMMAND ${BIN} run ${SCENARIO} --out ${out} --run 0 --resume --trace
                          ${WORK_DIR}/again --quiet
                  RESULT_VARIABLE rc OUTPUT_VARIABLE o ERROR_VARIABLE e)
  if(NOT rc EQUAL 0 OR NOT e MATCHES "swarmform: note: 1 run\\(s\\) to trace are already recorded"
     OR NOT e MATCHES "browser-small run 0 local" OR NOT e MATCHES "no trace is written")
    message(FATAL_ERROR "--resume --trace of a finished campaign (exit ${rc}) did not say that "
                        "nothing was traced:\n${e}")
  endif()
  return()
endif()

if(MODE STREQUAL "browser")
  # Issue 36: a description that would end the page's script early (</script><script>) or put
  # the HTML parser in its "script data escaped" state (<!--): the page must still work.
  file(READ ${SCENARIO} text)
  string(REGEX REPLACE "description = \"[^\"]*\""
         "description = \"</script><script>document.body.innerHTML='owned'</script><!--<script>\""
         text "${text}")
  set(SCENARIO ${WORK_DIR}/hostile.toml)
  file(WRITE ${SCENARIO} "${text}")
endif()
set(gzip_flag "")
if(MODE STREQUAL "trace_gzip")
  set(gzip_flag --trace-gzip)
endif()
must_run(${BIN} run ${SCENARIO} --out ${out} --run 0 --trace ${out}/traces --quiet ${gzip_flag})
if(MODE STREQUAL "trace_gzip")
  set(trace ${out}/traces/browser-small-run0-local.csv.gz)
  file(READ ${trace} magic LIMIT 2 HEX)
  if(NOT magic STREQUAL "1f8b")
    message(FATAL_ERROR "${trace} is not gzip (starts with ${magic})")
  endif()
else()
  set(trace ${out}/traces/browser-small-run0-local.csv)
  file(STRINGS ${trace} head LIMIT_COUNT 2)
  list(GET head 0 header)
  if(NOT header STREQUAL "t_s,robot,x_m,y_m,heading_rad,speed_mps,goal_i,goal_j,status,link_top,link_left,link_down,link_right")
    message(FATAL_ERROR "trace header: ${header}")
  endif()
endif()
must_run(${BIN} report ${out})
set(page ${out}/index.html)
file(READ ${page} html)
foreach(needle "<h2>Where it came from</h2>" "campaign seed" "browser-small" "runs.jsonl"
               "const TRACES = [{\"name\":\"browser-small-run0-local\"")
  string(FIND "${html}" "${needle}" at)
  if(at LESS 0)
    message(FATAL_ERROR "index.html lacks '${needle}'")
  endif()
endforeach()
# Issue 37: 64-bit values reach JavaScript as strings (a number rounds beyond 2^53: the page
# showed 15425412610638854000 for ...853782), with the digits of runs.jsonl.
file(STRINGS ${out}/runs.jsonl first_record LIMIT_COUNT 1)
string(REGEX MATCH "\"seed\":([0-9]+)" m "${first_record}")
set(seed_digits ${CMAKE_MATCH_1})
foreach(field seed campaign_seed)
  if("${html}" MATCHES "\"${field}\":[0-9]")
    message(FATAL_ERROR "index.html carries ${field} as a JSON number (JavaScript rounds it)")
  endif()
  if(NOT "${html}" MATCHES "\"${field}\":\"[0-9]+\"")
    message(FATAL_ERROR "index.html lacks ${field} as a string")
  endif()
endforeach()
string(FIND "${html}" "\"seed\":\"${seed_digits}\"" at)
if(seed_digits STREQUAL "" OR at LESS 0)
  message(FATAL_ERROR "index.html lacks the seed '${seed_digits}' of runs.jsonl as a string")
endif()
# Self-contained: nothing fetched (an SVG's xmlns is a name, not a fetch).
foreach(bad "src=\"http" "href=\"http" "<link" "src=\"//" "url(http" "@import")
  string(FIND "${html}" "${bad}" at)
  if(NOT at LESS 0)
    message(FATAL_ERROR "index.html refers outside itself: '${bad}'")
  endif()
endforeach()
if(NOT MODE STREQUAL "browser")
  return()
endif()

find_program(CHROMIUM NAMES chromium chromium-browser)
if(NOT CHROMIUM)
  message("SKIPPED: chromium is not installed (ci/setup installs it)")
  return()
endif()
set(t1 0.5)
set(t2 8.5)  # statuses differ by then: FULL, U_LEFT, U_RIGHT, MOVING
foreach(k 1 2)
  set(png ${WORK_DIR}/shot${k}.png)
  # --virtual-time-budget: the screenshot waits until the page's script has run.
  execute_process(COMMAND ${CHROMIUM} --headless --no-sandbox --disable-gpu --hide-scrollbars
                          --force-device-scale-factor=1 --window-size=800,600
                          --user-data-dir=${WORK_DIR}/profile --virtual-time-budget=3000
                          --screenshot=${png} "file://${page}#t=${t${k}}"
                  RESULT_VARIABLE rc OUTPUT_VARIABLE o ERROR_VARIABLE e TIMEOUT 60)
  if(NOT rc EQUAL 0 OR NOT EXISTS ${png})
    message(FATAL_ERROR "chromium screenshot failed (exit ${rc}):\n${o}\n${e}")
  endif()
endforeach()
# The records table was filled by the page's script (it is empty in the HTML).
execute_process(COMMAND ${CHROMIUM} --headless --no-sandbox --disable-gpu
                        --user-data-dir=${WORK_DIR}/profile --virtual-time-budget=3000 --dump-dom
                        "file://${page}"
                RESULT_VARIABLE rc OUTPUT_VARIABLE dom ERROR_VARIABLE e TIMEOUT 60)
if(NOT rc EQUAL 0 OR NOT dom MATCHES "id=\"records-table\"[^>]*><thead>.*<td>browser-small</td>")
  message(FATAL_ERROR "the records table is empty after the script ran (exit ${rc}):\n${e}")
endif()
if(dom MATCHES "<body>owned")  # what the description's script would leave
  message(FATAL_ERROR "the scenario description ran as script")
endif()
must_run(${CHECK} ${trace} ${SCENARIO} ${WORK_DIR}/shot1.png ${t1} ${WORK_DIR}/shot2.png ${t2})
message("${last_out}")

# Issue 37, the page on every screen: a sweep of a paired copy of the scenario, run 0 traced
# (local and optimal of each grid point). Its page must carry the sweep table, each player's
# title (scenario, run, policy, seed), a status legend of one sentence per status, a scale bar
# labelled on the canvas, the convergence mark, a run's two players side by side, and no element
# wider than the viewport at 360 px and 2560 px.
string(REPLACE "pairing = \"none\"" "pairing = \"paired\"" text "${text}")
file(WRITE ${WORK_DIR}/paired.toml "${text}")
set(sw ${WORK_DIR}/sweep)
must_run(${BIN} sweep ${WORK_DIR}/paired.toml --set formation.columns=2,3 --runs 1 --out ${sw}
         --run 0 --trace ${sw}/traces --quiet)
must_run(${BIN} report ${sw})
file(READ ${sw}/index.html html)
file(STRINGS ${sw}/runs.jsonl first_record LIMIT_COUNT 1)
string(REGEX MATCH "\"seed\":([0-9]+)" m "${first_record}")
set(sweep_seed ${CMAKE_MATCH_1})
foreach(needle "<section id=\"sweep\"><h2>Sweep</h2>" "<th>formation.columns</th>"
               "<th>Robot-steps/s local</th>" "<div class=\"wide\">"
               "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">")
  string(FIND "${html}" "${needle}" at)
  if(at LESS 0)
    message(FATAL_ERROR "the sweep's index.html lacks '${needle}'")
  endif()
endforeach()
# The sweep table's rows, escaped cells: "1 / 1" converged local / optimal at both points.
if(NOT html MATCHES "<tr><td>2</td><td>1</td><td>1 / 1</td>"
   OR NOT html MATCHES "<tr><td>3</td><td>1</td><td>1 / 1</td>")
  message(FATAL_ERROR "the sweep table's rows (formation.columns 2 and 3) are not on the page")
endif()
# A probe copy of the page (the test's, not the product's): without the CSP, a script before the
# page's records every text drawn on a canvas, one after it writes what the layout measures.
string(REGEX REPLACE "<meta http-equiv=\"Content-Security-Policy\"[^>]*>" "" probe "${html}")
string(FIND "${probe}" "<script>\nconst RECORDS" at)
if(at LESS 0)
  message(FATAL_ERROR "the page's script is not where expected")
endif()
string(SUBSTRING "${probe}" 0 ${at} head)
string(SUBSTRING "${probe}" ${at} -1 tail)
set(pre "<script>window.__texts=[];{const f=CanvasRenderingContext2D.prototype.fillText;CanvasRenderingContext2D.prototype.fillText=function(t,...a){window.__texts.push(String(t));return f.call(this,t,...a);};}</script>\n")
set(post [=[<script>{
const out=[], q=(s)=>[...document.querySelectorAll(s)];
out.push("scrollWidth="+document.scrollingElement.scrollWidth, "innerWidth="+innerWidth);
out.push("overflow="+q("body *").filter((e)=>e.getBoundingClientRect().right>innerWidth+0.5&&!e.parentElement.closest(".wide,.scroll")).map((e)=>e.tagName+"."+e.className).join(","));
out.push("labels="+window.__texts.filter((t)=>/^[0-9.]+ m$/.test(t)).length);
const pair=q(".pair")[0], c=pair?[...pair.querySelectorAll("canvas")]:[];
out.push("pairPlayers="+c.length);
if(c.length===2){const a=c[0].getBoundingClientRect(),b=c[1].getBoundingClientRect();out.push("sideBySide="+(Math.abs(a.top-b.top)<1&&b.left>=a.right));}
out.push("canvasFits="+c.every((e)=>e.width===Math.round(e.clientWidth*devicePixelRatio)&&e.clientWidth<=innerWidth));
out.push("legend="+q(".pair .player")[0].querySelectorAll(".legend li").length);
out.push("conv="+q(".pair .player")[0].querySelectorAll(".timeline .conv").length);
parent.postMessage(out.join(";")+";","*");
}</script>
]=])
string(REPLACE "</body>" "${post}</body>" tail "${tail}")
file(WRITE ${sw}/probe.html "${head}${pre}${tail}")
# Headless Chromium's window is at least 500 px wide: the page is measured and shot inside an
# iframe of the width wanted (its own viewport: innerWidth, media queries), which posts the probe.
foreach(width 360 2560)
  set(window ${width})
  if(window LESS 800)
    set(window 800)
  endif()
  file(WRITE ${sw}/frame-${width}.html
       "<!DOCTYPE html><html><head><meta charset=\"utf-8\"><style>body{margin:0}iframe{border:0;display:block}</style></head><body><iframe src=\"probe.html\" width=\"${width}\" height=\"2400\"></iframe><script>addEventListener('message',(e)=>document.body.setAttribute('data-probe',e.data));</script></body></html>\n")
  set(png ${WORK_DIR}/page-${width}.png)
  execute_process(COMMAND ${CHROMIUM} --headless --no-sandbox --disable-gpu --hide-scrollbars
                          --force-device-scale-factor=1 --window-size=${window},2400
                          --user-data-dir=${WORK_DIR}/profile --virtual-time-budget=3000
                          --screenshot=${png} "file://${sw}/frame-${width}.html"
                  RESULT_VARIABLE rc OUTPUT_VARIABLE o ERROR_VARIABLE e TIMEOUT 60)
  if(NOT rc EQUAL 0 OR NOT EXISTS ${png})
    message(FATAL_ERROR "chromium screenshot at ${width} px failed (exit ${rc}):\n${o}\n${e}")
  endif()
  execute_process(COMMAND ${CHROMIUM} --headless --no-sandbox --disable-gpu --hide-scrollbars
                          --force-device-scale-factor=1 --window-size=${window},2400
                          --user-data-dir=${WORK_DIR}/profile --virtual-time-budget=3000
                          --dump-dom "file://${sw}/frame-${width}.html"
                  RESULT_VARIABLE rc OUTPUT_VARIABLE frame ERROR_VARIABLE e TIMEOUT 60)
  execute_process(COMMAND ${CHROMIUM} --headless --no-sandbox --disable-gpu --hide-scrollbars
                          --force-device-scale-factor=1 --window-size=${window},2400
                          --user-data-dir=${WORK_DIR}/profile --virtual-time-budget=3000
                          --dump-dom "file://${sw}/index.html"
                  RESULT_VARIABLE rc2 OUTPUT_VARIABLE dom ERROR_VARIABLE e2 TIMEOUT 60)
  string(REGEX MATCH "data-probe=\"([^\"]*)\"" m "${frame}")
  set(p "${CMAKE_MATCH_1}")
  message("${width} px: ${p}")
  if(NOT rc EQUAL 0 OR NOT rc2 EQUAL 0 OR p STREQUAL "")
    message(FATAL_ERROR "the probe page at ${width} px wrote nothing (exit ${rc}, ${rc2}):\n${e}")
  endif()
  string(REGEX MATCH "scrollWidth=([0-9]+);innerWidth=([0-9]+);" m "${p}")
  if(NOT CMAKE_MATCH_2 EQUAL ${width} OR CMAKE_MATCH_1 GREATER CMAKE_MATCH_2)
    message(FATAL_ERROR "at ${width} px the page is wider than the viewport: ${p}")
  endif()
  foreach(want "overflow=;" "pairPlayers=2;" "canvasFits=true;" "legend=8;" "conv=1;")
    string(FIND "${p}" "${want}" at)
    if(at LESS 0)
      message(FATAL_ERROR "at ${width} px the probe lacks '${want}': ${p}")
    endif()
  endforeach()
  if(NOT p MATCHES "labels=[1-9]")
    message(FATAL_ERROR "at ${width} px no scale bar label (\"N m\") was drawn: ${p}")
  endif()
  if(width EQUAL 2560 AND NOT p MATCHES "sideBySide=true;")
    message(FATAL_ERROR "at 2560 px a run's local and optimal players are not side by side: ${p}")
  endif()
  # The titles and the legend's sentences, as the script left them.
  foreach(needle "browser-small-columns-2, run 0, local policy, seed ${sweep_seed}"
                 "browser-small-columns-2, run 0, optimal policy, seed ${sweep_seed}"
                 "<b>C_LEFT</b>: at its place; its row has free space to the left"
                 "<b>U_BOTH</b>: at its place, unsure whether its row has free space on either"
                 "<b>none (optimal)</b>: a robot of the optimal assignment")
    string(FIND "${dom}" "${needle}" at)
    if(at LESS 0)
      message(FATAL_ERROR "at ${width} px the page lacks '${needle}'")
    endif()
  endforeach()
endforeach()
# The solo view says which run it shows: the page's title is the player's.
execute_process(COMMAND ${CHROMIUM} --headless --no-sandbox --disable-gpu
                        --user-data-dir=${WORK_DIR}/profile --virtual-time-budget=3000 --dump-dom
                        "file://${sw}/index.html#trace=browser-small-columns-3-run0-optimal&t=1"
                RESULT_VARIABLE rc OUTPUT_VARIABLE dom ERROR_VARIABLE e TIMEOUT 60)
if(NOT dom MATCHES "<title>browser-small-columns-3, run 0, optimal policy, seed ${sweep_seed}")
  message(FATAL_ERROR "the solo view's title does not name its run (exit ${rc}):\n${e}")
endif()
