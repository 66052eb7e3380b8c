// LERACS page: talks to /api/ over fetch and follows one session over a WebSocket.
// The server words the chat for people; this file shows it, says what happens next in the
// status line, and answers every button in the chat.
"use strict";

const params = new URLSearchParams(location.search);
if (params.get("token")) sessionStorage.setItem("leracs-token", params.get("token"));
const TOKEN = sessionStorage.getItem("leracs-token") || "";
const $ = (id) => document.getElementById(id);

const ui = {
  log: $("log"), status: $("status-line"), sid: $("session-id"), text: $("text"),
  steps: $("steps"), progress: $("progress"), planSummary: $("plan-summary"),
  outcome: $("outcome"), outcomeSummary: $("outcome-summary"), comparison: document.querySelector("#comparison tbody"),
  live: $("view-live"), annotated: $("view-annotated"), overlay: $("view-overlay"),
  camera: $("camera"), liveCamera: $("live-camera"), figAnnotated: $("fig-annotated"), figOverlay: $("fig-overlay"),
  overlayHint: $("overlay-hint"), envPanel: $("environment-panel"), envTable: document.querySelector("#env-table tbody"),
  envJson: document.querySelector("#env-json pre"), figRecording: $("fig-recording"), recording: $("recording"),
  recordingLink: $("recording-link"), sessions: $("sessions"), zoom: $("zoom"), zoomImg: $("zoom-img"),
};

let session = null;      // id of the session shown
let state = "";          // its state
let allowed = [];        // actions it accepts now
let seen = new Set();    // turn seq numbers already shown
let socket = null;
let run = -1;            // the run whose steps the plan panel shows
let busy = "";           // what the page is waiting for ("Planning…"), "" when idle
let running = null;      // the latest step event of the run being executed
let hasEnvironment = false;
let stateMessages = 0;   // state messages heard over the WebSocket, and the last one's state
let heardState = "";

function headers(json) {
  const h = {};
  if (json) h["Content-Type"] = "application/json";
  if (TOKEN) h["Authorization"] = "Bearer " + TOKEN;
  return h;
}

function withToken(url) {
  if (!TOKEN) return url;
  return url + (url.includes("?") ? "&" : "?") + "token=" + encodeURIComponent(TOKEN);
}

class ApiError extends Error {
  constructor(status, message) { super(message); this.status = status; }
}

async function api(method, path, body) {
  const response = await fetch(path, {
    method, headers: headers(body !== undefined), body: body === undefined ? undefined : JSON.stringify(body),
  });
  let data = null;
  try { data = await response.json(); } catch (e) { data = null; }
  if (!response.ok) throw new ApiError(response.status, (data && (data.error || data.detail)) || response.statusText);
  return data;
}

function fileUrl(path) {
  return withToken(`/api/sessions/${session}/files/${path}?t=${Date.now()}`);
}

// ---- the status line: always says what happens next -------------------------------------
function statusText() {
  if (busy) return busy;
  if (state === "executing") {
    if (!running) return "Executing the plan…";
    const n = running.index + 1;
    return running.status === "running" ? `Executing step ${n} of ${running.total}…` : `Executing: step ${n} of ${running.total} ${running.status}`;
  }
  const can = (a) => allowed.includes(a);
  switch (session ? state : "") {
    case "": return "Press Start system to begin (or choose a session and press Resume).";
    case "new": return "Press Snapshot to look at the table.";
    case "environment_review":
      return "Check the environment: press Approve, correct it, or type your instruction and press Send.";
    case "awaiting_instruction": return "Type what the robot should do and press Send.";
    case "plan_review":
      return can("approve") ? "Waiting for your approval: press Approve, or type feedback on the plan."
        : "This plan cannot be executed: type feedback or a new instruction and press Send.";
    case "plan_approved": return "Plan approved: press Execute to run it.";
    case "closed": return "This session is closed: press Start system for a new one.";
    default: return `Session ${state.replace(/_/g, " ")}.`;
  }
}

