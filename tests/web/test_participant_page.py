"""The participant's page in a real browser against the real server: consent, typed and spoken dialogues."""

from __future__ import annotations

import json
import re

from playwright.sync_api import expect

from browser_helpers import ScriptedUser, screenshots

MAX_USER_TURNS = 14
CODE = re.compile(r"\S{4,}")

FAKE_SPEECH = """
(() => {
  const state = { queue: [], pending: null, starts: 0 };
  class FakeRecognition {
    constructor() { this.lang = ""; this.interimResults = false; this.maxAlternatives = 1; this.continuous = false; }
    start() {
      state.starts += 1;
      state.maxAlternatives = this.maxAlternatives;
      state.interimResults = this.interimResults;
      const alts = state.queue.shift();
      setTimeout(() => {
        this.onstart && this.onstart({});
        this.onaudiostart && this.onaudiostart({});
        if (!alts) {
          this.onerror && this.onerror({ error: "no-speech" });
          this.onend && this.onend({});
          return;
        }
        const words = alts[0][0].split(" ");
        const interim = Object.assign([{ transcript: words.slice(0, 2).join(" "), confidence: 0 }], { isFinal: false });
        this.onresult && this.onresult({ resultIndex: 0, results: [interim] });
        state.pending = () => {
          const fin = Object.assign(alts.slice(0, this.maxAlternatives).map(([t, c]) => ({ transcript: t, confidence: c })), { isFinal: true });
          this.onresult && this.onresult({ resultIndex: 0, results: [fin] });
          this.onend && this.onend({});
        };
      }, 10);
    }
    stop() { if (state.pending) this.finish(); }
    abort() {}
  }
  state.finish = () => { const f = state.pending; state.pending = null; if (f) f(); return Boolean(f); };
  window.__speech = state;
  window.SpeechRecognition = FakeRecognition;
  window.webkitSpeechRecognition = FakeRecognition;
  const tts = { spoken: [], cancels: 0 };
  window.__tts = tts;
  Object.defineProperty(window, "speechSynthesis", { configurable: true, value: {
    speak: (u) => tts.spoken.push(u.text), cancel: () => { tts.cancels += 1; }, speaking: false,
  } });
})();
"""

NO_SPEECH = """
delete window.SpeechRecognition; delete window.webkitSpeechRecognition;
Object.defineProperty(window, "SpeechRecognition", { value: undefined, configurable: true });
Object.defineProperty(window, "webkitSpeechRecognition", { value: undefined, configurable: true });
"""


def watch_errors(page) -> list[str]:
    errors: list[str] = []
    page.on("pageerror", lambda e: errors.append(str(e)))
    page.set_default_timeout(20000)
    return errors


def session_id(page) -> str:
    return json.loads(page.evaluate("localStorage.getItem('socialdm.session')"))["session_id"]


def give_consent(page, base: str, shots, scenario: str, api) -> dict:
    """Open the page, check the consent text against the trial, agree; return the stored session."""
    trial = api.get("/trial").json()
    page.goto(f"{base}/?scenario_id={scenario}&condition=expert")
    agree = page.get_by_role("button", name="I agree", exact=True)
    expect(agree).to_be_visible()
    first_line = trial["consent"]["text"].split("\n")[0].strip()[:40]
    expect(page.locator("#consent-text")).to_contain_text(first_line)
    if shots:
        screenshots(page, shots, "consent")
    with page.expect_request(lambda r: r.url.endswith("/api/v1/sessions") and r.method == "POST") as req:
        agree.click()
    assert req.value.post_data_json["consent_version"] == str(trial["consent"]["version"])
    expect(page.get_by_role("button", name="Start the conversation")).to_be_visible()
    info = api.get(f"/sessions/{session_id(page)}").json()
    expect(page.locator("#task .goal")).to_have_text(info["scenario"]["goal_text"])
    if shots:
        screenshots(page, shots, "task")
    page.get_by_role("button", name="Start the conversation").click()
    expect(page.locator("#log .msg.system")).to_have_count(1)
    return info


def system_messages(page):
    return page.locator("#log .msg.system")


