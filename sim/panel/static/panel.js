// alpha69 panel: a view of the run in the server (server-sent events in, POSTs out).
"use strict";

const $ = (id) => document.getElementById(id);
const SVGNS = "http://www.w3.org/2000/svg";
const DIAL = { lo: -10, hi: 30, sweep: 270 };       // the alpha dial: degrees of alpha, of arc
const state = { program: null, runId: null, snap: null, updates: [], lamps: {},
                prevScratch: {} };

function dialAngle(alphaDeg) {
  const a = Math.max(DIAL.lo, Math.min(DIAL.hi, alphaDeg));
  return -DIAL.sweep / 2 + (a - DIAL.lo) / (DIAL.hi - DIAL.lo) * DIAL.sweep;
}

function polar(r, angle) {
  const t = (angle - 90) * Math.PI / 180;
  return [r * Math.cos(t), r * Math.sin(t)];
}

function el(tag, attrs, parent) {
  const e = document.createElementNS(SVGNS, tag);
  for (const [k, v] of Object.entries(attrs || {})) e.setAttribute(k, v);
  if (parent) parent.appendChild(e);
  return e;
}

function buildDial() {
  const g = $("aoa-ticks");
  for (let a = DIAL.lo; a <= DIAL.hi; a += 1) {
    const major = a % 5 === 0;
    const [x1, y1] = polar(major ? 78 : 86, dialAngle(a));
    const [x2, y2] = polar(94, dialAngle(a));
    el("line", { x1, y1, x2, y2, class: major ? "tick" : "tick minor" }, g);
    if (major) {
      const [tx, ty] = polar(66, dialAngle(a));
      el("text", { x: tx, y: ty, class: "tick-label" }, g).textContent = String(a);
    }
  }
  const p = $("adi-pitch");
  for (let d = -30; d <= 30; d += 10) {
    if (d === 0) continue;
    const y = -d * 2, w = 18;
    el("line", { x1: -w, y1: y, x2: w, y2: y, class: "pitch-line" }, p);
  }
}

function bandArc(center, half) {
  const a0 = dialAngle(center - half), a1 = dialAngle(center + half);
  const [x0, y0] = polar(100, a0), [x1, y1] = polar(100, a1);
  return `M${x0},${y0} A100,100 0 0 1 ${x1},${y1}`;
}

function lamps(id, bits) {
  if (state.lamps[id] && state.lamps[id].length === bits) return state.lamps[id];
  const box = $(id);
  box.textContent = "";
  const list = [];
  for (let i = 0; i < bits; i++) {
    const s = document.createElement("span");
    s.className = "lamp";
    box.appendChild(s);
    list.push(s);
  }
  state.lamps[id] = list;
  return list;
}

function showBits(id, value, bits) {
  const list = lamps(id, bits);
  for (let i = 0; i < bits; i++) {
    const on = (value >> (bits - 1 - i)) & 1;
    list[i].classList.toggle("on", !!on);
  }
}

function hex(v, digits) { return v.toString(16).toUpperCase().padStart(digits, "0"); }
function fmt(v, d) { return (v === null || v === undefined || !isFinite(v)) ? "-" : v.toFixed(d); }

async function post(body) {
  const r = await fetch("/api/control", { method: "POST",
    headers: { "Content-Type": "application/json" }, body: JSON.stringify(body) });
  const j = await r.json().catch(() => ({}));
  $("message").textContent = r.ok ? "" : (j.error || `error ${r.status}`);
  return r.ok;
}

function fillSelect(id, items, current) {
  const s = $(id);
  s.textContent = "";
  for (const [value, label] of items) {
    const o = document.createElement("option");
    o.value = value; o.textContent = label;
    if (String(value) === String(current)) o.selected = true;
    s.appendChild(o);
  }
}

let OPTIONS = null;

function machineOptions() {
  const m = OPTIONS.machines.find((x) => x.name === $("machine").value) || OPTIONS.machines[0];
  fillSelect("engine", m.engines.map((e) => [e, e]), OPTIONS.current.engine);
}

