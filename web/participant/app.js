// The participant's page: consent, task card, chat with thumbs up/down, end questionnaire, completion code.
import * as api from "./api.js";
import { canRecognise, canSpeak, Listener, Voice } from "./speech.js";

const STORE_KEY = "socialdm.session";
const VOICE_KEY = "socialdm.voice";
const VIEWS = ["loading", "consent", "task", "chat", "questions", "thanks", "over"];

const $ = (id) => document.getElementById(id);
const els = Object.fromEntries(
  ["error", "trial-name", "consent-text", "consent-version", "agree", "instructions", "start", "log", "typing",
   "status", "composer", "message", "send", "mic", "voice", "voice-label", "done", "ended-panel", "to-questions",
   "questionnaire", "submit-questions", "comment", "code", "copy-code", "finish", "over-text", "new-session", "main",
   "counter"]
    .map((id) => [id, $(id)]),
);

const THUMB_UP = '<svg viewBox="0 0 24 24" aria-hidden="true" focusable="false"><path d="M2 21h4V9H2v12zm20-11a2 2 0 0 0-2-2h-6.3l1-4.6v-.3c0-.4-.2-.8-.4-1.1L13.2 1 6.6 7.6C6.2 8 6 8.5 6 9v10a2 2 0 0 0 2 2h9c.8 0 1.5-.5 1.8-1.2l3-7.1c.1-.2.2-.5.2-.7v-2z"/></svg>';
const THUMB_DOWN = '<svg viewBox="0 0 24 24" aria-hidden="true" focusable="false"><path d="M15 3H6c-.8 0-1.5.5-1.8 1.2l-3 7.1c-.1.2-.2.5-.2.7v2a2 2 0 0 0 2 2h6.3l-1 4.6v.3c0 .4.2.8.4 1.1l1.1 1 6.6-6.6c.4-.4.6-.9.6-1.4V5a2 2 0 0 0-2-2zm4 0v12h4V3h-4z"/></svg>';

const s = {
  trial: null,
  sessionId: null,
  scenario: null,
  ended: false,
  answered: false,
  inFlight: false,
  lastSystem: null, // the <li> of the system turn that can still be rated
  appraisals: Promise.resolve(), // appraisal posts, one after another, so the last click is the last to arrive
  retry: null, // {body, text, spoken} of a turn that could not be delivered
};
const voice = new Voice();
let listener = null;

// ---------- small helpers ----------

function show(view) {
  for (const v of VIEWS) $(v).hidden = v !== view;
  document.body.dataset.view = view;
  if (view !== "chat") clearError();
}

function paragraphs(el, text) {
  el.replaceChildren();
  for (const block of String(text || "").split(/\n\s*\n/)) {
    if (!block.trim()) continue;
    const p = document.createElement("p");
    p.textContent = block.trim();
    el.append(p);
  }
}

function showError(err) {
  const msg = typeof err === "string" ? err : err?.message || "Something went wrong.";
  els.error.textContent = msg;
  els.error.hidden = false;
}

function clearError() {
  els.error.hidden = true;
  els.error.textContent = "";
}

function setStatus(text, { retryButton = false } = {}) {
  els.status.replaceChildren(text || "");
  if (retryButton) {
    const b = document.createElement("button");
    b.type = "button";
    b.className = "link-button";
    b.textContent = "Try again";
    b.addEventListener("click", () => retryTurn());
    els.status.append(" ", b);
  }
}

function remember(id) {
  if (id) localStorage.setItem(STORE_KEY, JSON.stringify({ session_id: id, trial_id: s.trial?.trial_id ?? null }));
  else localStorage.removeItem(STORE_KEY);
}

function remembered() {
  try {
    const v = JSON.parse(localStorage.getItem(STORE_KEY) || "null");
    if (v && v.session_id && (!v.trial_id || !s.trial?.trial_id || v.trial_id === s.trial.trial_id)) return v.session_id;
  } catch { /* a damaged entry is ignored */ }
  return null;
}

function query(...names) {
  const q = new URLSearchParams(location.search);
  for (const n of names) if (q.get(n)) return q.get(n);
  return undefined;
}

// ---------- the conversation log ----------

let atBottom = true;