def say_typed(page, text: str) -> dict:
    box = page.get_by_label("Your message")
    box.fill(text)
    with page.expect_response(lambda r: r.url.endswith("/turns") and r.request.method == "POST") as resp:
        box.press("Enter")
    assert resp.value.ok, resp.value.text()
    return resp.value.json()


def rate(page, index: int, label: str) -> None:
    msg = page.locator(f"#log .msg.system[data-index='{index}']")
    with page.expect_response(lambda r: r.url.endswith(f"/turns/{index}/appraisal")) as resp:
        msg.get_by_role("button", name=label, exact=True).click()
    assert resp.value.ok, resp.value.text()
    expect(msg.get_by_role("button", name=label, exact=True)).to_have_attribute("aria-pressed", "true")


def finish_questionnaire(page, shots, *, success: bool, rating: int) -> str:
    expect(page.get_by_role("heading", name="A few last questions")).to_be_visible()
    if shots:
        screenshots(page, shots, "questions")
    page.get_by_label("Yes" if success else "No", exact=True).check()
    page.get_by_label(str(rating), exact=True).check()
    page.get_by_label("Anything you would like to tell us? (optional)").fill("The guide was clear.")
    with page.expect_response(lambda r: r.url.endswith("/end")) as resp:
        page.get_by_role("button", name="Submit").click()
    assert resp.value.ok, resp.value.text()
    code = resp.value.json()["completion_code"]
    expect(page.locator("#code")).to_have_text(code)
    if shots:
        screenshots(page, shots, "thanks")
    return code


def test_typed_dialogue_with_ratings_reload_and_questionnaire(page, live_server, api, admin_api, tmp_path):
    info = give_consent(page, live_server, tmp_path, "s1", api)
    sid = info["session_id"]
    user = ScriptedUser(info["scenario"]["constraints"], info["scenario"]["requests"])
    expected_ratings: dict[int, int] = {}

    reply = say_typed(page, user.first())
    rate(page, reply["index"], "Thumbs up")
    rate(page, reply["index"], "Thumbs down")
    changed = reply["index"]
    expected_ratings[changed] = -1
    expect(page.locator(f"#log .msg.system[data-index='{changed}']").get_by_role("button", name="Thumbs up")).to_have_attribute("aria-pressed", "false")
    screenshots(page, tmp_path, "chat")

    turns = 1
    offered = False
    while not reply["ended"] and turns < MAX_USER_TURNS:
        previous = reply["index"]
        reply = say_typed(page, user.reply(reply["act"]))
        turns += 1
        offered = offered or "inform(name=" in reply["act"] and "name=none" not in reply["act"]
        prev_msg = page.locator(f"#log .msg.system[data-index='{previous}']")
        expect(prev_msg.get_by_role("button", name="Thumbs up")).to_be_disabled()
        if not reply["ended"]:
            rate(page, reply["index"], "Thumbs up")
            expected_ratings[reply["index"]] = 1
        if turns == 2:
            texts = page.locator("#log .msg .text").all_inner_texts()
            page.reload()
            expect(page.locator("#log .msg .text")).to_have_count(len(texts))
            assert page.locator("#log .msg .text").all_inner_texts() == texts
            restored = page.locator(f"#log .msg.system[data-index='{reply['index']}']")
            expect(restored.get_by_role("button", name="Thumbs up")).to_have_attribute("aria-pressed", "true")
            expect(restored.get_by_role("button", name="Thumbs up")).to_be_enabled()
            expect(page.locator(f"#log .msg.system[data-index='{changed}']").get_by_role("button", name="Thumbs down")).to_have_attribute("aria-pressed", "true")

    assert offered, "the system never offered a venue"
    assert reply["ended"] or user.said_bye
    if reply["ended"]:
        page.get_by_role("button", name="Continue to the last questions").click()
    else:
        page.get_by_role("button", name="I'm done", exact=True).click()
    with page.expect_response(lambda r: r.url.endswith("/end")) as end:
        code = finish_questionnaire(page, tmp_path, success=True, rating=4)
    assert end.value.json()["success"] is True, "the scenario was not completed"

    stored = api.get(f"/sessions/{sid}").json()
    assert stored["answered"] and stored["ended"]
    assert stored["completion_code"] == code
    assert len([t for t in stored["turns"] if t["user"]]) == turns
    for t in stored["turns"]:
        if t["index"] in expected_ratings:
            assert t["appraisal"] == expected_ratings[t["index"]], t
    log = admin_api.get(f"/sessions/{sid}").json()
    clicks = next(t for t in log["turns"] if t["index"] == changed)["appraisals"]
    assert [c["value"] for c in clicks] == [1, -1]
    assert not any(c["late"] for c in clicks)
    assert [t.get("user_text") for t in log["turns"] if t.get("user_text")][0] == user.first()