async function loadOptions() {
  OPTIONS = await (await fetch("/api/options")).json();
  const c = OPTIONS.current;
  fillSelect("machine", OPTIONS.machines.map((m) => [m.name, m.title]), c.machine);
  machineOptions();
  fillSelect("fc", OPTIONS.fcs.map((f) => [f.fc, f.label]), c.fc);
  fillSelect("maneuver", OPTIONS.maneuvers.map((m) => [m, m]), c.maneuver);
  fillSelect("turbulence", OPTIONS.turbulence.map((t) => [t, t]), c.turbulence);
}

async function loadProgram() {
  const p = await (await fetch("/api/program")).json();
  if (!p.run_id || !p.layout) return;
  state.program = p;
  state.runId = p.run_id;
  $("machine-title").textContent = p.title;
  $("registers").hidden = p.layout !== "registers";
  $("board-view").hidden = p.layout !== "board";
  const steps = $("step-buttons");
  steps.textContent = "";
  for (const [by, label] of p.steps) {
    const b = document.createElement("button");
    b.id = `step-${by}`;
    b.textContent = `step ${label}`;
    b.onclick = () => post({ action: "step", by });
    steps.appendChild(b);
  }
  fillSelect("upset-word", [["", "random word"], ...p.upset_words.map((w) => [w, w])], "");
  const bits = [["", "random"]];
  for (let i = 0; i < p.bits; i++) bits.push([String(i), String(i)]);
  fillSelect("upset-bit", bits, "");
  if (p.layout === "registers") {
    const box = $("listing");
    box.textContent = "";
    for (const row of p.rom) {
      const d = document.createElement("div");
      d.id = `rom-${row.addr}`;
      d.dataset.addr = row.addr;
      d.textContent = row.text;
      if (row.src) {
        const s = document.createElement("span");
        s.className = "src";
        s.textContent = "   ; " + row.src;
        d.appendChild(s);
      }
      box.appendChild(d);
    }
  } else {
    const board = $("board");
    board.textContent = "";
    for (const u of p.units) {
      const d = document.createElement("div");
      d.className = "unit" + (u.used ? "" : " unused");
      d.id = `unit-${u.slot}`;
      d.innerHTML = `<span class="slot"></span><div class="name"></div>` +
        `<div><span class="lbl">Y</span><span class="y"></span></div>` +
        `<div><span class="inc z"></span> <span class="val"></span></div>`;
      d.querySelector(".slot").textContent = u.slot;
      d.querySelector(".name").textContent = u.name;
      d.title = u.text || u.name;
      board.appendChild(d);
    }
  }
}

function showMachine(m) {
  if (!state.program) return;
  if (m.layout === "registers") {
    showBits("lamps-a", m.a, 16); $("reg-a").textContent = hex(m.a, 4);
    showBits("lamps-mq", m.mq, 16); $("reg-mq").textContent = hex(m.mq, 4);
    showBits("lamps-x", m.x, 16); $("reg-x").textContent = hex(m.x, 4);
    showBits("lamps-pc", m.pc, 8); $("reg-pc").textContent = `${m.pc} (${m.pc.toString(8).padStart(3, "0")}o)`;
    const ph = lamps("lamps-phase", m.phases.length);
    m.phases.forEach((name, i) => { ph[i].classList.toggle("on", name === m.phase); ph[i].title = name; });
    $("reg-phase").textContent = m.phase;
    $("reg-clock").textContent = m.clock;
    $("reg-fclock").textContent = m.frame_clock;
    const box = $("listing");
    const old = box.querySelector(".cur");
    const cur = $(`rom-${m.pc_instr}`);
    if (old !== cur) {
      if (old) old.classList.remove("cur");
      if (cur) {
        cur.classList.add("cur");
        const top = cur.offsetTop - box.offsetTop;
        if (top < box.scrollTop || top > box.scrollTop + box.clientHeight - 20)
          box.scrollTop = top - box.clientHeight / 3;
      }
    }
    const body = $("scratch").tBodies[0];
    if (body.rows.length !== m.scratch.length) {
      body.textContent = "";
      for (const _ of m.scratch) body.insertRow().innerHTML = "<td></td><td></td><td></td><td></td>";
    }
    m.scratch.forEach((w, i) => {
      const row = body.rows[i];
      row.id = `word-${w.name}`;
      const cells = row.cells;
      cells[0].textContent = w.addr;
      cells[1].textContent = w.name;
      cells[2].textContent = hex(w.word, 4);
      cells[3].textContent = w.value === null ? "" : `${w.value.toPrecision(5)} ${w.unit}`;
      row.classList.toggle("changed", state.prevScratch[w.addr] !== undefined &&
                                      state.prevScratch[w.addr] !== w.word);
      row.classList.toggle("hit", !!w.hit);
      state.prevScratch[w.addr] = w.word;
    });
  } else {
    $("dda-cycle").textContent = m.cycle;
    $("dda-unit").textContent = m.unit;
    $("dda-clock").textContent = m.clock;
    for (const u of m.units) {
      const d = $(`unit-${u.slot}`);
      if (!d) continue;
      d.querySelector(".y").textContent = u.y;
      const inc = d.querySelector(".inc");
      inc.className = "inc " + (u.dz > 0 ? "p" : u.dz < 0 ? "n" : "z");
      inc.textContent = u.dz > 0 ? "+" : u.dz < 0 ? "\u2212" : "0";
      d.querySelector(".val").textContent = u.value === null ? "" : `${u.value.toPrecision(4)} ${u.unit}`;
      d.classList.toggle("cur", u.slot === m.unit);
      d.classList.toggle("hit", !!u.hit);
    }
  }
}

