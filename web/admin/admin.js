// The admin dashboard: conditions with live counts, learning curves, sessions and transcripts, policy controls, export.
import * as api from "./api.js";
import { appraisalChart, curveChart, movingAverage } from "./charts.js";
import { fmt, renderTranscript } from "./transcript.js";

const REFRESH_MS = 10000;
const PAGE = 25;
const $ = (id) => document.getElementById(id);

const s = { trials: [], conditions: [], offset: 0, timer: null, lastRows: 0 };

function h(tag, attrs = {}, ...children) {
  const e = document.createElement(tag);
  for (const [k, v] of Object.entries(attrs)) {
    if (v === undefined || v === null || v === false) continue;
    if (k === "class") e.className = v;
    else if (k.startsWith("on")) e.addEventListener(k.slice(2), v);
    else e.setAttribute(k, v === true ? "" : String(v));
  }
  for (const c of children.flat()) if (c !== null && c !== undefined && c !== false) e.append(c instanceof Node ? c : String(c));
  return e;
}

function showError(err) {
  $("error").textContent = typeof err === "string" ? err : err.message;
  $("error").hidden = false;
}

function clearError() {
  $("error").hidden = true;
}

/** Run an API action; a 401/403 sends the user back to the sign-in form, other errors are shown in words. */
async function guarded(fn) {
  try {
    return await fn();
  } catch (err) {
    if (err.status === 401 || err.status === 403) {
      signOut();
      showError(err.message);
    } else {
      showError(err);
    }
    return undefined;
  }
}

// ---------- sign in ----------

function signOut() {
  api.token.clear();
  clearInterval(s.timer);
  s.timer = null;
  $("dashboard").hidden = true;
  $("sign-out").hidden = true;
  $("login").hidden = false;
  $("token").value = "";
  $("token").focus();
}

async function signIn(tokenValue) {
  api.token.set(tokenValue);
  clearError();
  const ok = await guarded(async () => {
    await refreshOverview();
    return true;
  });
  if (!ok) return;
  $("login").hidden = true;
  $("dashboard").hidden = false;
  $("sign-out").hidden = false;
  fillSelects();
  await Promise.all([guarded(loadSessions), guarded(loadManifest)]);
  clearInterval(s.timer);
  s.timer = setInterval(() => {
    if (!document.hidden && api.token.get()) guarded(refreshOverview);
  }, REFRESH_MS);
}

// ---------- trials and conditions ----------

async function refreshOverview() {
  const [trials, conditions] = await Promise.all([api.get("/trials"), api.get("/conditions")]);
  s.trials = trials;
  s.conditions = conditions;
  renderTrials();
  await renderCurves();
  $("updated").textContent = `Updated ${new Date().toLocaleTimeString()} · refreshes every ${REFRESH_MS / 1000} s`;
}

function conditionRow(c) {
  return h("tr", { "data-condition": c.condition_id },
    h("th", { scope: "row" }, c.name || c.condition_id, c.name && c.name !== c.condition_id ? h("span", { class: "muted small" }, ` #${c.condition_id}`) : null),
    h("td", {}, c.learner ?? "—"),
    h("td", {}, c.shaping ?? "—"),
    h("td", {}, h("span", { class: c.frozen ? "badge frozen" : "badge live" }, c.frozen ? "frozen" : "learning")),
    h("td", { class: "num" }, c.policy_version ?? "—"),
    h("td", { class: "num" }, `${c.sessions ?? 0}`, h("span", { class: "muted" }, ` (${c.ended_sessions ?? 0} ended)`)),
    h("td", { class: "num" }, c.turns ?? 0),
    h("td", { class: "num" }, fmt.pct(c.success_rate)),
    h("td", { class: "num" }, fmt.pct(c.appraisal_rate)),
    h("td", { class: "num" }, fmt.num(c.avg_return, 2)),
    h("td", { class: "row-actions" },
      h("button", { type: "button", class: "secondary small-button", onclick: () => toggleFreeze(c) }, c.frozen ? "Unfreeze" : "Freeze"),
      h("button", { type: "button", class: "secondary small-button", onclick: () => openSnapshots(c) }, "Snapshots")));
}

