// swarmform report page: the records table and the trace players (experiments/page.hpp
// documents the data layout and the world -> pixel mapping). Inline, no network.
"use strict";

function decode(b64) {
  const s = atob(b64);
  const bytes = new Uint8Array(s.length);
  for (let k = 0; k < s.length; ++k) bytes[k] = s.charCodeAt(k);
  return bytes.buffer;
}

// ---- records table (sortable) ----
function recordsTable() {
  const table = document.getElementById("records-table");
  if (!table || RECORDS.length === 0) return;
  const cols = [];
  for (const r of RECORDS) for (const k of Object.keys(r)) if (!cols.includes(k)) cols.push(k);
  let sortCol = -1, asc = true;
  const head = document.createElement("thead"), body = document.createElement("tbody");
  const tr = document.createElement("tr");
  cols.forEach((c, k) => {
    const th = document.createElement("th");
    th.textContent = c;
    th.onclick = () => { asc = sortCol === k ? !asc : true; sortCol = k; render(); };
    tr.appendChild(th);
  });
  head.appendChild(tr);
  table.appendChild(head);
  table.appendChild(body);
  function cmp(a, b) {
    const c = cols[sortCol], x = a[c], y = b[c];
    if (x === y) return 0;
    if (x === null || x === undefined) return 1;  // undefined values last either way
    if (y === null || y === undefined) return -1;
    const r = typeof x === "number" && typeof y === "number" ? x - y : String(x).localeCompare(String(y));
    return asc ? r : -r;
  }
  function render() {
    const rows = RECORDS.slice();
    if (sortCol >= 0) rows.sort(cmp);
    const html = [];
    for (const r of rows) {
      html.push("<tr>");
      for (const c of cols) {
        const v = r[c];
        const t = v === null || v === undefined ? "" : typeof v === "number" && !Number.isInteger(v) ? v.toPrecision(6) : typeof v === "object" ? JSON.stringify(v) : String(v);
        html.push("<td>", t.replace(/&/g, "&amp;").replace(/</g, "&lt;"), "</td>");
      }
      html.push("</tr>");
    }
    body.innerHTML = html.join("");
    head.querySelectorAll("th").forEach((th, k) => {
      th.textContent = cols[k] + (k === sortCol ? (asc ? " \u25b2" : " \u25bc") : "");
    });
  }
  render();
}

// ---- players ----
// One sentence per status (thesis section "Status", Algorithm 2; solvers/local/rules.hpp): what
// a robot in place tells its neighbours about free places in its row.
const STATUS_MEANINGS = {
  "MOVING": "driving to its desired place, not there yet, so it says nothing about its row.",
  "FULL": "at its place in a full row (no free place on either side); it leaves FULL for anything but MOVING only after d_F.",
  "C_LEFT": "at its place; its row has free space to the left, so a robot behind may be sent there.",
  "C_RIGHT": "at its place; its row has free space to the right, so a robot behind may be sent there.",
  "C_BOTH": "at its place; its row has free space on both sides.",
  "U_LEFT": "at its place, unsure whether its row has free space to the left (a neighbour there is still MOVING); held at least d_U before a C status.",
  "U_RIGHT": "at its place, unsure whether its row has free space to the right; held at least d_U before a C status.",
  "U_BOTH": "at its place, unsure whether its row has free space on either side; held at least d_U before a C status.",
  "none (optimal)": "a robot of the optimal assignment: it drives to its assigned place and publishes no status.",
};

// The record of a traced run (runs.jsonl): its seed and convergence time. A paired optimal run
// has no record of its own: it shares the local record's configuration and seed, and its
// convergence time is that record's optimal_time_s. Returns {seed, tc, label} or undefined.
function recordOf(trace) {
  const same = (r) => r.scenario === trace.scenario && String(r.run) === String(trace.run);
  const num = (v) => (typeof v === "number" ? v : null);
  // A plug-in's trace says "plugin"; its records say the plug-in's name@version.
  const ours = (r) => r.policy === trace.policy ||
    (trace.policy === "plugin" && r.policy !== "optimal" && r.policy !== "local");
  const own = RECORDS.find((r) => same(r) && ours(r));
  if (own) return {seed: own.seed, tc: num(own.convergence_time_s), label: own.label};
  const pair = trace.policy === "optimal" ? RECORDS.find((r) => same(r) && r.policy !== "optimal") : undefined;
  if (pair) return {seed: pair.seed, tc: num(pair.optimal_time_s), label: "paired optimal run"};
  return undefined;
}

