// aquachat console page. Every text from the server (world, instruction, model replies,
// findings, feedback) is put in the page with textContent / createTextNode, never as HTML.
"use strict";

const $ = (id) => document.getElementById(id);
let state = { version: -1 };
let options = null;
const plotted = {};

function el(tag, props, ...children) {
  const node = document.createElement(tag);
  for (const [k, v] of Object.entries(props || {})) {
    if (k === "className") node.className = v;
    else if (k === "onclick") node.addEventListener("click", v);
    else node.setAttribute(k, v);
  }
  for (const child of children) {
    if (child === null || child === undefined) continue;
    node.appendChild(typeof child === "string" || typeof child === "number"
      ? document.createTextNode(String(child)) : child);
  }
  return node;
}

function clear(node) { while (node.firstChild) node.removeChild(node.firstChild); return node; }

function showError(message) {
  const box = $("error");
  box.textContent = message || "";
  box.hidden = !message;
}

async function api(method, path, body) {
  const init = { method, headers: {}, credentials: "same-origin" };
  if (body !== undefined) {
    init.headers["Content-Type"] = "application/json";
    init.body = JSON.stringify(body);
  }
  let response;
  try {
    response = await fetch(path, init);
  } catch (err) {
    throw new Error("the console cannot be reached: " + err.message);
  }
  let data = null;
  try { data = await response.json(); } catch (err) { data = null; }
  if (!response.ok) {
    throw new Error((data && data.error) || ("request failed with status " + response.status));
  }
  return data;
}

async function act(method, path, body) {
  try {
    const data = await api(method, path, body);
    showError("");
    if (data && data.scenario) render(data);
    await poll(true);
    return data;
  } catch (err) {
    showError(err.message);
    return null;
  }
}

function plot(id, traces, layout) {
  if (typeof Plotly === "undefined") return;
  const key = JSON.stringify(traces);
  if (plotted[id] === key) return;
  plotted[id] = key;
  Plotly.react($(id), traces, layout, { displaylogo: false, responsive: true });
}

function fmt(v, digits) {
  if (v === null || v === undefined) return "";
  if (typeof v === "number") return v.toFixed(digits === undefined ? 1 : digits);
  return String(v);
}

// ------------------------------------------------------------------------------ world
function renderWorld(world) {
  $("world-title").textContent = world.id + " v" + world.version + (world.title ? ": " + world.title : "");
  $("world-source").textContent = "(" + world.source + ")";
  $("world-description").textContent = world.description || "";
  const body = clear($("rov-table").tBodies[0]);
  for (const r of world.rovs) {
    body.appendChild(el("tr", {},
      el("td", { style: "color:" + r.color }, r.id),
      el("td", {}, r.position.map((v) => fmt(v)).join(", ")),
      el("td", {}, fmt(r.battery, 0) + " %"),
      el("td", {}, r.failed_thrusters.length ? r.failed_thrusters.join(", ") : "none"),
      el("td", {}, r.health.map((d) => fmt(d, 2)).join(" "))));
  }
  if ($("instruction").dataset.world !== world.id) {
    $("instruction").dataset.world = world.id;
    if (!$("instruction").value && world.instruction) $("instruction").value = world.instruction;
  }
  plot("world-plot", world.traces, world.layout);
}

// --------------------------------------------------------------------------- proposal
function renderValidation(report, rowsByKey) {
  const box = clear($("validation"));
  if (!report) { box.appendChild(el("div", { className: "err" }, "No readable plan to validate: the notes above say why.")); return; }
  for (const block of report.blocks) {
    box.appendChild(el("div", {}, block.header));
    for (const f of block.findings) {
      const cls = f.severity === "error" ? "err" : "warn";
      const where = [f.rov, f.action_index !== null ? "action " + f.action_index : null]
        .filter((x) => x !== null).join(" ");
      const line = el("div", { className: cls + " finding", "data-rov": f.rov || "",
        "data-action": f.action_index === null ? "" : String(f.action_index), title: f.detail },
        f.line, where ? el("span", { className: "where" }, "  \u2192 " + where) : null);
      line.addEventListener("click", () => focusRow(f.rov, f.action_index));
      box.appendChild(line);
      const row = rowsByKey[f.rov + ":" + f.action_index];
      if (row && f.severity === "error") row.classList.add("flagged");
    }
    if (block.verdict) box.appendChild(el("div", { className: block.valid ? "ok" : "err" }, block.verdict));
    if (block.final_battery) box.appendChild(el("div", { className: "ok" }, block.final_battery));
    box.appendChild(el("div", {}, "\u00a0"));
  }
}