function renderTrials() {
  const box = $("trials");
  const focused = box.contains(document.activeElement) ? document.activeElement : null;
  const keep = focused && { row: focused.closest("tr")?.dataset.condition, index: [...focused.closest("tr")?.querySelectorAll("button") ?? []].indexOf(focused) };
  const byTrial = new Map(s.trials.map((t) => [t.trial_id, []]));
  for (const c of s.conditions) {
    if (!byTrial.has(c.trial_id)) byTrial.set(c.trial_id, []);
    byTrial.get(c.trial_id).push(c);
  }
  const nodes = [];
  for (const [tid, conds] of byTrial) {
    const t = s.trials.find((x) => x.trial_id === tid) || { trial_id: tid };
    nodes.push(h("div", { class: "trial panel" },
      h("h2", { class: "trial-name" }, t.name || tid, " ", h("span", { class: "muted small" }, [tid, t.domain, t.created_at ? `since ${fmt.time(t.created_at)}` : null].filter(Boolean).join(" · "))),
      h("div", { class: "table-wrap" }, h("table", { class: "data" },
        h("caption", { class: "visually-hidden" }, `Conditions of ${t.name || tid}`),
        h("thead", {}, h("tr", {}, ["Condition", "Learner", "Shaping", "Policy", "Version", "Sessions", "Turns", "Success", "Appraised", "Avg return", "Actions"]
          .map((n, i) => h("th", { scope: "col", class: i >= 4 && i <= 9 ? "num" : null }, n)))),
        h("tbody", {}, conds.length ? conds.map(conditionRow) : h("tr", {}, h("td", { colspan: 11, class: "muted" }, "No conditions.")))))));
  }
  box.replaceChildren(...(nodes.length ? nodes : [h("p", { class: "muted" }, "No trials yet.")]));
  if (keep?.row) box.querySelectorAll(`tr[data-condition="${CSS.escape(keep.row)}"] button`)[keep.index]?.focus();
}

async function toggleFreeze(c) {
  clearError();
  const op = c.frozen ? "unfreeze" : "freeze";
  await guarded(async () => {
    await api.post(`/conditions/${encodeURIComponent(c.condition_id)}/${op}`);
    await refreshOverview();
  });
}

// ---------- learning curves ----------

async function renderCurves() {
  const w = Number($("window").value);
  const metrics = await Promise.all(s.conditions.map((c) => api.get(`/conditions/${encodeURIComponent(c.condition_id)}/metrics`)));
  const cards = s.conditions.map((c, i) => {
    const pts = metrics[i]?.points ?? [];
    const success = pts.map((p) => (p.success ? 1 : 0));
    const ret = pts.map((p) => Number(p.return) || 0);
    const pos = pts.map((p) => p.appraisals_pos || 0);
    const neg = pts.map((p) => p.appraisals_neg || 0);
    const name = c.name || c.condition_id;
    const lastS = success.length ? movingAverage(success, w).at(-1) : null;
    const lastR = ret.length ? movingAverage(ret, w).at(-1) : null;
    const sumPos = pos.reduce((a, b) => a + b, 0);
    const sumNeg = neg.reduce((a, b) => a + b, 0);
    return h("article", { class: "curve-card panel", "data-condition": c.condition_id },
      h("h3", {}, name, " ", h("span", { class: "muted small" }, `${pts.length} ended dialogues`)),
      h("div", { class: "charts" },
        h("figure", {}, curveChart({ label: `${name}: success rate against dialogues`, values: success, window: w, yMin: 0, yMax: 1, yFormat: (v) => `${Math.round(v * 100)}%`, className: "success" }),
          h("figcaption", {}, "Success", h("span", { class: "muted" }, lastS === null ? "" : ` · last ${w}: ${fmt.pct(lastS)}`))),
        h("figure", {}, curveChart({ label: `${name}: return against dialogues`, values: ret, window: w, yFormat: (v) => fmt.num(v, 1), className: "return" }),
          h("figcaption", {}, "Return", h("span", { class: "muted" }, lastR === null ? "" : ` · last ${w}: ${fmt.num(lastR, 2)}`))),
        h("figure", {}, appraisalChart({ label: `${name}: thumbs up and down per dialogue`, pos, neg }),
          h("figcaption", {}, "Appraisals", h("span", { class: "muted" }, ` · ${sumPos} up, ${sumNeg} down`)))));
  });
  $("curves").replaceChildren(...(cards.length ? cards : [h("p", { class: "muted" }, "No conditions.")]));
}

