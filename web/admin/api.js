// The admin side of the REST API: Bearer token from sessionStorage, errors as ApiError with the API's message.

const TOKEN_KEY = "socialdm.adminToken";

export class ApiError extends Error {
  constructor(status, code, message) {
    super(message);
    this.status = status;
    this.code = code;
  }
}

export const token = {
  get: () => sessionStorage.getItem(TOKEN_KEY),
  set: (t) => sessionStorage.setItem(TOKEN_KEY, t),
  clear: () => sessionStorage.removeItem(TOKEN_KEY),
};

function url(path, params) {
  const q = new URLSearchParams();
  for (const [k, v] of Object.entries(params || {})) if (v !== undefined && v !== null && v !== "") q.set(k, v);
  const qs = q.toString();
  return `/api/v1/admin${path}${qs ? "?" + qs : ""}`;
}

async function request(method, path, { params, body } = {}) {
  const headers = { Authorization: `Bearer ${token.get() || ""}` };
  if (body !== undefined) headers["Content-Type"] = "application/json";
  let res;
  try {
    res = await fetch(url(path, params), { method, headers, body: body === undefined ? undefined : JSON.stringify(body) });
  } catch {
    throw new ApiError(0, "network", "Could not reach the server.");
  }
  if (!res.ok) {
    let message = `The server answered ${res.status}.`;
    let code = `http_${res.status}`;
    try {
      const e = (await res.json()).error;
      if (e?.message) message = e.message;
      if (e?.code) code = e.code;
    } catch { /* not JSON */ }
    throw new ApiError(res.status, code, message);
  }
  return res;
}

export const get = async (path, params) => (await request("GET", path, { params })).json();
export const post = async (path, body = {}) => {
  const res = await request("POST", path, { body });
  const text = await res.text();
  return text ? JSON.parse(text) : null;
};

/** Fetch an export with the token and hand it to the browser as a file download. */
export async function download(path, params, fallbackName) {
  const res = await request("GET", path, { params });
  const blob = await res.blob();
  const cd = res.headers.get("Content-Disposition") || "";
  const m = /filename\*?=(?:UTF-8'')?"?([^";]+)"?/i.exec(cd);
  const name = m ? decodeURIComponent(m[1]) : fallbackName;
  const a = document.createElement("a");
  a.href = URL.createObjectURL(blob);
  a.download = name;
  document.body.append(a);
  a.click();
  a.remove();
  setTimeout(() => URL.revokeObjectURL(a.href), 30000);
  return { name, size: blob.size };
}
