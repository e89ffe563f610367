// Orchard4D dashboard: plain JavaScript over the REST API (/v1/...), no build step.
// The token comes from "#token=..." in the URL (then moved to localStorage and
// removed from the address bar) or from the form; every call sends it as
// "Authorization: Bearer TOKEN".
"use strict";

const TOKEN_KEY = "orchard4d.token";
const REFRESH_MS = 2000;
const FRUIT_PAGE = 100;

const state = {
  token: "",
  orchard: "",        // selected orchard name
  session: null,      // selected session (object)
  fruitsToken: "",    // next page token of the fruit list
  timer: null,
  refreshing: false,
};

// ---- helpers -----------------------------------------------------------------

function $(id) { return document.getElementById(id); }

function el(tag, text, className) {
  const node = document.createElement(tag);
  if (text !== undefined && text !== null) node.textContent = String(text);
  if (className) node.className = className;
  return node;
}

// "JOB_STATE_RUNNING" -> "running"
function enumName(value, prefix) {
  if (value === undefined || value === null) return "";
  const text = String(value);
  return (text.startsWith(prefix) ? text.slice(prefix.length) : text).toLowerCase();
}

function stateBadge(value, prefix) {
  const name = enumName(value, prefix);
  return el("span", name || "unspecified", "state " + name);
}

function shortTime(iso) {
  if (!iso) return "";
  const d = new Date(iso);
  return isNaN(d.getTime()) ? iso : d.toLocaleString();
}

function showMessage(text, isError) {
  const box = $("message");
  if (!text) { box.hidden = true; box.textContent = ""; return; }
  box.hidden = false;
  box.textContent = text;
  box.className = "message" + (isError ? " error" : "");
}

function replaceRows(tbody, rows) {
  while (tbody.firstChild) tbody.removeChild(tbody.firstChild);
  for (const row of rows) tbody.appendChild(row);
}

function row(cells) {
  const tr = document.createElement("tr");
  for (const cell of cells) {
    if (cell instanceof Node && cell.nodeName === "TD") { tr.appendChild(cell); continue; }
    const td = document.createElement("td");
    if (cell instanceof Node) td.appendChild(cell); else td.textContent = cell === undefined ? "" : String(cell);
    tr.appendChild(td);
  }
  return tr;
}

function td(text, className) { return el("td", text, className); }

class ApiError extends Error {
  constructor(status, body) {
    const err = body && body.error ? body.error : null;
    super(err ? err.status + ": " + err.message : "HTTP " + status);
    this.status = status;
  }
}

async function api(path, options) {
  const init = Object.assign({ headers: {} }, options || {});
  init.headers = Object.assign({ "Accept": "application/json" }, init.headers);
  if (state.token) init.headers["Authorization"] = "Bearer " + state.token;
  const res = await fetch(path, init);
  let body = null;
  const text = await res.text();
  if (text) { try { body = JSON.parse(text); } catch (e) { body = null; } }
  if (!res.ok) throw new ApiError(res.status, body);
  return body || {};
}

function query(params) {
  const parts = [];
  for (const [k, v] of Object.entries(params)) {
    if (v !== undefined && v !== null && v !== "") parts.push(encodeURIComponent(k) + "=" + encodeURIComponent(v));
  }
  return parts.length ? "?" + parts.join("&") : "";
}

// ---- token ---------------------------------------------------------------------