// ---------- sessions ----------

function dayStart(value, addDays = 0) {
  if (!value) return undefined;
  const [y, m, d] = value.split("-").map(Number);
  return new Date(y, m - 1, d + addDays).toISOString();
}

function sessionFilters() {
  return {
    condition_id: $("f-condition").value,
    outcome: $("f-outcome").value,
    since: dayStart($("f-since").value),
    until: dayStart($("f-until").value, 1),
  };
}

async function loadSessions() {
  const rows = await api.get("/sessions", { ...sessionFilters(), limit: PAGE, offset: s.offset });
  s.lastRows = rows.length;
  const body = $("sessions").tBodies[0];
  body.replaceChildren(...(rows.length ? rows.map((r) => {
    const outcome = fmt.outcome(r.success, Boolean(r.ended_at));
    return h("tr", { "data-session": r.session_id },
      h("td", {}, fmt.time(r.started_at)),
      h("td", {}, h("button", { type: "button", class: "link-button mono", title: r.session_id, onclick: () => openTranscript(r.session_id) }, r.session_id.slice(0, 8))),
      h("td", {}, r.condition ?? "—"),
      h("td", { class: "mono" }, r.participant ?? "—"),
      h("td", { class: "num" }, r.turns ?? 0),
      h("td", {}, h("span", { class: `badge ${outcome.toLowerCase()}` }, outcome), r.ended_by ? h("span", { class: "muted small" }, ` by ${r.ended_by}`) : null),
      h("td", { class: "num ratings" }, h("span", { class: "pos" }, `▲ ${r.appraisals_pos ?? 0}`), " ", h("span", { class: "neg" }, `▼ ${r.appraisals_neg ?? 0}`)));
  }) : [h("tr", {}, h("td", { colspan: 7, class: "muted" }, "No sessions match."))]));
  $("page").textContent = rows.length ? `Sessions ${s.offset + 1}–${s.offset + rows.length}` : "";
  $("prev").disabled = s.offset === 0;
  $("next").disabled = rows.length < PAGE;
}

async function openTranscript(id) {
  clearError();
  const log = await guarded(() => api.get(`/sessions/${encodeURIComponent(id)}`));
  if (!log) return;
  $("transcript-title").textContent = `Session ${id}`;
  $("transcript-body").replaceChildren(...renderTranscript(log));
  $("transcript").showModal();
  $("transcript-body").scrollTop = 0;
}

// ---------- snapshots ----------

let snapCondition = null;

async function openSnapshots(c) {
  snapCondition = c;
  $("snapshots-title").textContent = `Snapshots of ${c.name || c.condition_id}`;
  $("snapshot-label").value = "";
  if (await guarded(loadSnapshots) !== false) $("snapshots").showModal();
}

async function loadSnapshots() {
  const snaps = await api.get(`/conditions/${encodeURIComponent(snapCondition.condition_id)}/snapshots`);
  $("snapshot-table").tBodies[0].replaceChildren(...(snaps.length ? snaps.map((sn) => h("tr", { "data-snapshot": sn.snapshot_id },
    h("td", { class: "num" }, sn.snapshot_id),
    h("td", {}, sn.label ?? "—"),
    h("td", { class: "num" }, sn.policy_version),
    h("td", {}, fmt.time(sn.created_at)),
    h("td", {}, h("button", { type: "button", class: "secondary small-button", onclick: () => rollback(sn) }, "Roll back")))) :
    [h("tr", {}, h("td", { colspan: 5, class: "muted" }, "No snapshots yet."))]));
  return true;
}