def test_failed_send_is_retried_with_the_same_turn_id(page, live_server, api):
    info = give_consent(page, live_server, None, "s1", api)
    bodies: list[dict] = []

    def flaky(route, request):
        bodies.append(request.post_data_json)
        if len(bodies) == 1:
            route.abort("connectionreset")
        else:
            route.continue_()

    page.route("**/api/v1/sessions/*/turns", flaky)
    box = page.get_by_label("Your message")
    box.fill("I'm looking for a cheap chinese restaurant")
    with page.expect_response(lambda r: r.url.endswith("/turns") and r.request.method == "POST") as resp:
        box.press("Enter")
        expect(page.get_by_role("button", name="Send")).to_be_disabled()
    assert resp.value.ok
    assert len(bodies) == 2 and bodies[0]["turn_id"] == bodies[1]["turn_id"]
    expect(system_messages(page)).to_have_count(2)
    expect(page.get_by_role("button", name="Send")).to_be_enabled()
    stored = api.get(f"/sessions/{info['session_id']}").json()
    assert [t["user"]["text"] for t in stored["turns"] if t["user"]] == ["I'm looking for a cheap chinese restaurant"]


def test_ended_session_says_so_and_offers_a_new_one(page, live_server, api):
    info = give_consent(page, live_server, None, "s1", api)
    assert api.post(f"/sessions/{info['session_id']}/end", json={"task_success": False, "rating": 2}).status_code == 200
    box = page.get_by_label("Your message")
    box.fill("hello")
    box.press("Enter")
    expect(page.get_by_role("heading", name="This conversation is over")).to_be_visible()
    code = api.get(f"/sessions/{info['session_id']}").json()["completion_code"]
    expect(page.locator("#over-text")).to_contain_text(code)
    page.get_by_role("button", name="Start a new conversation").click()
    expect(page.get_by_role("button", name="I agree")).to_be_visible()
    assert page.evaluate("localStorage.getItem('socialdm.session')") is None


def test_spoken_dialogue_sends_the_nbest(context, live_server, api, admin_api, tmp_path):
    context.add_init_script(FAKE_SPEECH)
    page = context.new_page()
    errors = watch_errors(page)
    info = give_consent(page, live_server, None, "s2", api)
    sid = info["session_id"]
    user = ScriptedUser(info["scenario"]["constraints"], info["scenario"]["requests"])
    mic = page.get_by_role("button", name="Speak")
    expect(mic).to_be_visible()
    page.get_by_label("Read the replies aloud").check()

    sent: list[list[tuple[str, float]]] = []

    def speak(words: str) -> dict:
        alts = [(words, 0.82), (f"{words} then", 0.11), (f"uh {words}", 0.04)]
        page.evaluate("a => window.__speech.queue.push(a)", [list(a) for a in alts])
        cancels = page.evaluate("window.__tts.cancels")
        page.get_by_role("button", name="Speak").click()
        expect(page.get_by_label("Your message")).to_have_value(" ".join(words.split(" ")[:2]))
        expect(page.get_by_role("button", name="Stop listening")).to_have_attribute("aria-pressed", "true")
        assert page.evaluate("window.__tts.cancels") > cancels
        with page.expect_response(lambda r: r.url.endswith("/turns") and r.request.method == "POST") as resp:
            assert page.evaluate("window.__speech.finish()")
        assert resp.value.ok, resp.value.text()
        body = resp.value.request.post_data_json
        assert [(h["transcript"], h["confidence"]) for h in body["nbest"]] == alts and "text" not in body
        sent.append(alts)
        return resp.value.json()

    reply = speak(user.first())
    assert page.evaluate("window.__speech.maxAlternatives") >= 3
    assert page.evaluate("window.__speech.interimResults") is True
    expect(page.locator("#log .msg.user .who").first).to_have_text("You (spoken)")
    rate(page, reply["index"], "Thumbs up")
    for _ in range(3):
        if reply["ended"]:
            break
        reply = speak(user.reply(reply["act"]))
    assert reply["text"] in page.evaluate("window.__tts.spoken")
    screenshots(page, tmp_path, "chat-spoken")

    log = admin_api.get(f"/sessions/{sid}").json()
    logged = [t["user_nbest"] for t in log["turns"] if t.get("user_nbest")]
    assert len(logged) == len(sent)
    for got, alts in zip(logged, sent):
        pairs = [(h["transcript"], h["confidence"]) if isinstance(h, dict) else (h[0], h[1]) for h in got]
        assert [p[0] for p in pairs] == [a[0] for a in alts]
        assert [round(p[1], 4) for p in pairs] == [a[1] for a in alts]

    if not reply["ended"]:
        page.get_by_role("button", name="I'm done", exact=True).click()
    else:
        page.get_by_role("button", name="Continue to the last questions").click()
    code = finish_questionnaire(page, None, success=False, rating=3)
    assert api.get(f"/sessions/{sid}").json()["completion_code"] == code
    assert not errors
    page.close()