function drawStrip(s) {
  const c = $("strip"), g = c.getContext("2d");
  const W = c.width, H = c.height, top = H * 0.62;
  g.clearRect(0, 0, W, H);
  const n = s.t.length;
  if (n < 2) return;
  const t0 = s.t[0], t1 = Math.max(s.t[n - 1], t0 + 1e-3);
  const x = (t) => (t - t0) / (t1 - t0) * (W - 40) + 36;
  let lo = Infinity, hi = -Infinity;
  for (const arr of [s.alpha, s.alpha_true]) for (const v of arr) if (v !== null) {
    lo = Math.min(lo, v); hi = Math.max(hi, v); }
  if (!isFinite(lo)) { lo = 0; hi = 1; }
  const pad = Math.max(0.5, (hi - lo) * 0.1); lo -= pad; hi += pad;
  const y = (v) => top - 6 - (v - lo) / (hi - lo) * (top - 14);
  g.font = "10px sans-serif"; g.fillStyle = "#8a939c";
  g.fillText(`${hi.toFixed(1)}\u00b0`, 2, 12); g.fillText(`${lo.toFixed(1)}\u00b0`, 2, top - 6);
  const line = (arr, ys, color, width) => {
    g.strokeStyle = color; g.lineWidth = width; g.beginPath();
    let started = false;
    for (let i = 0; i < n; i++) {
      if (arr[i] === null) { started = false; continue; }
      const px = x(s.t[i]), py = ys(arr[i]);
      if (started) g.lineTo(px, py); else { g.moveTo(px, py); started = true; }
    }
    g.stroke();
  };
  line(s.alpha_true, y, "#ffffff", 1.5);
  line(s.alpha, y, "#ffb000", 1.5);
  // the error, x10, in the lower band with the target band
  const mid = top + (H - top) / 2, k = (H - top) / 2 / 10;    // 10 deg of scaled error
  const ye = (v) => mid - Math.max(-10, Math.min(10, v * 10)) * k;
  g.strokeStyle = "#2c3036"; g.lineWidth = 1; g.beginPath(); g.moveTo(36, top); g.lineTo(W, top); g.stroke();
  g.strokeStyle = "#4fd16b"; g.setLineDash([4, 3]); g.beginPath();
  for (let i = 0; i < n; i++) { const px = x(s.t[i]), b = s.band[i];
    if (i === 0) g.moveTo(px, ye(b)); else g.lineTo(px, ye(b)); }
  for (let i = 0; i < n; i++) { const px = x(s.t[i]), b = -s.band[i];
    if (i === 0) g.moveTo(px, ye(b)); else g.lineTo(px, ye(b)); }
  g.stroke(); g.setLineDash([]);
  line(s.error, ye, "#4aa3ff", 1.2);
  if (s.dev.some((v) => v !== null)) line(s.dev, ye, "#ff5a4e", 1.5);
  g.fillStyle = "#8a939c"; g.fillText("error \u00d710", 2, mid + 3);
  g.fillText(`${(t1 - t0).toFixed(1)} s`, W - 36, H - 3);
}

