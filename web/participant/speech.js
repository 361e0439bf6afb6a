// Browser speech: recognition (N-best with confidences, interim results) and an optional spoken voice.

const Recognition = globalThis.SpeechRecognition || globalThis.webkitSpeechRecognition;

export const canRecognise = typeof Recognition === "function";
export const canSpeak = typeof globalThis.speechSynthesis?.speak === "function" &&
  typeof globalThis.SpeechSynthesisUtterance === "function";

const ERRORS = {
  "not-allowed": "Microphone access was refused. You can allow it in the browser's site settings, or type instead.",
  "service-not-allowed": "Speech recognition is not available in this browser. Please type instead.",
  "no-speech": "No speech was heard. Press the microphone and try again, or type instead.",
  "audio-capture": "No microphone was found. Please type instead.",
  network: "Speech recognition needs a network connection that is not available. Please type instead.",
  "language-not-supported": "Speech recognition does not support this language here. Please type instead.",
};

/** Turn a final SpeechRecognitionResult into [{transcript, confidence}], best first, without blanks or repeats. */
export function toNbest(result, max = 10) {
  const seen = new Set();
  const out = [];
  for (let i = 0; i < result.length && out.length < max; i++) {
    const transcript = String(result[i].transcript ?? "").trim();
    if (!transcript || seen.has(transcript.toLowerCase())) continue;
    seen.add(transcript.toLowerCase());
    let c = Number(result[i].confidence);
    if (!Number.isFinite(c)) c = 0;
    out.push({ transcript, confidence: Math.min(1, Math.max(0, c)) });
  }
  return out;
}

/**
 * One utterance at a time. Callbacks: onStart(), onInterim(text), onFinal(nbest), onError(message), onEnd().
 */
export class Listener {
  constructor({ lang = "en-GB", maxAlternatives = 5, maxNbest = 10, ...callbacks }) {
    this.cb = callbacks;
    this.maxNbest = maxNbest;
    this.active = false;
    if (!canRecognise) return;
    const r = new Recognition();
    r.lang = lang;
    r.interimResults = true;
    r.continuous = false;
    r.maxAlternatives = Math.max(3, maxAlternatives);
    r.onstart = () => this.cb.onStart?.();
    r.onaudiostart = () => this.cb.onStart?.();
    r.onresult = (e) => {
      let interim = "";
      for (let i = e.resultIndex ?? 0; i < e.results.length; i++) {
        const res = e.results[i];
        if (res.isFinal) {
          const nbest = toNbest(res, this.maxNbest);
          if (nbest.length) this.final = nbest;
        } else if (res.length) {
          interim += res[0].transcript;
        }
      }
      if (interim) this.cb.onInterim?.(interim);
    };
    r.onerror = (e) => {
      if (e.error === "aborted") return;
      this.cb.onError?.(ERRORS[e.error] || `Speech recognition failed (${e.error}). Please type instead.`);
    };
    r.onend = () => {
      this.active = false;
      const nbest = this.final;
      this.final = null;
      this.cb.onEnd?.();
      if (nbest) this.cb.onFinal?.(nbest);
    };
    this.rec = r;
  }

  start() {
    if (!this.rec || this.active) return;
    this.final = null;
    this.active = true;
    try {
      this.rec.start();
    } catch (err) {
      this.active = false;
      this.cb.onError?.("Speech recognition could not start. Please try again or type instead.");
    }
  }

  stop() {
    if (this.rec && this.active) this.rec.stop();
  }
}

/** Speak the system's words when the voice is on; stop() cuts it short (the participant is talking). */
export class Voice {
  constructor(lang = "en-GB") {
    this.lang = lang;
    this.on = false;
  }

  say(text) {
    if (!canSpeak || !this.on || !text) return;
    speechSynthesis.cancel();
    const u = new SpeechSynthesisUtterance(text);
    u.lang = this.lang;
    speechSynthesis.speak(u);
  }

  stop() {
    if (canSpeak) speechSynthesis.cancel();
  }
}