def test_microphone_hidden_without_speech_recognition(context, live_server, api):
    context.add_init_script(NO_SPEECH)
    page = context.new_page()
    errors = watch_errors(page)
    give_consent(page, live_server, None, "s1", api)
    expect(page.get_by_role("button", name="Send")).to_be_visible()
    expect(page.locator("#mic")).to_be_hidden()
    assert not errors
    page.close()


def test_keyboard_only_rating_and_sending(page, live_server, api):
    give_consent(page, live_server, None, "s1", api)
    box = page.get_by_label("Your message")
    expect(box).to_be_focused()
    page.keyboard.type("I'm looking for a cheap chinese restaurant")
    with page.expect_response(lambda r: r.url.endswith("/turns")):
        page.keyboard.press("Enter")
    expect(system_messages(page)).to_have_count(2)  # the reply is on the page before we rate it
    last = system_messages(page).last
    expect(last.get_by_role("button", name="Thumbs up")).to_be_enabled()
    last.get_by_role("button", name="Thumbs up").focus()
    with page.expect_response(lambda r: r.url.endswith("/appraisal")):
        page.keyboard.press("Enter")
    expect(last.get_by_role("button", name="Thumbs up")).to_have_attribute("aria-pressed", "true")
    page.keyboard.press("Tab")
    expect(last.get_by_role("button", name="Thumbs down")).to_be_focused()
    with page.expect_response(lambda r: r.url.endswith("/appraisal")):
        page.keyboard.press("Space")
    expect(last.get_by_role("button", name="Thumbs down")).to_have_attribute("aria-pressed", "true")
    expect(last.get_by_role("button", name="Thumbs up")).to_have_attribute("aria-pressed", "false")


def test_expired_session_is_explained_in_words(page, live_server, api):
    give_consent(page, live_server, None, "s1", api)
    message = "This session expired after 10 minutes without activity."
    page.route("**/api/v1/sessions/*/turns", lambda route: route.fulfill(
        status=410, content_type="application/json", body=json.dumps({"error": {"code": "expired", "message": message}})))
    box = page.get_by_label("Your message")
    box.fill("hello")
    box.press("Enter")
    expect(page.locator("#over-text")).to_contain_text(message)
    expect(page.get_by_role("button", name="Start a new conversation")).to_be_visible()


def test_rejected_turn_shows_the_api_message_and_keeps_the_text(page, live_server, api):
    give_consent(page, live_server, None, "s1", api)
    message = "The text is longer than 500 characters."
    page.route("**/api/v1/sessions/*/turns", lambda route: route.fulfill(
        status=413, content_type="application/json", body=json.dumps({"error": {"code": "too_large", "message": message}})))
    box = page.get_by_label("Your message")
    box.fill("a cheap restaurant")
    box.press("Enter")
    expect(page.get_by_role("alert")).to_have_text(message)
    expect(box).to_have_value("a cheap restaurant")
    expect(page.locator("#log .msg.user")).to_have_count(0)


