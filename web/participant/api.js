// The participant's side of the REST API (docs/api.md): JSON calls with retries on network errors and 5xx.

export class ApiError extends Error {
  constructor(status, code, message, details) {
    super(message);
    this.status = status;
    this.code = code;
    this.details = details;
  }
}

export function newId() {
  if (globalThis.crypto?.randomUUID) return crypto.randomUUID();
  const b = crypto.getRandomValues(new Uint8Array(16));
  b[6] = (b[6] & 0x0f) | 0x40;
  b[8] = (b[8] & 0x3f) | 0x80;
  const h = [...b].map((x) => x.toString(16).padStart(2, "0")).join("");
  return `${h.slice(0, 8)}-${h.slice(8, 12)}-${h.slice(12, 16)}-${h.slice(16, 20)}-${h.slice(20)}`;
}

const sleep = (ms) => new Promise((r) => setTimeout(r, ms));

function retryable(err) {
  return !(err instanceof ApiError) || err.status === 0 || err.status >= 500 || err.status === 429;
}

async function once(method, path, body) {
  let res;
  try {
    res = await fetch(`/api/v1${path}`, {
      method,
      headers: body === undefined ? {} : { "Content-Type": "application/json" },
      body: body === undefined ? undefined : JSON.stringify(body),
    });
  } catch (e) {
    throw new ApiError(0, "network", "Could not reach the server. Please check your connection.");
  }
  let data = null;
  const text = await res.text();
  if (text) {
    try { data = JSON.parse(text); } catch { data = null; }
  }
  if (!res.ok) {
    const e = data?.error;
    const message = e?.message || `The server answered ${res.status} ${res.statusText}.`.replace(" .", ".");
    throw new ApiError(res.status, e?.code || "http_" + res.status, message, e?.details);
  }
  return data;
}

/**
 * Call the API; retry network errors, 5xx and 429 with exponential backoff (same body, so same turn_id).
 * onRetry(attempt, err) is told before each wait so the page can say it is retrying.
 */
export async function call(method, path, body, { retries = 5, baseMs = 400, onRetry } = {}) {
  for (let attempt = 0; ; attempt++) {
    try {
      return await once(method, path, body);
    } catch (err) {
      if (attempt >= retries || !retryable(err)) throw err;
      onRetry?.(attempt + 1, err);
      await sleep(baseMs * 2 ** attempt + Math.random() * baseMs);
    }
  }
}

export const getTrial = (opts) => call("GET", "/trial", undefined, opts);
export const createSession = (body, opts) => call("POST", "/sessions", body, opts);
export const getSession = (id, opts) => call("GET", `/sessions/${encodeURIComponent(id)}`, undefined, opts);
export const sendTurn = (id, body, opts) => call("POST", `/sessions/${encodeURIComponent(id)}/turns`, body, opts);
export const appraise = (id, index, body, opts) =>
  call("POST", `/sessions/${encodeURIComponent(id)}/turns/${index}/appraisal`, body, opts);
export const endSession = (id, body, opts) => call("POST", `/sessions/${encodeURIComponent(id)}/end`, body, opts);