function scrollToEnd() {
  els.log.scrollTop = els.log.scrollHeight;
  atBottom = true;
}

function addUser(text, { spoken = false, pending = false } = {}) {
  const li = document.createElement("li");
  li.className = "msg user" + (pending ? " pending" : "");
  const who = document.createElement("span");
  who.className = "who";
  who.textContent = spoken ? "You (spoken)" : "You";
  const p = document.createElement("p");
  p.className = "text";
  p.textContent = text;
  li.append(who, p);
  els.log.append(li);
  scrollToEnd();
  return li;
}

function thumb(label, value, icon) {
  const b = document.createElement("button");
  b.type = "button";
  b.className = "thumb " + (value > 0 ? "up" : "down");
  b.setAttribute("aria-label", label);
  b.setAttribute("aria-pressed", "false");
  b.dataset.value = String(value);
  b.innerHTML = icon;
  return b;
}

function addSystem(index, text, appraisal = null) {
  const li = document.createElement("li");
  li.className = "msg system";
  li.dataset.index = String(index);
  const who = document.createElement("span");
  who.className = "who";
  who.textContent = "Guide";
  const p = document.createElement("p");
  p.className = "text";
  p.textContent = text;
  const rate = document.createElement("div");
  rate.className = "rate";
  rate.setAttribute("role", "group");
  rate.setAttribute("aria-label", "Rate this reply");
  const up = thumb("Thumbs up", 1, THUMB_UP);
  const down = thumb("Thumbs down", -1, THUMB_DOWN);
  rate.append(up, down);
  rate.addEventListener("click", (e) => {
    const b = e.target.closest("button.thumb");
    if (b && !b.disabled) rate_(li, Number(b.dataset.value));
  });
  li.append(who, p, rate);
  showRating(li, appraisal);
  els.log.append(li);
  lockRating();
  s.lastSystem = li;
  scrollToEnd();
  return li;
}

function showRating(li, value) {
  li.dataset.rating = value == null ? "" : String(value);
  for (const b of li.querySelectorAll("button.thumb")) {
    b.setAttribute("aria-pressed", String(Number(b.dataset.value) === value));
  }
}

function lockRating() {
  if (!s.lastSystem) return;
  for (const b of s.lastSystem.querySelectorAll("button.thumb")) b.disabled = true;
  s.lastSystem.classList.add("locked");
  s.lastSystem = null;
}

function rate_(li, value) {
  const before = li.dataset.rating === "" ? null : Number(li.dataset.rating);
  if (before === value) return;
  showRating(li, value);
  const index = Number(li.dataset.index);
  const body = { feedback_id: api.newId(), value };
  const sid = s.sessionId;
  s.appraisals = s.appraisals
    .catch(() => {})
    .then(() => api.appraise(sid, index, body, { onRetry: () => setStatus("Saving your rating…") }))
    .then(() => { if (!s.inFlight) setStatus(""); })
    .catch((err) => {
      if (li.dataset.rating === String(value)) showRating(li, before);
      setStatus("");
      showError(`Your rating was not saved: ${err.message}`);
    });
}

// ---------- turns ----------

function maxChars() {
  return s.trial?.limits?.max_text_chars ?? 0;
}

function chars(text) {
  return [...text].length; // code points, as the server counts them
}

function tooLong() {
  const limit = maxChars();
  return limit > 0 && chars(els.message.value) > limit;
}

// Near the limit a counter shows; past it the message says so and Send waits: text is never cut.
function updateCounter() {
  const limit = maxChars();
  const n = chars(els.message.value);
  const over = limit > 0 && n > limit;
  els.counter.hidden = !limit || n < Math.floor(limit * 0.8);
  els.counter.classList.toggle("over", over);
  if (over) {
    els.counter.textContent = `${n} / ${limit} characters: that is over the limit of ${limit}. ` +
      "Please shorten your message to send it.";
  } else if (n === limit) {
    els.counter.textContent = `${n} / ${limit} characters: you have reached the limit.`;
  } else {
    els.counter.textContent = `${n} / ${limit} characters`;
  }
  els.send.disabled = s.inFlight || s.ended || over || Boolean(s.retry);
}

function setBusy(busy) {
  s.inFlight = busy;
  els.send.disabled = busy || s.ended || tooLong();
  els.mic.disabled = busy || s.ended;
  els.typing.hidden = !busy;
  els.log.setAttribute("aria-busy", String(busy));
}