function refreshControls() {
  const can = (a) => allowed.includes(a);
  const idle = !busy;
  $("btn-approve").disabled = !idle || !can("approve");
  $("btn-execute").disabled = !idle || !can("execute");
  $("btn-snapshot").disabled = !idle || !session || !can("snapshot");
  $("btn-send").disabled = !idle || !session || !(can("feedback") || can("instruction") || can("approve"));
  $("btn-detect").disabled = !idle || !session || !hasEnvironment || state === "executing";
  $("btn-start").disabled = !idle;
  $("btn-reinit").disabled = !idle || state === "executing";
  $("btn-resume").disabled = !idle || !ui.sessions.value;
  for (const select of ui.envTable.querySelectorAll("select.correct")) select.disabled = !idle || !can("feedback");
  document.body.dataset.state = state;
  document.body.classList.toggle("busy", Boolean(busy) || state === "executing");
  ui.status.textContent = statusText();
}

function setState(newState, newAllowed) {
  state = newState || state;
  allowed = newAllowed || allowed;
  if (state !== "executing") running = null;
  refreshControls();
}

// Runs *fn* with the status line saying *what*; an error becomes a line in the chat.
async function doing(what, fn) {
  busy = what;
  refreshControls();
  try { return await fn(); }
  catch (e) { say(String(e.message || e), "error"); return undefined; }
  finally { busy = ""; refreshControls(); }
}

// ---- chat ---------------------------------------------------------------------------
// The chat follows its newest line unless the reader scrolled up, also when the log
// shrinks (a longer status line, a narrower window).
let followLog = true;
let scrolledTo = 0;      // where scrollChat() put the log (its own scroll events are not the reader's)
function scrollChat() {
  if (!followLog) return;
  ui.log.scrollTop = ui.log.scrollHeight;
  scrolledTo = ui.log.scrollTop;
}
ui.log.addEventListener("scroll", () => {
  if (Math.abs(ui.log.scrollTop - scrolledTo) < 2) return;
  followLog = ui.log.scrollTop + ui.log.clientHeight >= ui.log.scrollHeight - 24;
  if (followLog) scrolledTo = ui.log.scrollTop;
});
new ResizeObserver(scrollChat).observe(ui.log);

// A line of the page itself (a button's answer, an error): shown, not stored.
function say(text, kind = "", extra = null) {
  const div = document.createElement("div");
  div.className = `turn local ${kind}`;
  const span = document.createElement("span");
  span.className = "text";
  span.textContent = text;
  div.appendChild(span);
  if (extra) div.appendChild(extra);
  ui.log.appendChild(div);
  scrollChat();
  return div;
}

function detailsOf(text, label = "details") {
  const details = document.createElement("details");
  const summary = document.createElement("summary");
  summary.textContent = label;
  const pre = document.createElement("pre");
  pre.textContent = text;
  details.append(summary, pre);
  return details;
}

let replaying = false;   // load(): turns are drawn, their side effects are done once afterwards