function focusRow(rov, index) {
  for (const tr of document.querySelectorAll("#plan-table tr.focus")) tr.classList.remove("focus");
  const row = document.querySelector(`#plan-table tr[data-key="${CSS.escape(rov + ":" + index)}"]`);
  if (row) { row.classList.add("focus"); row.scrollIntoView({ block: "nearest" }); }
}

function renderProposal(p, review) {
  const shown = review || p;
  const verdict = $("verdict");
  if (!shown) {
    verdict.textContent = ""; verdict.className = "badge";
    $("proposal-summary").textContent = "No plan yet: type an instruction and press Plan.";
    clear($("proposal-notes")); clear($("validation")); clear($("plan-table").tBodies[0]);
    $("plan-json").textContent = "";
    plot("plan-plot", state.scenario.traces, state.scenario.layout);
    return;
  }
  verdict.textContent = shown.valid ? (shown.fallback ? "VALID (FALLBACK: exact planner)" : "VALID") : "NOT valid";
  verdict.className = "badge " + (shown.valid ? (shown.fallback ? "fallback" : "valid") : "invalid");
  const bits = ["approach " + shown.approach, "read by " + shown.read_by];
  if (shown.llm) bits.push("model " + shown.llm);
  if (review) bits.push("HAP round " + review.round + " of " + review.max_rounds);
  else {
    if (shown.llm) bits.push(shown.calls + " call(s)", shown.prompt_tokens + " + " + shown.completion_tokens + " tokens", shown.rounds + " round(s)");
    bits.push(fmt(shown.wall_time_s, 2) + " s");
  }
  if (shown.exact) {
    const ex = shown.exact;
    const state = ex.optimal ? ", proven optimal at the nominal standoff " + fmt(ex.optimal_at.standoff_m, 1) + " m" : ", gap " + fmt(ex.objective_gap, 3);
    bits.push("exact, " + ex.objective + ": " + fmt(ex.objective_value) + " " + ex.unit + state + (ex.objective === "distance" ? "" : "; travel " + fmt(ex.total_distance_m) + " m"));
  }
  $("proposal-summary").textContent = "\u201c" + shown.instruction + "\u201d \u2014 " + bits.join("; ");
  const notes = clear($("proposal-notes"));
  for (const n of shown.notes || []) notes.appendChild(el("li", {}, n));
  const body = clear($("plan-table").tBodies[0]);
  const rowsByKey = {};
  for (const r of shown.rows) {
    const tr = el("tr", { "data-key": r.rov + ":" + r.index },
      el("td", {}, r.rov), el("td", {}, r.index), el("td", {}, r.kind), el("td", {}, r.target),
      el("td", {}, r.where), el("td", {}, r.battery === null ? "" : fmt(r.battery) + " %" + (r.recharged ? " (recharge)" : "")));
    rowsByKey[r.rov + ":" + r.index] = tr;
    body.appendChild(tr);
  }
  renderValidation(shown.report, rowsByKey);
  $("plan-json").textContent = shown.plan_json ? JSON.stringify(shown.plan_json, null, 2) : "(no readable plan)";
  plot("plan-plot", shown.traces, shown.layout);
}

