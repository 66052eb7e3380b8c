// LERACS page: talks to /api/ over fetch and follows one session over a WebSocket.
"use strict";

const params = new URLSearchParams(location.search);
if (params.get("token")) sessionStorage.setItem("leracs-token", params.get("token"));
const TOKEN = sessionStorage.getItem("leracs-token") || "";

const ui = {
  log: document.getElementById("log"),
  state: document.getElementById("state"),
  sid: document.getElementById("session-id"),
  error: document.getElementById("error"),
  text: document.getElementById("text"),
  steps: document.getElementById("steps"),
  progress: document.getElementById("progress"),
  planSummary: document.getElementById("plan-summary"),
  outcome: document.getElementById("outcome"),
  outcomeSummary: document.getElementById("outcome-summary"),
  comparison: document.querySelector("#comparison tbody"),
  live: document.getElementById("view-live"),
  annotated: document.getElementById("view-annotated"),
  overlay: document.getElementById("view-overlay"),
  camera: document.getElementById("camera"),
  liveCamera: document.getElementById("live-camera"),
  figAnnotated: document.getElementById("fig-annotated"),
  figOverlay: document.getElementById("fig-overlay"),
  overlayHint: document.getElementById("overlay-hint"),
  envPanel: document.getElementById("environment-panel"),
  envTable: document.querySelector("#env-table tbody"),
  envJson: document.querySelector("#env-json pre"),
  envSource: document.getElementById("env-source"),
  figRecording: document.getElementById("fig-recording"),
  recording: document.getElementById("recording"),
  recordingLink: document.getElementById("recording-link"),
  sessions: document.getElementById("sessions"),
};

let session = null;      // id of the session shown
let state = "";          // its state
let allowed = [];        // actions it accepts now
let seen = new Set();    // turn seq numbers already shown
let socket = null;
let run = -1;            // the run whose steps the plan panel shows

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

async function api(method, path, body) {
  ui.error.textContent = "";
  const response = await fetch(path, {
    method,
    headers: headers(body !== undefined),
    body: body === undefined ? undefined : JSON.stringify(body),
  });
  let data = null;
  try { data = await response.json(); } catch (e) { data = null; }
  if (!response.ok) {
    const message = (data && (data.error || data.detail)) || response.statusText;
    ui.error.textContent = message;
    throw new Error(message);
  }
  return data;
}

function fileUrl(path) {
  return withToken(`/api/sessions/${session}/files/${path}?t=${Date.now()}`);
}

// ---- chat ---------------------------------------------------------------------------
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
  if (turn.kind === "environment" && turn.data && turn.data.environment) {
    const label = document.createElement("span");
    label.className = "text";
    label.textContent = "Environment:";
    const list = document.createElement("ul");
    list.className = "env-lines";
    const env = turn.data.environment;
    for (const name of env.objects || []) {
      const li = document.createElement("li");
      li.textContent = `${entityWords(name)}: ${stateWords((env.object_states || {})[name] || "")}`;
      list.appendChild(li);
    }
    const details = document.createElement("details");
    const summary = document.createElement("summary");
    summary.textContent = "JSON";
    const pre = document.createElement("pre");
    pre.textContent = turn.text;
    details.append(summary, pre);
    div.append(label, list, details);
  } else if (turn.kind === "environment" || turn.kind === "plan") {
    const label = document.createElement("span");
    label.className = "text";
    label.textContent = turn.kind === "plan" ? "Plan:" : "Environment:";
    div.appendChild(label);
    const pre = document.createElement("pre");
    pre.textContent = turn.text;
    div.appendChild(pre);
  } else {
    const text = document.createElement("span");
    text.className = "text";
    text.textContent = turn.kind === "approval" ? "(approved)" : turn.text;
    div.appendChild(text);
  }
  ui.log.appendChild(div);
  ui.log.scrollTop = ui.log.scrollHeight;
  if (turn.kind === "plan") showPlan(turn.data.plan, turn.data.check);
  if (turn.kind === "image") showImages(turn.data.images || {});
  if (turn.kind === "environment") showEnvironment().catch((e) => { ui.error.textContent = String(e.message || e); });
  if (turn.kind === "outcome") showOutcome(turn.data);
  if (turn.kind === "text" && turn.data && turn.data.run !== undefined) startRun(turn.data.run);
}

function setState(newState, newAllowed) {
  state = newState || state;
  allowed = newAllowed || allowed;
  ui.state.textContent = state.replace(/_/g, " ");
  const can = (a) => allowed.includes(a);
  document.getElementById("btn-approve").disabled = !can("approve");
  document.getElementById("btn-execute").disabled = !can("execute");
  document.getElementById("btn-snapshot").disabled = !session || !can("snapshot");
  document.getElementById("btn-send").disabled = !session || !(can("feedback") || can("instruction") || can("approve"));
  document.getElementById("btn-detect").disabled = !session;
  for (const select of ui.envTable.querySelectorAll("select.correct")) select.disabled = !can("feedback");
  document.body.dataset.state = state;
}