function showUpset(u) {
  const s = $("upset-status");
  s.className = "";
  if (!u) { s.textContent = "no upset"; s.dataset.state = "none"; return; }
  s.dataset.state = u.state;
  s.className = u.state === "recovered" ? "recovered" : (u.state === "not recovered" ? "" : "active");
  s.textContent = u.summary;
}

function render(snap) {
  const st = snap.status, f = snap.flight, w = snap.world;
  $("run-state").textContent = st.running ? "running" : "paused";
  $("run-state").className = "badge " + (st.running ? "ok" : "");
  if (f) {
    $("flight-label").textContent = `${f.label} on ${f.machine_title} (${f.engine})`;
    $("flight-t").textContent = fmt(f.t, 2);
    $("frame").textContent = `${f.frame} / ${f.frames}`;
  }
  $("rate").textContent = st.rate === null ? "-" : `\u00d7${st.rate.toFixed(2)}`;
  $("fps").textContent = fmt(st.samples_per_s, 1);
  $("behind").hidden = !st.behind;
  $("behind").textContent = st.behind_text || "falling behind real time";
  $("message").textContent = st.message || "";
  if (w) {
    $("alpha").textContent = fmt(w.alpha, 2);
    $("alpha-true").textContent = fmt(w.alpha_true, 2);
    $("alpha-err").textContent = fmt(w.error, 3);
    $("band").textContent = fmt(w.band, 1);
    $("band-lamp").className = "lamp " + (w.in_band ? "good" : "bad");
    $("az").textContent = fmt(w.az, 2);
    $("vt").textContent = fmt(w.vt_kt, 0);
    $("mach").textContent = fmt(w.mach, 2);
    $("theta").textContent = fmt(w.theta, 1);
    $("phi").textContent = fmt(w.phi, 1);
    const ang = dialAngle(w.alpha);
    const needle = $("aoa-needle");
    needle.setAttribute("transform", `rotate(${ang})`);
    needle.dataset.deg = w.alpha.toFixed(4);
    $("aoa-true").setAttribute("transform", `rotate(${dialAngle(w.alpha_true)})`);
    $("aoa-band").setAttribute("d", bandArc(w.alpha_true, Math.max(w.band, 0.3)));
    $("adi-horizon").setAttribute("transform",
      `rotate(${-w.phi}) translate(0 ${Math.max(-60, Math.min(60, w.theta * 2))})`);
  }
  if (snap.machine && snap.run_id === state.runId) showMachine(snap.machine);
  if (snap.strip) drawStrip(snap.strip);
  showUpset(snap.upset);
}

function connect() {
  const es = new EventSource("/api/events");
  es.onopen = () => { $("conn").textContent = "live"; $("conn").className = "badge ok"; };
  es.onerror = () => { $("conn").textContent = "reconnecting"; $("conn").className = "badge warn"; };
  es.onmessage = async (ev) => {
    const snap = JSON.parse(ev.data);
    const now = performance.now();
    state.updates.push(now);
    while (state.updates.length && state.updates[0] < now - 1000) state.updates.shift();
    $("ups").textContent = state.updates.length;
    if (snap.run_id && snap.run_id !== state.runId && !state.loading) {
      state.loading = true;
      try { await loadProgram(); } finally { state.loading = false; }
    }
    state.snap = snap;
    render(snap);
    document.body.dataset.seq = snap.seq;
  };
}

function wire() {
  $("run").onclick = () => post({ action: "run" });
  $("pause").onclick = () => post({ action: "pause" });
  $("speed").onchange = () => post({ action: "speed", speed: $("speed").value });
  $("upset").onclick = () => {
    const body = { action: "upset" };
    if ($("upset-word").value) body.word = $("upset-word").value;
    if ($("upset-bit").value) body.bit = Number($("upset-bit").value);
    post(body);
  };
  $("machine").onchange = machineOptions;
  $("choose").onsubmit = (ev) => {
    ev.preventDefault();
    post({ action: "fly", machine: $("machine").value, engine: $("engine").value,
           fc: Number($("fc").value), maneuver: $("maneuver").value,
           turbulence: $("turbulence").value });
  };
}

buildDial();
wire();
loadOptions().then(connect);