function loadToken() {
  const hash = window.location.hash.replace(/^#/, "");
  const fromHash = new URLSearchParams(hash).get("token");
  if (fromHash) {
    state.token = fromHash.trim();
    try { localStorage.setItem(TOKEN_KEY, state.token); } catch (e) { /* private mode */ }
    // Keep the secret out of the address bar and history.
    try { history.replaceState(null, "", window.location.pathname + window.location.search); } catch (e) { /* ignore */ }
  } else {
    try { state.token = localStorage.getItem(TOKEN_KEY) || ""; } catch (e) { state.token = ""; }
  }
  $("token-input").value = state.token ? "••••••••" : "";
}

function setupTokenForm() {
  $("token-input").addEventListener("focus", (ev) => {
    if (ev.target.value === "••••••••") ev.target.value = "";
  });
  $("token-form").addEventListener("submit", (ev) => {
    ev.preventDefault();
    const value = $("token-input").value.trim();
    if (!value || value === "••••••••") return;
    state.token = value;
    try { localStorage.setItem(TOKEN_KEY, value); } catch (e) { /* ignore */ }
    $("token-input").value = "••••••••";
    refresh();
  });
  $("token-forget").addEventListener("click", () => {
    state.token = "";
    try { localStorage.removeItem(TOKEN_KEY); } catch (e) { /* ignore */ }
    $("token-input").value = "";
    refresh();
  });
}

// ---- views ---------------------------------------------------------------------

async function refreshServerState() {
  const badge = $("server-state");
  try {
    const res = await fetch("/readyz");
    badge.textContent = res.ok ? "ready" : "not ready";
    badge.className = "badge " + (res.ok ? "ok" : "bad");
  } catch (e) {
    badge.textContent = "unreachable";
    badge.className = "badge bad";
  }
}

async function refreshOrchards() {
  const data = await api("/v1/orchards" + query({ page_size: 1000 }));
  const orchards = data.orchards || [];
  const rows = orchards.map((o) => {
    const tr = row([o.name, td(o.session_count, "num"), td(o.tree_count, "num"), shortTime(o.create_time)]);
    tr.className = "clickable" + (o.name === state.orchard ? " selected" : "");
    tr.dataset.orchard = o.name;
    tr.addEventListener("click", () => selectOrchard(o.name));
    return tr;
  });
  replaceRows($("orchards").tBodies[0], rows);
  $("orchards-empty").hidden = orchards.length > 0;
  if (!state.orchard && orchards.length === 1) selectOrchard(orchards[0].name);
}

async function refreshSessions() {
  if (!state.orchard) { $("sessions-section").hidden = true; return; }
  $("sessions-section").hidden = false;
  $("sessions-orchard").textContent = state.orchard;
  const data = await api("/v1/sessions" + query({ orchard: state.orchard, page_size: 1000 }));
  const sessions = (data.sessions || []).slice().sort((a, b) => (a.date < b.date ? -1 : a.date > b.date ? 1 : 0));
  const rows = sessions.map((s) => {
    const tr = row([s.date, s.row, stateBadge(s.state, "SESSION_STATE_"), td(s.fruit_count, "num"),
                    td((s.bags || []).length, "num"), td(s.id, "id")]);
    tr.className = "clickable" + (state.session && state.session.id === s.id ? " selected" : "");
    tr.dataset.session = s.id;
    tr.addEventListener("click", () => selectSession(s));
    return tr;
  });
  replaceRows($("sessions").tBodies[0], rows);
  $("sessions-empty").hidden = sessions.length > 0;
  if (state.session) state.session = sessions.find((s) => s.id === state.session.id) || null;
}

async function refreshJobs() {
  const data = await api("/v1/jobs" + query({ orchard: state.orchard, page_size: 50 }));
  const jobs = data.jobs || [];
  const rows = jobs.map((j) => {
    const progress = el("progress");
    progress.max = 1;
    progress.value = j.progress && j.progress.fraction ? j.progress.fraction : 0;
    const pct = el("span", " " + Math.round(100 * (progress.value || 0)) + "%", "hint");
    const cell = document.createElement("td");
    cell.appendChild(progress);
    cell.appendChild(pct);
    const error = j.error && j.error.message ? j.error.message : "";
    const stage = j.progress ? [j.progress.stage, j.progress.message].filter(Boolean).join(": ") : "";
    const jobState = enumName(j.state, "JOB_STATE_");
    let action = "";
    if (jobState === "queued" || jobState === "running") {
      action = el("button", j.cancel_requested ? "cancelling" : "cancel");
      action.disabled = !!j.cancel_requested;
      action.addEventListener("click", () => cancelJob(j.id));
    }
    const tr = row([td(j.id, "id"), enumName(j.kind, "JOB_KIND_"), stateBadge(j.state, "JOB_STATE_"), cell,
                    stage, td(error, "error"), j.orchard, td(j.session, "id"), action]);
    tr.dataset.job = j.id;
    return tr;
  });
  replaceRows($("jobs").tBodies[0], rows);
  $("jobs-empty").hidden = jobs.length > 0;
}

async function cancelJob(id) {
  try {
    await api("/v1/jobs/" + encodeURIComponent(id) + ":cancel", {
      method: "POST", headers: { "Content-Type": "application/json" }, body: "{}",
    });
    await refreshJobs();
  } catch (e) {
    showMessage("cancel " + id + ": " + e.message, true);
  }
}

function drawCountsChart(rows) {
  const svg = $("counts-chart");
  while (svg.firstChild) svg.removeChild(svg.firstChild);
  const ns = "http://www.w3.org/2000/svg";
  const barH = 16, gap = 4, labelW = 70, width = 360;
  const max = rows.reduce((m, r) => Math.max(m, Number(r.count) || 0), 0) || 1;
  svg.setAttribute("width", String(width));
  svg.setAttribute("height", String(Math.max(1, rows.length) * (barH + gap) + gap));
  rows.forEach((r, i) => {
    const y = gap + i * (barH + gap);
    const label = document.createElementNS(ns, "text");
    label.setAttribute("x", "4");
    label.setAttribute("y", String(y + barH - 4));
    label.textContent = r.tree || "(none)";
    svg.appendChild(label);
    const w = Math.max(1, Math.round((width - labelW - 40) * (Number(r.count) || 0) / max));
    const bar = document.createElementNS(ns, "rect");
    bar.setAttribute("class", "bar");
    bar.setAttribute("x", String(labelW));
    bar.setAttribute("y", String(y));
    bar.setAttribute("width", String(w));
    bar.setAttribute("height", String(barH));
    svg.appendChild(bar);
    const value = document.createElementNS(ns, "text");
    value.setAttribute("x", String(labelW + w + 4));
    value.setAttribute("y", String(y + barH - 4));
    value.textContent = String(r.count);
    svg.appendChild(value);
  });
}

async function refreshCounts() {
  if (!state.session) { $("counts-section").hidden = true; return; }
  $("counts-section").hidden = false;
  $("counts-session").textContent = state.session.date + " (" + state.session.id + ")";
  const data = await api("/v1/orchards/" + encodeURIComponent(state.orchard) + "/counts" +
                         query({ session: state.session.id, group_by: "COUNT_GROUP_BY_TREE" }));
  const counts = data.rows || [];
  replaceRows($("counts").tBodies[0], counts.map((r) => row([r.row, r.tree || "(none)", td(r.count, "num")])));
  $("counts-total").textContent = String(data.total || 0);
  drawCountsChart(counts);
}

function mm(metres) {
  const v = Number(metres);
  return isFinite(v) ? (v * 1000).toFixed(1) : "";
}

async function loadFruits(append) {
  if (!state.session) { $("fruits-section").hidden = true; return; }
  $("fruits-section").hidden = false;
  $("fruits-session").textContent = state.session.date + " (" + state.session.id + ")";
  const data = await api("/v1/orchards/" + encodeURIComponent(state.orchard) + "/fruits" +
                         query({ session: state.session.id, page_size: FRUIT_PAGE,
                                 page_token: append ? state.fruitsToken : "" }));
  const fruits = data.fruits || [];
  const rows = fruits.map((f) => row([
    td(f.id, "id"), f.tree, td(mm(f.diameter_m), "num"), td(mm(f.diameter_sigma_m), "num"),
    (f.position || []).map((x) => Number(x).toFixed(2)).join(", "), td(f.observations, "num"), td(f.identity, "id"),
  ]));
  const tbody = $("fruits").tBodies[0];
  if (append) rows.forEach((r) => tbody.appendChild(r)); else replaceRows(tbody, rows);
  state.fruitsToken = data.next_page_token || "";
  $("fruits-more").hidden = !state.fruitsToken;
  $("fruits-total").textContent = data.total_size ? "(" + data.total_size + " in all)" : "";
}

function selectOrchard(name) {
  if (state.orchard !== name) {
    state.orchard = name;
    state.session = null;
    $("counts-section").hidden = true;
    $("fruits-section").hidden = true;
  }
  refresh();
}

function selectSession(session) {
  state.session = session;
  refreshSessions().catch(() => {});
  refreshCounts().catch((e) => showMessage("counts: " + e.message, true));
  loadFruits(false).catch((e) => showMessage("fruits: " + e.message, true));
}

// ---- refresh loop --------------------------------------------------------------

async function refresh() {
  if (state.refreshing) return;
  state.refreshing = true;
  try {
    await refreshServerState();
    if (!state.token) {
      showMessage("Paste an API token (the admin token is in DATA_DIR/admin.token) to see your orchards.", false);
      return;
    }
    await refreshOrchards();
    await Promise.all([refreshSessions(), refreshJobs(), refreshCounts()]);
    showMessage("");
  } catch (e) {
    if (e.status === 401) showMessage("The token was refused (" + e.message + "). Paste a valid one.", true);
    else if (e.status === 403) showMessage("This token may not see that: " + e.message, true);
    else showMessage(e.message || String(e), true);
  } finally {
    state.refreshing = false;
  }
}

function start() {
  loadToken();
  setupTokenForm();
  $("fruits-more").addEventListener("click", () => {
    loadFruits(true).catch((e) => showMessage("fruits: " + e.message, true));
  });
  window.addEventListener("hashchange", () => { loadToken(); refresh(); });
  refresh();
  state.timer = setInterval(refresh, REFRESH_MS);
}

document.addEventListener("DOMContentLoaded", start);