async function send(body, text, spoken = false) {
  if (s.inFlight || s.ended || !s.sessionId) return;
  clearError();
  voice.stop();
  setBusy(true);
  lockRating();
  setStatus("");
  await s.appraisals.catch(() => {});
  const bubble = addUser(text, { spoken, pending: true });
  const turn = { body: { turn_id: api.newId(), ...body }, text, spoken, bubble };
  await deliver(turn);
}

async function deliver(turn) {
  s.retry = null;
  setBusy(true);
  let reply;
  try {
    reply = await api.sendTurn(s.sessionId, turn.body, {
      onRetry: (n) => setStatus(`Connection problem. Trying again (${n})…`),
    });
  } catch (err) {
    setBusy(false);
    setStatus("");
    if (err.status === 409 || err.status === 410 || err.status === 404) {
      turn.bubble.remove();
      await sessionGone(err);
    } else if (err.status === 0 || err.status >= 500 || err.status === 429) {
      s.retry = turn;
      els.send.disabled = true;
      showError(err.message);
      setStatus("Your message was not delivered.", { retryButton: true });
    } else {
      turn.bubble.remove();
      if (!turn.spoken) els.message.value = turn.text;
      updateCounter();
      showError(err.message);
    }
    return;
  }
  turn.bubble.classList.remove("pending");
  setBusy(false);
  setStatus("");
  addSystem(reply.index, reply.text);
  voice.say(reply.text);
  if (reply.ended) endedInChat();
  else if (!canRecognise || document.activeElement !== els.mic) els.message.focus();
}

function retryTurn() {
  if (s.retry && !s.inFlight) {
    clearError();
    deliver(s.retry);
  }
}

function endedInChat() {
  s.ended = true;
  els.composer.hidden = true;
  els.done.hidden = true;
  els["ended-panel"].hidden = false;
  els.send.disabled = true;
  els["to-questions"].focus();
}

async function sessionGone(err) {
  // 409: already ended; 410: expired; 404: unknown. Say so in words and offer what is still possible.
  let info = null;
  try { info = await api.getSession(s.sessionId, { retries: 1 }); } catch { /* the error's own words suffice */ }
  s.ended = true;
  if (info && !info.expired && info.ended && !info.answered) {
    overView(`${err.message} You can still answer the last questions, or start a new conversation.`, { canAnswer: true });
  } else {
    overView(err.message, { code: info?.completion_code });
  }
}

// ---------- views ----------

function overView(text, { canAnswer = false, code = null } = {}) {
  show("over");
  els["over-text"].textContent = code ? `${text} Your completion code is ${code}.` : text;
  let b = $("over-questions");
  if (canAnswer && !b) {
    b = document.createElement("button");
    b.id = "over-questions";
    b.type = "button";
    b.className = "secondary";
    b.textContent = "Answer the last questions";
    b.addEventListener("click", () => questionsView());
    els["new-session"].after(b);
  } else if (!canAnswer && b) b.remove();
  $("over-title").setAttribute("tabindex", "-1");
  $("over-title").focus();
}

function setGoal(scenario) {
  const text = scenario?.goal_text || "";
  for (const el of document.querySelectorAll("[data-goal]")) el.textContent = text;
  for (const card of document.querySelectorAll(".task-card")) card.hidden = !text;
}

function chatView() {
  show("chat");
  els.composer.hidden = s.ended;
  els.done.hidden = s.ended;
  els["ended-panel"].hidden = !s.ended;
  setBusy(false);
  if (window.matchMedia("(max-width: 600px)").matches && els.log.children.length > 2) $("task-compact").open = false;
  scrollToEnd();
  if (!s.ended) els.message.focus();
}

function questionsView() {
  lockRating();
  voice.stop();
  show("questions");
  let back = $("back-to-chat");
  if (!s.ended && !back) {
    back = document.createElement("button");
    back.id = "back-to-chat";
    back.type = "button";
    back.className = "secondary";
    back.textContent = "Back to the conversation";
    back.addEventListener("click", () => chatView());
    els["submit-questions"].before(back);
  } else if (s.ended && back) back.remove();
  els.questionnaire.querySelector("input")?.focus();
}