function addTurn(turn) {
  if (seen.has(turn.seq)) return;
  seen.add(turn.seq);
  const div = document.createElement("div");
  div.className = `turn ${turn.role} ${turn.kind}`;
  div.dataset.seq = turn.seq;
  const who = document.createElement("span");
  who.className = "who";
  who.textContent = turn.role === "user" ? "You:" : turn.role === "robot" ? "Robot:" : "";
  div.appendChild(who);
  const data = turn.data || {};
  const label = document.createElement("span");
  label.className = "text";
  div.appendChild(label);
  if (turn.kind === "environment" && data.environment) {
    label.textContent = data.source === "corrected" ? "Corrected environment:" : "What I see on the table:";
    const list = document.createElement("ul");
    list.className = "env-lines";
    const env = data.environment;
    for (const name of env.objects || []) {
      const li = document.createElement("li");
      li.textContent = `${entityWords(name)}: ${stateWords((env.object_states || {})[name] || "")}`;
      list.appendChild(li);
    }
    div.append(list, detailsOf(turn.text, "JSON"));
  } else if (turn.kind === "plan") {
    const steps = ((data.plan || {}).task_cohesion || {}).step_instructions || [];
    label.textContent = steps.length ? `Plan with ${steps.length} steps (shown under Plan).` : "No steps in this plan.";
    div.appendChild(detailsOf(turn.text, "steps"));
  } else if (turn.kind === "approval") {
    label.textContent = data.on === "plan" ? "(approved the plan)" : "(approved the environment)";
  } else {
    label.textContent = turn.text;
    if (data.details) div.appendChild(detailsOf(data.details));
  }
  ui.log.appendChild(div);
  scrollChat();
  if (turn.kind === "plan") showPlan(data.plan, data.summary_words);
  if (turn.kind === "outcome") showOutcome(data, turn.text);
  if (turn.kind === "text" && data.run !== undefined) startRun(data.run);
  if (replaying) return;
  if (turn.kind === "plan") listSessions().catch(() => {});  // the first planned instruction names the session
  if (turn.kind === "image") showImages(data.images || {});
  if (turn.kind === "environment") showEnvironment().catch((e) => say(String(e.message || e), "error"));
}

// ---- plan, progress, outcome ---------------------------------------------------------
function showPlan(plan, summary) {
  ui.steps.replaceChildren();
  ui.outcome.hidden = true;
  run = -1;
  ui.planSummary.textContent = "";
  ui.progress.value = 0;
  if (!plan) return;
  const cohesion = plan.task_cohesion;
  const words = summary ?? plan.instruction_summary;
  ui.planSummary.textContent = words ? "— " + words : "";
  cohesion.task_sequence.forEach((call, i) => {
    const li = document.createElement("li");
    li.id = `step-${i}`;
    li.className = "pending";
    const code = document.createElement("code");
    code.textContent = call;
    const words = document.createElement("span");
    words.className = "words";
    words.textContent = cohesion.step_instructions[i] || "";
    li.append(code, words);
    ui.steps.appendChild(li);
  });
  ui.progress.max = Math.max(1, cohesion.task_sequence.length);
}

function startRun(number) {
  run = number;
  ui.outcome.hidden = true;
  for (const li of ui.steps.children) { li.className = "pending"; li.querySelector(".why")?.remove(); }
  ui.progress.value = 0;
}

function showStep(step) {
  if (step.run !== run) startRun(step.run);
  running = step;
  const li = $(`step-${step.index}`);
  if (li) {
    li.className = step.status;
    li.querySelector(".why")?.remove();
    if (step.message && step.status !== "done" && step.status !== "running") {
      const why = document.createElement("span");
      why.className = "why";
      why.textContent = step.message;
      li.appendChild(why);
    }
    if (!replaying && step.status === "running") li.scrollIntoView({ block: "nearest" });
  }
  ui.progress.value = ui.steps.querySelectorAll("li.done").length;
  refreshControls();
}

function showOutcome(outcome, text) {
  ui.outcome.hidden = false;
  ui.outcome.className = outcome.goal_reached ? "reached" : "missed";
  ui.outcomeSummary.textContent = text;
  if (outcome.recording) {
    const url = fileUrl(outcome.recording);
    if (ui.recording.dataset.path !== outcome.recording) {
      ui.recording.dataset.path = outcome.recording;
      ui.recording.src = url;
      ui.recordingLink.href = url;
    }
    ui.figRecording.hidden = false;
  } else {
    ui.figRecording.hidden = true;
  }
  ui.comparison.replaceChildren();
  const predicted = (outcome.predicted || {}).object_states || {};
  const observed = (outcome.observed || {}).object_states || {};
  for (const name of [...new Set([...Object.keys(predicted), ...Object.keys(observed)])]) {
    const tr = document.createElement("tr");
    const same = sameState(predicted[name], observed[name]);
    tr.className = same ? "same" : "differs";
    const words = (s) => (s ? stateWords(s) : "—");
    for (const value of [entityWords(name), words(predicted[name]), words(observed[name]), same ? "✓" : "✗"]) {
      const td = document.createElement("td");
      td.textContent = value;
      tr.appendChild(td);
    }
    ui.comparison.appendChild(tr);
  }
}