async function rollback(sn) {
  const name = snapCondition.name || snapCondition.condition_id;
  if (!confirm(`Roll back the policy of ${name} to snapshot ${sn.snapshot_id} (version ${sn.policy_version})?`)) return;
  await guarded(async () => {
    await api.post(`/conditions/${encodeURIComponent(snapCondition.condition_id)}/rollback`, { snapshot_id: sn.snapshot_id });
    await Promise.all([loadSnapshots(), refreshOverview()]);
  });
}

// ---------- export ----------

function exportFilters() {
  const f = new FormData($("export"));
  return {
    trial_id: f.get("trial_id"),
    condition_id: f.get("condition_id"),
    since: dayStart(f.get("since")),
    until: dayStart(f.get("until"), 1),
  };
}

async function loadManifest() {
  const m = await api.get("/export/manifest", exportFilters());
  $("manifest").textContent = `${m.rows} turn rows from ${m.sessions} sessions match (schema ${m.schema_version}).`;
}

async function doExport(format) {
  clearError();
  const stamp = new Date().toISOString().slice(0, 10);
  const table = $("x-table").value;
  await guarded(async () => {
    const { name, size } = await api.download("/export", { table, format, ...exportFilters() },
      `socialdm-${table}-${stamp}.${format}`);
    $("manifest").textContent = `Downloaded ${name} (${size.toLocaleString()} bytes).`;
  });
}

function fillSelects() {
  for (const id of ["f-condition", "x-condition"]) {
    const sel = $(id);
    const keep = sel.value;
    sel.replaceChildren(h("option", { value: "" }, "All"), ...s.conditions.map((c) => h("option", { value: c.condition_id }, c.name || c.condition_id)));
    sel.value = keep;
  }
  const t = $("x-trial");
  const keep = t.value;
  t.replaceChildren(h("option", { value: "" }, "All"), ...s.trials.map((x) => h("option", { value: x.trial_id }, x.name || x.trial_id)));
  t.value = keep;
}

// ---------- wiring ----------

function wire() {
  $("login-form").addEventListener("submit", (e) => {
    e.preventDefault();
    const v = $("token").value.trim();
    if (v) signIn(v);
  });
  $("sign-out").addEventListener("click", signOut);
  $("refresh").addEventListener("click", () => { clearError(); guarded(refreshOverview); guarded(loadSessions); });
  $("window").addEventListener("change", () => guarded(renderCurves));
  $("filters").addEventListener("submit", (e) => {
    e.preventDefault();
    s.offset = 0;
    clearError();
    guarded(loadSessions);
  });
  $("prev").addEventListener("click", () => { s.offset = Math.max(0, s.offset - PAGE); guarded(loadSessions); });
  $("next").addEventListener("click", () => { s.offset += PAGE; guarded(loadSessions); });
  $("export").addEventListener("change", () => guarded(loadManifest));
  for (const b of document.querySelectorAll("[data-format]")) b.addEventListener("click", () => doExport(b.dataset.format));
  $("snapshot-form").addEventListener("submit", async (e) => {
    e.preventDefault();
    const label = $("snapshot-label").value.trim();
    await guarded(async () => {
      await api.post(`/conditions/${encodeURIComponent(snapCondition.condition_id)}/snapshot`, label ? { label } : {});
      $("snapshot-label").value = "";
      await Promise.all([loadSnapshots(), refreshOverview()]);
    });
  });
  for (const d of document.querySelectorAll("dialog")) {
    d.querySelector("[data-close]").addEventListener("click", () => d.close());
    d.addEventListener("click", (e) => { if (e.target === d) d.close(); });
  }
}

wire();
if (api.token.get()) signIn(api.token.get());
else signOut();