function thanksView(code) {
  show("thanks");
  els.code.textContent = code || "—";
  const url = s.trial?.crowd?.completion_url;
  els.finish.hidden = !url || !code;
  if (url && code) els.finish.href = url.replaceAll("{code}", encodeURIComponent(code));
  $("thanks-title").setAttribute("tabindex", "-1");
  $("thanks-title").focus();
}

function restoreTranscript(info) {
  els.log.replaceChildren();
  s.lastSystem = null;
  for (const t of info.turns || []) {
    if (t.user) {
      const spoken = Array.isArray(t.user.nbest) && t.user.nbest.length > 0;
      addUser(t.user.text ?? (spoken ? t.user.nbest[0].transcript : ""), { spoken });
    }
    if (t.system) addSystem(t.index, t.system.text, t.appraisal ?? null);
  }
  if (info.ended) lockRating();
}

async function startSession() {
  clearError();
  els.agree.disabled = true;
  const body = {};
  if (s.trial?.consent?.version != null) body.consent_version = String(s.trial.consent.version);
  const pid = query(...(s.trial?.crowd?.id_params ?? ["PROLIFIC_PID", "participant_id"]));
  const condition = query("condition");
  const scenario = query("scenario_id", "scenario");
  if (pid) body.participant_id = pid;
  if (condition) body.condition = condition;
  if (scenario) body.scenario_id = scenario;
  let created;
  try {
    created = await api.createSession(body, { retries: 3 });
  } catch (err) {
    showError(err.message);
    return;
  } finally {
    els.agree.disabled = false;
  }
  s.sessionId = created.session_id;
  s.scenario = created.scenario;
  s.ended = Boolean(created.ended);
  s.answered = false;
  remember(s.sessionId);
  els.log.replaceChildren();
  s.lastSystem = null;
  if (created.turn) addSystem(created.turn.index, created.turn.text);
  setGoal(s.scenario);
  show("task");
  els.start.focus();
}

async function resume(id) {
  let info;
  try {
    info = await api.getSession(id, { retries: 3 });
  } catch (err) {
    if (err.status === 404) {
      remember(null);
      return false;
    }
    overView(`${err.message} Reload the page to try again.`);
    return true;
  }
  s.sessionId = id;
  s.scenario = info.scenario;
  s.ended = Boolean(info.ended);
  s.answered = Boolean(info.answered);
  setGoal(s.scenario);
  if (info.answered) {
    thanksView(info.completion_code);
  } else if (info.expired) {
    overView("This conversation expired after a long pause, so it cannot be continued.");
  } else {
    restoreTranscript(info);
    chatView();
  }
  return true;
}

function newSession() {
  remember(null);
  s.sessionId = null;
  s.ended = false;
  s.answered = false;
  s.retry = null;
  els.log.replaceChildren();
  els.questionnaire.reset();
  if (s.trial?.consent) {
    show("consent");
    els.agree.focus();
  } else {
    startSession();
  }
}

async function submitQuestions(e) {
  e.preventDefault();
  clearError();
  const form = new FormData(els.questionnaire);
  const success = form.get("success");
  const rating = form.get("rating");
  if (!success || !rating) {
    showError("Please answer both questions (the comment is optional).");
    return;
  }
  const body = { task_success: success === "yes", rating: Number(rating) };
  const comment = els.comment.value.trim();
  if (comment) body.comment = comment;
  els["submit-questions"].disabled = true;
  try {
    const res = await api.endSession(s.sessionId, body, { onRetry: () => showError("Connection problem. Trying again…") });
    s.ended = true;
    s.answered = true;
    thanksView(res.completion_code);
  } catch (err) {
    if (err.status === 409) {
      try {
        const info = await api.getSession(s.sessionId, { retries: 2 });
        if (info.completion_code) return thanksView(info.completion_code);
      } catch { /* fall through to the message */ }
    }
    if (err.status === 410 || err.status === 404) overView(err.message);
    else showError(err.message);
  } finally {
    els["submit-questions"].disabled = false;
  }
}

// ---------- wiring ----------