// ---------------------------------------------------------------------------- review
function renderReview(s) {
  const review = s.review;
  const canApprove = review ? review.valid : (s.proposal && s.proposal.valid && !s.approved);
  $("approve").disabled = !canApprove;
  $("send-feedback").disabled = !review;
  $("use-findings").disabled = !review;
  $("stop-hap").disabled = !review;
  $("review-round").textContent = review ? "HAP round " + review.round + " of " + review.max_rounds + ": your turn"
    : (s.approved ? "plan approved" : "");
  $("download-plan").hidden = !(s.proposal || s.approved);
  const list = clear($("history"));
  for (const h of s.history) {
    let text;
    if (h.kind === "proposal") {
      text = "#" + h.n + " " + h.approach + (h.hap_round ? " round " + h.hap_round : "") + ": \u201c" + h.instruction + "\u201d \u2192 " + (h.valid ? "VALID" : "NOT valid") + (h.fallback ? " (FALLBACK)" : "") + (h.decision ? " \u2014 " + h.decision : "");
    } else {
      text = "#" + h.n + " " + h.kind + ": " + h.text;
    }
    const item = el("li", {}, text);
    if (h.feedback) item.appendChild(el("span", { className: "fb" }, "feedback: " + h.feedback));
    list.appendChild(item);
  }
}

// ------------------------------------------------------------------------ simulation
function renderRun(s) {
  const job = s.sim_job;
  $("simulate").disabled = !s.approved || (job && (job.state === "running" || job.state === "saving"));
  const bar = $("sim-progress");
  bar.hidden = !job;
  bar.value = job ? job.progress : 0;
  $("sim-status").textContent = !job ? (s.approved ? "Ready: the approved plan can be flown." : "Approve a valid plan first.")
    : job.state === "running" ? "Simulating: " + fmt(job.sim_t) + " of ~" + fmt(job.total) + " s simulated (" + fmt(job.elapsed_s) + " s wall)"
    : job.state === "saving" ? "Writing the run folder and figures\u2026"
    : job.state === "failed" ? "Simulation failed: " + job.error
    : "Simulation finished in " + fmt(job.elapsed_s) + " s wall.";
  const run = s.run;
  const headline = $("run-headline");
  headline.textContent = run ? run.headline : "";
  headline.className = run ? (run.success ? "ok" : "err") : "";
  const metrics = clear($("metrics").tBodies[0]);
  const perRov = clear($("rov-metrics").tBodies[0]);
  const downloads = clear($("downloads"));
  const figures = clear($("figures"));
  if (!run) return;
  for (const [k, v] of Object.entries(run.metrics)) {
    metrics.appendChild(el("tr", {}, el("th", {}, k), el("td", {}, Array.isArray(v) ? v.join(", ") : fmt(v, 2))));
  }
  if (run.faults.length) metrics.appendChild(el("tr", {}, el("th", {}, "faults"), el("td", {}, run.faults.join(", "))));
  for (const r of run.rovs) {
    const e = r.rms_error || {};
    perRov.appendChild(el("tr", {}, el("td", {}, r.rov), el("td", {}, (r.cages_inspected || []).join(", ")),
      el("td", {}, r.docked_at || ""), el("td", {}, fmt(r.distance_m)), el("td", {}, fmt(r.time_s)),
      el("td", {}, fmt(r.energy_wh, 2)), el("td", {}, fmt(r.final_soc_pct)), el("td", {}, fmt(r.min_clearance_m, 2)),
      el("td", {}, [e.x, e.y, e.z].map((v) => fmt(v, 3)).join(" / ") + ", " + fmt(e.yaw, 3))));
  }
  plot("run-plot", run.traces, run.layout);
  downloads.appendChild(el("a", { className: "button", href: "/api/download/run.zip", download: "" }, "Download run record (zip)"));
  for (const name of run.figure_files) {
    downloads.appendChild(el("a", { className: "button", href: "/api/figures/" + encodeURIComponent(name) + "?download=true", download: name }, name));
  }
  for (const name of run.images) {
    figures.appendChild(el("figure", {}, el("img", { src: "/api/figures/" + encodeURIComponent(name), alt: name }),
      el("figcaption", {}, name)));
  }
  for (const n of run.notes) figures.appendChild(el("p", { className: "err" }, n));
}