def test_long_text_is_never_cut_and_the_limit_is_said(page, live_server, api, admin_api):
    give_consent(page, live_server, None, "s1", api)
    limit = api.get("/trial").json()["limits"]["max_text_chars"]
    box, counter, send = page.get_by_label("Your message"), page.locator("#counter"), page.locator("#send")
    box.fill("a cheap restaurant")
    expect(counter).to_be_hidden()
    box.fill("x" * (limit - 20))
    expect(counter).to_be_visible()
    expect(counter).to_have_text(f"{limit - 20} / {limit} characters")
    pasted = ("I would like a cheap chinese restaurant please " * 20)[: limit + 60]
    box.fill(pasted)
    expect(box).to_have_value(pasted)
    expect(counter).to_contain_text(f"{limit + 60} / {limit}")
    expect(counter).to_contain_text("over the limit")
    expect(send).to_be_disabled()
    box.press("Enter")
    expect(page.locator("#log .msg.user")).to_have_count(0)
    sid = session_id(page)
    assert len(admin_api.get(f"/sessions/{sid}").json()["turns"]) == 1
    box.fill(pasted[:limit])
    expect(counter).to_contain_text("you have reached the limit")
    expect(send).to_be_enabled()
    box.press("Enter")
    expect(page.locator("#log .msg.system")).to_have_count(2)
    assert admin_api.get(f"/sessions/{sid}").json()["turns"][1]["user_text"] == pasted[:limit].strip()


def test_a_crowd_platforms_id_in_the_address_is_stored_as_its_pseudonym(page, live_server, api, admin_api):
    consent = str(api.get("/trial").json()["consent"]["version"])
    for name, value in (("PROLIFIC_PID", "5f1e2d3c4b5a697887766554"), ("participant_id", "lab-desk-07")):
        page.goto(f"{live_server}/?{name}={value}&scenario_id=s1&condition=expert")
        page.evaluate("localStorage.clear()")
        page.reload()
        with page.expect_response(lambda r: r.url.endswith("/api/v1/sessions") and r.request.method == "POST") as resp:
            page.get_by_role("button", name="I agree", exact=True).click()
        assert resp.value.request.post_data_json["participant_id"] == value
        stored = admin_api.get(f"/sessions/{resp.value.json()['session_id']}").json()["participant"]
        again = api.post("/sessions", json={"consent_version": consent, "participant_id": value}).json()
        assert stored == again["participant_id"] and stored.startswith("p-") and value not in stored


def test_the_thanks_page_links_to_the_completion_address_with_the_code(page, live_server, api):
    give_consent(page, live_server, None, "s1", api)
    page.get_by_role("button", name="I'm done").click()
    code = finish_questionnaire(page, None, success=False, rating=3)
    link = page.get_by_role("link", name="Finish the study")
    expect(link).to_be_visible()
    template = api.get("/trial").json()["crowd"]["completion_url"]
    expect(link).to_have_attribute("href", template.replace("{code}", code))


def test_the_header_shows_the_neutral_title_whole_on_a_phone(page, live_server, api, admin_api):
    from browser_helpers import PHONE

    page.set_viewport_size(PHONE)
    title = api.get("/trial").json()["title"]
    page.goto(f"{live_server}/")
    brand = page.locator("#trial-name")
    expect(brand).to_have_text(title)
    box = brand.evaluate("e => ({sw: e.scrollWidth, cw: e.clientWidth, h: e.getBoundingClientRect().height,"
                         " line: parseFloat(getComputedStyle(e).lineHeight)})")
    assert box["sw"] <= box["cw"] and box["h"] > 1.5 * box["line"]
    assert page.evaluate("document.documentElement.scrollWidth") <= PHONE["width"]
    name = next(t["name"] for t in admin_api.get("/trials").json() if t["running"])
    assert name not in page.locator("body").inner_text() and name != title