function Player(trace, root) {
  const n = trace.robots, samples = trace.times.length, tEnd = trace.times[samples - 1];
  const xy = new Int16Array(decode(trace.xy));
  const hs = new Uint8Array(decode(trace.hs));
  const goals = new Int32Array(decode(trace.goals));
  const placeBytes = new DataView(decode(trace.places));
  const places = [];  // [x, y, drawn] per place index, metres
  for (let o = 0; o + 5 <= placeBytes.byteLength; o += 5)
    places.push([placeBytes.getInt16(o, true) / 100, placeBytes.getInt16(o + 2, true) / 100, placeBytes.getUint8(o + 4)]);
  // Drawing is in PLAYER_W x PLAYER_H units (the documented mapping); fit() scales them to the
  // canvas's CSS box and the device's pixel ratio.
  const [bx0, by0, bx1, by1] = trace.box;
  const scale = Math.min(PLAYER_W / (bx1 - bx0), PLAYER_H / (by1 - by0));
  const cx = (bx0 + bx1) / 2, cy = (by0 + by1) / 2;
  const px = (x) => PLAYER_W / 2 + (x - cx) * scale;
  const py = (y) => PLAYER_H / 2 + (y - cy) * scale;
  const rec = recordOf(trace);
  const tConv = rec ? rec.tc : null;

  const div = document.createElement("div");
  div.className = "player";
  const title = document.createElement("h3");
  title.className = "player-title";
  title.textContent = trace.scenario + ", run " + trace.run + ", " + trace.policy + " policy, seed " +
      (rec ? String(rec.seed) : "unknown (no record)") + " \u2014 " + n + " robots" +
      (trace.description ? " (" + trace.description + ")" : "");
  const canvas = document.createElement("canvas");
  canvas.width = PLAYER_W;
  canvas.height = PLAYER_H;
  const controls = document.createElement("div");
  controls.className = "controls";
  const play = document.createElement("button");
  play.textContent = "play";
  const timeline = document.createElement("div");
  timeline.className = "timeline";
  const slider = document.createElement("input");
  slider.type = "range";
  slider.min = 0;
  slider.max = tEnd;
  slider.step = "any";
  slider.value = 0;
  slider.setAttribute("aria-label", "time [s]");
  timeline.appendChild(slider);
  // A trace's times have 4 decimals, so a run that converged at its last sample may end 1e-4 s
  // before its record's t_c.
  if (tConv !== null && tConv <= tEnd + 1e-3) {
    const mark = document.createElement("span");
    mark.className = "conv";
    mark.title = "converged at t = " + tConv.toFixed(2) + " s";
    mark.style.left = (100 * Math.min(tConv, tEnd) / tEnd) + "%";  // CSSOM, not a style attribute (CSP)
    timeline.appendChild(mark);
  }
  const speed = document.createElement("select");
  for (const s of [0.25, 0.5, 1, 2, 4, 8]) {
    const o = document.createElement("option");
    o.value = s;
    o.textContent = s + "x";
    if (s === 1) o.selected = true;
    speed.appendChild(o);
  }
  const label = document.createElement("span");
  controls.append(play, timeline, speed, label);
  const conv = document.createElement("div");
  conv.className = "dim conv-note";
  conv.textContent = tConv !== null
      ? "converged at t = " + tConv.toFixed(2) + " s (red mark on the timeline)"
      : "did not converge" + (rec && rec.label ? " (" + rec.label + ")" : rec ? "" : " (no record of this run)") + " by the end of the trace";
  // Legend: every status of this policy, one sentence each; those the trace never shows dimmed.
  const legend = document.createElement("ul");
  legend.className = "legend";
  const shown = new Set();
  for (let k = 1; k < hs.length; k += 2) shown.add(hs[k]);
  const codes = trace.policy === "optimal" ? [STATUS_NAMES.length - 1] : STATUS_NAMES.map((_, k) => k).slice(0, -1);
  for (const c of shown) if (!codes.includes(c)) codes.push(c);
  for (const c of codes) {
    const li = document.createElement("li");
    if (!shown.has(c)) li.className = "absent";
    const swatch = document.createElement("i");  // no style attribute: the page's CSP forbids one
    swatch.style.background = STATUS_COLOURS[c];
    const b = document.createElement("b");
    b.textContent = STATUS_NAMES[c];
    li.append(swatch, b, ": " + (STATUS_MEANINGS[STATUS_NAMES[c]] || "") + (shown.has(c) ? "" : " (not in this run)"));
    legend.appendChild(li);
  }
  // Scale bar: ~100 drawing units long, a 1-2-5 series of metres, labelled on the canvas.
  const nice = [0.1, 0.2, 0.5, 1, 2, 5, 10, 20, 50, 100, 200, 500, 1000];
  let bar = nice[0];
  for (const v of nice) if (v * scale <= 120) bar = v;
  const barText = (bar < 1 ? bar.toFixed(1) : String(bar)) + " m";
  const note = document.createElement("div");
  note.className = "dim";
  note.textContent = "grey rings: formation places (n_c = " + trace.columns + ", d = " + trace.spacing +
      " m); lines: each robot to its desired place; disc colour: status (below); scale bar " + barText + ".";
  div.append(title, canvas, controls, conv, legend, note);
  root.appendChild(div);
  const ctx = canvas.getContext("2d");

  function frameAt(t) {  // index of the last sample at or before t, and the fraction to the next
    let lo = 0, hi = samples - 1;
    if (t <= trace.times[0]) return [0, 0];
    if (t >= trace.times[hi]) return [hi, 0];
    while (hi - lo > 1) {
      const mid = (lo + hi) >> 1;
      if (trace.times[mid] <= t) lo = mid; else hi = mid;
    }
    return [lo, (t - trace.times[lo]) / (trace.times[lo + 1] - trace.times[lo])];
  }
  let current = 0, textScale = 1;  // drawing units per CSS px: labels stay 14 px on a phone
  function draw(t) {
    current = t;
    const [f, a] = frameAt(t);
    const g = Math.min(f + 1, samples - 1);
    ctx.fillStyle = "#ffffff";
    ctx.fillRect(0, 0, PLAYER_W, PLAYER_H);
    const rpx = trace.radius * scale;
    ctx.strokeStyle = "#c8c8c8";
    ctx.lineWidth = 1;
    for (const p of places) {
      if (!p[2]) continue;
      ctx.beginPath();
      ctx.arc(px(p[0]), py(p[1]), rpx, 0, 2 * Math.PI);
      ctx.stroke();
    }
    const X = new Float64Array(n), Y = new Float64Array(n);
    for (let r = 0; r < n; ++r) {
      const i = 2 * (f * n + r), j = 2 * (g * n + r);
      X[r] = px((xy[i] + a * (xy[j] - xy[i])) / 100);
      Y[r] = py((xy[i + 1] + a * (xy[j + 1] - xy[i + 1])) / 100);
    }
    ctx.strokeStyle = "#9a9a9a";
    ctx.beginPath();
    for (let r = 0; r < n; ++r) {
      const p = places[goals[f * n + r]];
      if (!p) continue;
      ctx.moveTo(X[r], Y[r]);
      ctx.lineTo(px(p[0]), py(p[1]));
    }
    ctx.stroke();
    for (let r = 0; r < n; ++r) {
      ctx.fillStyle = STATUS_COLOURS[hs[2 * (f * n + r) + 1]];
      ctx.beginPath();
      ctx.arc(X[r], Y[r], rpx, 0, 2 * Math.PI);
      ctx.fill();
    }
    ctx.strokeStyle = "#ffffff";  // heading ticks, away from the centre (tests read it)
    ctx.lineWidth = Math.max(1, rpx / 4);
    ctx.beginPath();
    for (let r = 0; r < n; ++r) {
      const h = hs[2 * (f * n + r)] / 256 * 2 * Math.PI, c = Math.cos(h), s = Math.sin(h);
      ctx.moveTo(X[r] + 0.5 * rpx * c, Y[r] + 0.5 * rpx * s);
      ctx.lineTo(X[r] + 0.95 * rpx * c, Y[r] + 0.95 * rpx * s);
    }
    ctx.stroke();
    // Scale bar with its length, bottom left inside the padding.
    ctx.fillStyle = "#000000";
    ctx.fillRect(10, PLAYER_H - 12, bar * scale, 3);
    ctx.font = Math.round(14 * textScale) + "px system-ui, sans-serif";
    ctx.textBaseline = "bottom";
    ctx.fillText(barText, 10, PLAYER_H - 15);
    label.textContent = "t = " + t.toFixed(2) + " s / " + tEnd.toFixed(2) + " s";
  }
  // Drawing resolution from the canvas's CSS box and devicePixelRatio (sharp on any screen).
  function fit() {
    const w = canvas.clientWidth || PLAYER_W, dpr = window.devicePixelRatio || 1;
    const W = Math.max(1, Math.round(w * dpr)), H = Math.max(1, Math.round(w * PLAYER_H / PLAYER_W * dpr));
    if (canvas.width !== W || canvas.height !== H) {
      canvas.width = W;
      canvas.height = H;
    }
    ctx.setTransform(W / PLAYER_W, 0, 0, H / PLAYER_H, 0, 0);
    textScale = Math.min(2.5, PLAYER_W / w);
    draw(current);
  }
  let playing = false, last = 0;
  function tick(now) {
    if (!playing) return;
    const dt = (now - last) / 1000;
    last = now;
    let t = Number(slider.value) + dt * Number(speed.value);
    if (t >= tEnd) { t = tEnd; playing = false; play.textContent = "play"; }
    slider.value = t;
    draw(t);
    if (playing) requestAnimationFrame(tick);
  }
  play.onclick = () => {
    playing = !playing;
    play.textContent = playing ? "pause" : "play";
    if (playing) {
      if (Number(slider.value) >= tEnd) slider.value = 0;
      last = performance.now();
      requestAnimationFrame(tick);
    }
  };
  slider.oninput = () => draw(Number(slider.value));
  this.show = (t) => { slider.value = t; draw(t); };
  this.fit = fit;
  this.title = title.textContent;
  this.div = div;
}

function main() {
  recordsTable();
  const params = new URLSearchParams(location.hash.replace(/^#/, ""));
  const root = document.getElementById("players");
  // The traces of one run (local and its paired optimal run) share a row: side by side.
  const rows = new Map();
  const players = TRACES.map((t) => {
    const key = t.scenario + "\u0000" + t.run;
    if (!rows.has(key)) {
      const row = document.createElement("div");
      row.className = "pair";
      root.appendChild(row);
      rows.set(key, row);
    }
    return new Player(t, rows.get(key));
  });
  if (params.has("t") && players.length > 0) {
    let k = 0;
    if (params.has("trace")) k = Math.max(0, TRACES.findIndex((t) => t.name === params.get("trace")));
    document.body.classList.add("solo");
    players.forEach((p, j) => { if (j !== k) p.div.classList.add("other"); });
    document.title = players[k].title;
    players[k].fit();
    players[k].show(Number(params.get("t")));
  }
  players.forEach((p) => p.fit());
  let pending = false;
  window.addEventListener("resize", () => {
    if (pending) return;
    pending = true;
    requestAnimationFrame(() => { pending = false; players.forEach((p) => p.fit()); });
  });
  window.swarmformPlayers = players;  // for a console or a timing script: players[k].show(t)
}
main();