function sameState(a, b) {
  if (a === b) return true;
  if (!a || !b) return false;
  const norm = (s) => s.replace(/^on_something\((<[a-z_]*case[^>]*>)\)$/, "inside_something($1)");
  return norm(a) === norm(b);
}

function showImages(images) {
  if (images.annotated) ui.annotated.src = fileUrl(images.annotated);
  else if (images.rgb && !ui.annotated.getAttribute("src")) ui.annotated.src = fileUrl(images.rgb);
  if (images.overlay) ui.overlay.src = fileUrl(images.overlay);
}

// An image's figure is shown once its image has loaded, and hidden again if it fails.
for (const [img, fig] of [[ui.annotated, ui.figAnnotated], [ui.overlay, ui.figOverlay]]) {
  img.addEventListener("load", () => { fig.hidden = false; if (img === ui.overlay) ui.overlayHint.hidden = true; });
  img.addEventListener("error", () => { fig.hidden = true; });
}

// Images open large on click; the dialog closes on a click anywhere or on Close.
for (const img of document.querySelectorAll("img.zoomable")) {
  img.addEventListener("click", () => {
    if (!img.getAttribute("src")) return;
    ui.zoomImg.src = img.src;
    ui.zoomImg.alt = img.alt;
    ui.zoom.showModal();
  });
}
ui.zoom.addEventListener("click", () => ui.zoom.close());
ui.zoom.addEventListener("close", () => ui.zoomImg.removeAttribute("src"));

// ---- live view: an MJPEG stream (frames from the recorder while the arm executes) --------
let liveRetry = null;
function refreshLive() {
  const camera = ui.liveCamera.value;
  if (!camera) return;
  clearTimeout(liveRetry);
  ui.live.src = withToken(`/api/camera/stream.mjpg?camera=${encodeURIComponent(camera)}&fps=15&t=${Date.now()}`);
}
ui.live.addEventListener("error", () => { clearTimeout(liveRetry); liveRetry = setTimeout(refreshLive, 2000); });
ui.liveCamera.addEventListener("change", refreshLive);

// ---- the environment as a table -----------------------------------------------------------
const SWATCH = { red: "#d62828", blue: "#1f5fd6", yellow: "#f2c200", green: "#2a9d3a", orange: "#f28c28",
  purple: "#7b3fb5", white: "#ffffff", black: "#111111", grey: "#8a8a8a" };

function entityWords(name) {
  const m = /^<([a-z0-9_]+)(?:\(marker_id:"([^"]*)"\))?>$/.exec(name);
  if (!m) return name;
  return m[1].replace(/_/g, " ") + (m[2] !== undefined ? ` (marker ${m[2]})` : "");
}

function stateWords(s) {
  const m = /^([a-z_]+)\((.*)\)$/.exec(s || "");
  if (!m) return s || "unknown";
  if (m[1] === "inside_hand") return "in the hand";
  const where = { on_something: "on", inside_something: "in" }[m[1]];
  return where ? `${where} ${entityWords(m[2])}` : m[1];
}

async function showEnvironment() {
  if (!session) return;
  const shown = session;
  const env = await api("GET", `/api/sessions/${shown}/environment`);
  if (shown !== session) return;
  hasEnvironment = Boolean(env.environment);
  ui.envTable.replaceChildren();
  ui.envPanel.hidden = !env.environment;
  ui.envJson.textContent = env.environment ? JSON.stringify(env.environment, null, 2) : "";
  for (const row of env.table) ui.envTable.appendChild(environmentRow(row));
  refreshControls();
}