// ---- plan, progress, outcome ---------------------------------------------------------
function showPlan(plan, check) {
  ui.steps.replaceChildren();
  ui.outcome.hidden = true;
  if (!plan) return;
  const cohesion = plan.task_cohesion;
  ui.planSummary.textContent = plan.instruction_summary ? "— " + plan.instruction_summary : "";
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
  ui.progress.value = 0;
  if (check && !check.ok) ui.error.textContent = "The plan fails the check: " + check.issues.join("; ");
}

function startRun(number) {
  run = number;
  ui.outcome.hidden = true;
  for (const li of ui.steps.children) li.className = "pending";
  ui.progress.value = 0;
}

function showStep(step) {
  if (step.run !== run) startRun(step.run);
  const li = document.getElementById(`step-${step.index}`);
  if (li) {
    li.className = step.status;
    li.title = step.message || "";
  }
  const done = ui.steps.querySelectorAll("li.done").length;
  ui.progress.value = done;
}

function showOutcome(outcome) {
  ui.outcome.hidden = false;
  ui.outcome.className = outcome.goal_reached ? "reached" : "missed";
  ui.outcomeSummary.textContent = outcome.goal_reached
    ? `Goal reached: ${outcome.completed}/${outcome.total} steps, the observed environment matches the prediction.`
    : (outcome.failure ? `Stopped: ${outcome.failure}` : `Differences: ${outcome.differences.join("; ")}`);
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
  const names = [...new Set([...Object.keys(predicted), ...Object.keys(observed)])];
  for (const name of names) {
    const tr = document.createElement("tr");
    const same = sameState(predicted[name], observed[name]);
    tr.className = same ? "same" : "differs";
    const words = (state) => (state ? stateWords(state) : "—");
    const cells = [entityWords(name), words(predicted[name]), words(observed[name]), same ? "✓" : "✗"];
    const titles = [name, predicted[name] || "", observed[name] || "", ""];
    for (const [i, value] of cells.entries()) {
      const td = document.createElement("td");
      td.textContent = value;
      td.title = titles[i];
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
  img.addEventListener("load", () => {
    fig.hidden = false;
    if (img === ui.overlay) ui.overlayHint.hidden = true;
  });
  img.addEventListener("error", () => { fig.hidden = true; });
}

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

function stateWords(state) {
  const m = /^([a-z_]+)\((.*)\)$/.exec(state || "");
  if (!m) return state || "unknown";
  const where = { on_something: "on", inside_something: "in", inside_hand: "in the hand" }[m[1]];
  if (m[1] === "inside_hand") return where;
  return where ? `${where} ${entityWords(m[2])}` : m[1];
}

async function showEnvironment() {
  if (!session) return;
  const shown = session;
  const env = await api("GET", `/api/sessions/${shown}/environment`);
  if (shown !== session) return;
  ui.envTable.replaceChildren();
  ui.envPanel.hidden = !env.environment;
  ui.envJson.textContent = env.environment ? JSON.stringify(env.environment, null, 2) : "";
  for (const row of env.table) {
    const tr = document.createElement("tr");
    tr.dataset.object = row.object;
    const name = document.createElement("td");
    name.textContent = row.name.replace(/_/g, " ");
    name.title = row.object + (row.position_m ? ` at ${row.position_m.map((v) => v.toFixed(3)).join(", ")} m` : "");
    const colour = document.createElement("td");
    if (row.colour) {
      const swatch = document.createElement("span");
      swatch.className = "swatch";
      swatch.style.background = SWATCH[row.colour] || row.colour;
      colour.append(swatch, document.createTextNode(" " + row.colour));
    } else colour.textContent = "—";
    const kind = document.createElement("td");
    kind.textContent = row.kind.replace(/_/g, " ");
    const marker = document.createElement("td");
    marker.textContent = row.marker_id ?? "—";
    const state = document.createElement("td");
    state.textContent = row.state_words;
    state.title = row.state;
    const fix = document.createElement("td");
    if (row.corrections.length) {
      const select = document.createElement("select");
      select.className = "correct";
      select.setAttribute("aria-label", `correct ${row.name}`);
      select.appendChild(new Option("…", ""));
      for (const c of row.corrections) select.appendChild(new Option(c.label, c.feedback));
      select.disabled = !allowed.includes("feedback");
      select.title = "sends the correction as feedback, as if typed in the chat";
      select.onchange = guard(async () => {
        const text = select.value;
        if (!text) return;
        apply(await api("POST", `/api/sessions/${session}/feedback`, { text }));
      });
      fix.appendChild(select);
    }
    tr.append(name, colour, kind, marker, state, fix);
    ui.envTable.appendChild(tr);
  }
}

// ---- sessions --------------------------------------------------------------------------
async function load(id) {
  const detail = await api("GET", `/api/sessions/${id}`);
  if (socket) socket.close();
  session = id;
  seen = new Set();
  run = -1;
  ui.log.replaceChildren();
  ui.steps.replaceChildren();
  ui.outcome.hidden = true;
  ui.annotated.removeAttribute("src");
  ui.overlay.removeAttribute("src");
  ui.figAnnotated.hidden = true;
  ui.figOverlay.hidden = true;
  ui.overlayHint.hidden = false;
  ui.envPanel.hidden = true;
  ui.figRecording.hidden = true;
  delete ui.recording.dataset.path;
  ui.sid.textContent = id;
  for (const turn of detail.turns) addTurn(turn);
  if (detail.plan) showPlan(detail.plan, detail.check);
  if (detail.steps.length) {
    startRun(detail.steps[0].run);
    for (const step of detail.steps) showStep(step);
  }
  if (detail.outcome && detail.steps.length && detail.outcome.run === detail.steps[0].run) showOutcome(detail.outcome);
  if (detail.images) showImages(detail.images);
  setState(detail.summary.state, detail.allowed);
  if (detail.environment) await showEnvironment();
  connect(id);
  await listSessions();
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
    else if (message.type === "state" || message.type === "hello") setState(message.state, message.allowed);
    else if (message.type === "frame") showImages(message.images || {});
  };
  socket.onclose = () => {
    if (mine === socket && session === id) setTimeout(() => { if (session === id) connect(id); }, 1500);
  };
}

function apply(result) {
  for (const turn of result.turns) addTurn(turn);
  setState(result.state, result.allowed);
}

async function listSessions() {
  const list = await api("GET", "/api/sessions");
  ui.sessions.replaceChildren();
  for (const s of list) {
    const option = document.createElement("option");
    option.value = s.id;
    option.textContent = `${s.title} (${s.state.replace(/_/g, " ")})`;
    if (s.id === session) option.selected = true;
    ui.sessions.appendChild(option);
  }
  if (!list.length) ui.sessions.appendChild(new Option("(none)", ""));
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

// ---- buttons -------------------------------------------------------------------------
function guard(fn) {
  return async (event) => {
    if (event) event.preventDefault();
    try { await fn(); } catch (e) { if (!ui.error.textContent) ui.error.textContent = String(e.message || e); }
  };
}

document.getElementById("btn-start").onclick = guard(async () => {
  const result = await api("POST", "/api/sessions", { snapshot: true });
  await load(result.session_id);
});
document.getElementById("btn-refresh").onclick = guard(async () => {
  await loadOptions();
  if (session) await load(session); else await listSessions();
});
document.getElementById("btn-reinit").onclick = guard(async () => {
  return await api("POST", "/api/robot/reinitialise");
});
document.getElementById("btn-detect").onclick = guard(async () => {
  apply(await api("POST", `/api/sessions/${session}/detection`));
});
document.getElementById("btn-camera").onclick = guard(async () => {
  await api("POST", "/api/camera", { camera: ui.camera.value });
});
document.getElementById("btn-resume").onclick = guard(async () => {
  if (ui.sessions.value) await load(ui.sessions.value);
});
document.getElementById("btn-snapshot").onclick = guard(async () => {
  apply(await api("POST", `/api/sessions/${session}/snapshot`));
});
document.getElementById("btn-approve").onclick = guard(async () => {
  apply(await api("POST", `/api/sessions/${session}/approve`));
});
document.getElementById("btn-execute").onclick = guard(async () => {
  apply(await api("POST", `/api/sessions/${session}/execute`));
});
document.getElementById("say").onsubmit = guard(async () => {
  if (!session) throw new Error("start the system first");
  const text = ui.text.value.trim();
  let result;
  if (!text) result = await api("POST", `/api/sessions/${session}/approve`);
  else if (allowed.includes("feedback")) result = await api("POST", `/api/sessions/${session}/feedback`, { text });
  else result = await api("POST", `/api/sessions/${session}/instruction`, { text });
  ui.text.value = "";
  apply(result);
});
ui.text.addEventListener("keydown", (event) => {
  if (event.key === "Enter" && !event.shiftKey) {
    event.preventDefault();
    document.getElementById("say").requestSubmit();
  }
});

setState("", []);
guard(async () => { await loadOptions(); await listSessions(); refreshLive(); })();