function wire() {
  els.log.addEventListener("scroll", () => {
    atBottom = els.log.scrollHeight - els.log.scrollTop - els.log.clientHeight < 24;
  });
  new ResizeObserver(() => { if (atBottom) els.log.scrollTop = els.log.scrollHeight; }).observe(els.log);
  els.agree.addEventListener("click", startSession);
  els.start.addEventListener("click", () => {
    chatView();
    const first = els.log.querySelector(".msg.system:last-child .text");
    if (first) voice.say(first.textContent);
  });
  els.composer.addEventListener("submit", (e) => {
    e.preventDefault();
    const text = els.message.value.trim();
    if (!text || s.inFlight || s.retry || tooLong()) return;
    els.message.value = "";
    autosize();
    updateCounter();
    send({ text }, text);
  });
  els.message.addEventListener("keydown", (e) => {
    if (e.key === "Enter" && !e.shiftKey && !e.isComposing) {
      e.preventDefault();
      els.composer.requestSubmit();
    }
  });
  els.message.addEventListener("input", () => {
    voice.stop();
    autosize();
    updateCounter();
  });
  els.done.addEventListener("click", questionsView);
  els["to-questions"].addEventListener("click", questionsView);
  els.questionnaire.addEventListener("submit", submitQuestions);
  els["new-session"].addEventListener("click", newSession);
  els["copy-code"].addEventListener("click", async () => {
    try {
      await navigator.clipboard.writeText(els.code.textContent);
      els["copy-code"].textContent = "Copied";
    } catch {
      getSelection().selectAllChildren(els.code);
      els["copy-code"].textContent = "Selected: press Ctrl+C to copy";
    }
  });

  if (canSpeak) {
    els["voice-label"].hidden = false;
    els.voice.checked = localStorage.getItem(VOICE_KEY) === "1";
    voice.on = els.voice.checked;
    els.voice.addEventListener("change", () => {
      voice.on = els.voice.checked;
      localStorage.setItem(VOICE_KEY, voice.on ? "1" : "0");
      if (!voice.on) voice.stop();
    });
  }

  if (canRecognise) {
    els.mic.hidden = false;
    listener = new Listener({
      maxNbest: s.trial?.limits?.max_nbest ?? 10,
      onStart: () => {
        voice.stop();
        els.mic.setAttribute("aria-pressed", "true");
        els.mic.setAttribute("aria-label", "Stop listening");
        els.mic.classList.add("listening");
        setStatus("Listening… speak now.");
      },
      onInterim: (text) => {
        els.message.value = text;
        els.message.classList.add("interim");
        autosize();
      },
      onEnd: () => {
        els.mic.setAttribute("aria-pressed", "false");
        els.mic.setAttribute("aria-label", "Speak");
        els.mic.classList.remove("listening");
        els.message.classList.remove("interim");
        if (!s.inFlight) setStatus("");
      },
      onFinal: (nbest) => {
        els.message.value = "";
        autosize();
        send({ nbest }, nbest[0].transcript, true);
      },
      onError: (msg) => showError(msg),
    });
    els.mic.addEventListener("click", () => {
      if (listener.active) listener.stop();
      else if (!s.inFlight && !s.ended) {
        voice.stop();
        listener.start();
      }
    });
  }
}

function autosize() {
  els.message.style.height = "auto";
  els.message.style.height = Math.min(els.message.scrollHeight, 140) + "px";
}

async function main() {
  show("loading");
  try {
    s.trial = await api.getTrial({ retries: 3 });
  } catch (err) {
    showError(`The study could not be loaded: ${err.message} Please reload the page.`);
    $("loading").hidden = true;
    return;
  }
  const t = s.trial;
  if (t.title) {
    els["trial-name"].textContent = t.title;
    document.title = t.title;
  }
  paragraphs(els["consent-text"], t.consent?.text);
  els["consent-version"].textContent = t.consent?.version ?? "";
  paragraphs(els.instructions, t.instructions ||
    "You will chat with an automatic town guide. Type (or speak) to it as you would to a person. " +
    "After each of its replies, tell it how it did with the thumbs up or thumbs down buttons. " +
    "Press “I'm done” when you have what you need.");
  wire();
  const id = remembered();
  if (id && (await resume(id))) return;
  if (t.consent) {
    show("consent");
  } else {
    $("consent").hidden = true;
    await startSession();
  }
}

main();