function environmentRow(row) {
  const tr = document.createElement("tr");
  tr.dataset.object = row.object;
  const cell = (text) => { const td = document.createElement("td"); td.textContent = text; return td; };
  const name = cell(row.name.replace(/_/g, " "));
  name.title = row.object;
  const colour = cell(row.colour ? " " + row.colour : "—");
  if (row.colour) {
    const swatch = document.createElement("span");
    swatch.className = "swatch";
    swatch.style.background = SWATCH[row.colour] || row.colour;
    colour.prepend(swatch);
  }
  const marker = cell(row.marker_id ?? "—");
  if (row.position_m) {
    const where = document.createElement("span");
    where.className = "where";
    where.textContent = row.position_m.slice(0, 2).map((v) => v.toFixed(2)).join(", ") + " m";
    where.title = "x, y of the marker in the robot's frame";
    marker.appendChild(where);
  }
  const fix = document.createElement("td");
  if (row.corrections.length) {
    const select = document.createElement("select");
    select.className = "correct";
    select.setAttribute("aria-label", `correct ${row.name}`);
    select.appendChild(new Option("…", ""));
    for (const c of row.corrections) select.appendChild(new Option(c.label, c.feedback));
    select.title = "sends the correction as feedback, as if typed in the chat";
    select.onchange = () => {
      const text = select.value;
      if (text) doing("Correcting the environment…", async () => apply(await post("feedback", { text })));
    };
    fix.appendChild(select);
  }
  const stateCell = cell(row.state_words);
  tr.append(name, colour, cell(row.kind.replace(/_/g, " ")), marker, stateCell, fix);
  return tr;
}

// ---- sessions --------------------------------------------------------------------------
// Shows session *id*: its turns in order; the plan panel shows the latest plan, and the
// steps and outcome only of a run that came after it (never a mix of two runs).
async function load(id) {
  const detail = await api("GET", `/api/sessions/${id}`);
  if (socket) socket.close();
  session = id;
  seen = new Set();
  run = -1;
  running = null;
  hasEnvironment = Boolean(detail.environment);
  ui.log.replaceChildren();
  followLog = true;
  showPlan(null);
  for (const img of [ui.annotated, ui.overlay]) img.removeAttribute("src");
  ui.figAnnotated.hidden = ui.figOverlay.hidden = ui.envPanel.hidden = ui.figRecording.hidden = true;
  ui.overlayHint.hidden = false;
  delete ui.recording.dataset.path;
  ui.sid.textContent = id;
  replaying = true;
  try { for (const turn of detail.turns) addTurn(turn); } finally { replaying = false; }
  const latestRun = detail.steps.length ? detail.steps[0].run : -1;
  if (latestRun >= 0 && latestRun === run) for (const step of detail.steps) showStep(step);
  if (detail.images) showImages(detail.images);
  setState(detail.summary.state, detail.allowed);
  if (detail.environment) await showEnvironment();
  connect(id);
  await listSessions();
  return detail;
}

function connect(id) {
  const scheme = location.protocol === "https:" ? "wss" : "ws";
  socket = new WebSocket(withToken(`${scheme}://${location.host}/api/sessions/${id}/ws`));
  const mine = socket;
  socket.onmessage = (event) => {
    const message = JSON.parse(event.data);
    if (message.session_id !== session) return;
    if (message.type === "turn") addTurn(message.turn);
    else if (message.type === "step") showStep(message.step);
    else if (message.type === "state" || message.type === "hello") {
      stateMessages += 1;
      heardState = message.state;
      setState(message.state, message.allowed);
    } else if (message.type === "frame") showImages(message.images || {});
  };
  socket.onclose = () => {
    if (mine === socket && session === id) setTimeout(() => { if (session === id) connect(id); }, 1500);
  };
}

// An action's answer: its turns, and its state, unless that says "executing" of a run the
// WebSocket has already told the end of while the request was under way.
function apply(result) {
  for (const turn of result.turns) addTurn(turn);
  if (result.stale) refreshControls();
  else setState(result.state, result.allowed);
}