// ---------------------------------------------------------------------------- render
function render(s) {
  state = s;
  renderWorld(s.scenario);
  renderProposal(s.proposal, s.review);
  renderReview(s);
  renderRun(s);
  const job = s.plan_job;
  const planning = job && (job.state === "running" || job.state === "review");
  $("plan-button").disabled = !!planning;
  $("stop-button").disabled = !planning;
  $("plan-status").textContent = !job ? ""
    : job.state === "running" ? "Planning\u2026 (" + fmt(job.elapsed_s) + " s)"
    : job.state === "review" ? "The HAP planner waits for your review (section 4)."
    : job.state === "failed" ? "Planning failed: " + job.error
    : "Planned in " + fmt(job.elapsed_s) + " s.";
  $("busy").textContent = planning ? "planning\u2026" : (s.sim_job && s.sim_job.state === "running" ? "simulating\u2026" : "");
  if (job && job.state === "failed" && job.error !== "stopped by the operator") showError("Planning failed: " + job.error);
  if (s.sim_job && s.sim_job.state === "failed") showError("Simulation failed: " + s.sim_job.error);
}

let polling = false;
async function poll(force) {
  if (polling && !force) return;
  polling = true;
  try {
    const data = await api("GET", "/api/session?since=" + (force ? -1 : state.version));
    if (!data.unchanged) render(data);
  } catch (err) {
    showError(err.message);
  } finally {
    polling = false;
  }
}

function selectedModel() {
  const v = $("model").value;
  return v === "__other__" ? $("model-other").value.trim() : (v || null);
}

function setupControls() {
  const sel = $("scenario-select");
  for (const sc of options.scenarios) sel.appendChild(el("option", { value: sc.id }, sc.id + " \u2014 " + sc.title));
  const approach = $("approach");
  for (const a of options.approaches) approach.appendChild(el("option", { value: a }, a));
  const model = $("model");
  model.appendChild(el("option", { value: "" }, "(none: exact)"));
  for (const m of options.models) model.appendChild(el("option", { value: m.spec }, m.label));
  model.appendChild(el("option", { value: "__other__" }, "other: openai:MODEL\u2026"));
  if (options.default_llm) model.value = options.default_llm;
  model.addEventListener("change", () => { $("model-other").hidden = model.value !== "__other__"; });
  $("version").textContent = "v" + options.version;

  $("scenario-load").addEventListener("click", () => act("POST", "/api/scenario", { id: sel.value }));
  $("scenario-file").addEventListener("change", (ev) => {
    const file = ev.target.files[0];
    if (!file) return;
    if (file.size > options.max_upload_chars * 4) {
      showError("the file " + file.name + " is too large (" + file.size + " bytes; scenario files up to " + options.max_upload_chars + " characters)");
      ev.target.value = "";
      return;
    }
    const reader = new FileReader();
    reader.onload = () => { act("POST", "/api/scenario/upload", { filename: file.name, text: String(reader.result) }); ev.target.value = ""; };
    reader.onerror = () => showError("the file " + file.name + " could not be read");
    reader.readAsText(file);
  });
  $("plan-button").addEventListener("click", () => {
    const body = { instruction: $("instruction").value, approach: approach.value,
      rounds: Number($("rounds").value) || 3, fallback_exact: $("fallback").checked };
    if (approach.value !== "exact") body.llm = selectedModel();
    act("POST", "/api/plan", body);
  });
  $("stop-button").addEventListener("click", () => act("POST", "/api/stop", {}));
  $("use-findings").addEventListener("click", () => {
    if (state.review) $("feedback").value = state.review.findings_feedback;
  });
  $("send-feedback").addEventListener("click", async () => {
    const data = await act("POST", "/api/decision", { action: "revise", feedback: $("feedback").value });
    if (data) $("feedback").value = "";
  });
  $("approve").addEventListener("click", () => act("POST", "/api/decision", { action: "approve" }));
  $("stop-hap").addEventListener("click", () => act("POST", "/api/decision", { action: "stop" }));
  $("simulate").addEventListener("click", () => {
    const faults = $("faults").value.split(/[\s,]+/).filter((f) => f.length > 0);
    act("POST", "/api/simulate", { faults, seed: Number($("seed").value) || 0, quick: $("quick").checked });
  });
}

async function start() {
  try {
    options = await api("GET", "/api/options");
  } catch (err) {
    showError(err.message);
    return;
  }
  setupControls();
  await poll(true);
  if (state.scenario) $("scenario-select").value = state.scenario.id;
  setInterval(() => poll(false), 500);
}

document.addEventListener("DOMContentLoaded", start);