async function post(action, body) {
  const before = stateMessages;
  const result = await api("POST", `/api/sessions/${session}/${action}`, body);
  const ended = stateMessages !== before && heardState !== "executing";
  return { ...result, stale: result.state === "executing" && ended };
}

async function listSessions() {
  const list = await api("GET", "/api/sessions");
  ui.sessions.replaceChildren();
  for (const s of list) {
    const option = new Option(`${s.title} (${s.state.replace(/_/g, " ")})`, s.id, false, s.id === session);
    option.title = s.title;
    ui.sessions.appendChild(option);
  }
  if (!list.length) ui.sessions.appendChild(new Option("(none)", ""));
  refreshControls();
}

async function loadOptions() {
  const options = await api("GET", "/api/options");
  ui.camera.replaceChildren();
  const live = ui.liveCamera.value || options.live_camera;
  ui.liveCamera.replaceChildren();
  for (const name of options.cameras) {
    ui.camera.appendChild(new Option(name, name, false, name === options.camera));
    ui.liveCamera.appendChild(new Option(name, name, false, name === live));
  }
}

// ---- buttons: each one answers in the chat -------------------------------------------------
const click = (id, what, fn) => { $(id).onclick = (event) => { event.preventDefault(); doing(what, fn); }; };

click("btn-start", "Starting the system and looking at the table…", async () => {
  const result = await api("POST", "/api/sessions", { snapshot: true });
  await load(result.session_id);
});
click("btn-refresh", "Reloading…", async () => {
  await loadOptions();
  if (!session) { await listSessions(); say("Reloaded the list of sessions; press Start system to begin."); return; }
  const detail = await load(session);
  say(`Reloaded this session from the server: ${detail.turns.length} messages.`);
});
async function reinitialise(release) {
  try {
    const result = await api("POST", "/api/robot/reinitialise", { session_id: session, release });
    if (!session) say(result.message);  // with a session, its chat has the line already
  } catch (e) {
    if (!(e instanceof ApiError) || e.status !== 409 || !/hand is holding/.test(e.message)) throw e;
    const button = document.createElement("button");
    button.className = "inline";
    button.textContent = "Drop it and re-initialise";
    button.onclick = () => { button.disabled = true; doing("Re-initialising the robot…", () => reinitialise(true)); };
    say(e.message[0].toUpperCase() + e.message.slice(1) + ".", "error", button);
  }
}
click("btn-reinit", "Re-initialising the robot…", () => reinitialise(false));
click("btn-detect", "Running detection…", async () => apply(await post("detection")));
click("btn-camera", "Changing the camera…", async () => {
  const result = await api("POST", "/api/camera", { camera: ui.camera.value });
  say(`Snapshots now come from the ${result.camera} camera; press Snapshot to look through it.`);
});
click("btn-resume", "Loading the session…", async () => {
  if (!ui.sessions.value) return;
  const detail = await load(ui.sessions.value);
  say(`Resumed “${detail.summary.title}”.`);
});
click("btn-snapshot", "Looking at the table…", async () => apply(await post("snapshot")));
click("btn-approve", "Approving…", async () => apply(await post("approve")));
click("btn-execute", "Starting the execution…", async () => apply(await post("execute")));
$("say").onsubmit = (event) => {
  event.preventDefault();
  if (!session) { say("Press Start system first.", "error"); return; }
  const text = ui.text.value.trim();
  const what = !text ? "Approving…" : state === "plan_review" && allowed.includes("feedback") ? "Planning again…"
    : state === "environment_review" ? "Reading your message…" : "Planning…";
  ui.text.value = "";
  doing(what, async () => {
    try { apply(await post("say", { text })); } catch (e) { if (!ui.text.value) ui.text.value = text; throw e; }
  });
};
ui.text.addEventListener("keydown", (event) => {
  if (event.key === "Enter" && !event.shiftKey) { event.preventDefault(); $("say").requestSubmit(); }
});
ui.sessions.addEventListener("change", refreshControls);

setState("", []);
doing("Connecting to the server…", async () => { await loadOptions(); await listSessions(); refreshLive(); });
