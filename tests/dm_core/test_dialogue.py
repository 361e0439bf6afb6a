import json

import numpy as np
import pytest

from dm_core import acts
from dm_core.dialogue import Dialogue, SystemTurn
from dm_core.domain import VenueDB
from dm_core.policy import ExpertPolicy, RandomPolicy
from dm_core.summary import SUMMARY_ACTIONS


def _run(domain, inputs, kind="text", policy=None, seed=0, **kw):
    dlg = Dialogue(domain, policy or ExpertPolicy(), rng=np.random.default_rng(seed), **kw)
    turns = [dlg.start()]
    for x in inputs:
        if turns[-1].ended:
            break
        turns.append(dlg.step(**{kind: x}))
    return dlg, turns


def _succeeded(domain, turns, constraints, requests):
    """A venue meeting the constraints was offered and each requested slot was told about it."""
    focus, told = None, {}
    for t in turns:
        for a in acts.parse(t.act):
            name = a.value_of("name")
            if a.type == "inform" and name and name != "none":
                if name != focus:
                    focus, told = name, {}
                told.update(dict(a.pairs()))
    venue = domain.db.by_name(focus) if focus else None
    return (venue is not None and VenueDB.matches(venue, constraints)
            and all(told.get(r) == venue.get(r) for r in requests))


def test_typed_towninfo_dialogue(towninfo):
    dlg, turns = _run(towninfo, ["I'm looking for a cheap chinese restaurant in the south",
                                 "what is the phone number", "thank you goodbye", "extra"])
    assert turns[0].index == 0 and turns[0].act == "hello()" and turns[0].text
    assert [t.index for t in turns] == list(range(len(turns)))
    goal = {"type": "restaurant", "food": "chinese", "pricerange": "cheap", "area": "south"}
    assert _succeeded(towninfo, turns, goal, ["phone"])
    phone = towninfo.db.query(goal)[0]["phone"]
    assert any(phone in t.text for t in turns)
    assert turns[-1].ended and turns[-1].ended_by == "user" and turns[-1].act == "bye()"
    assert all(t.mask[t.action_index] for t in turns[1:])


def test_typed_camrestaurants_dialogue(camrest):
    _, turns = _run(camrest, ["I want a restaurant serving chinese food", "in the centre", "cheap",
                              "what's the phone number and the address", "thank you bye"])
    assert _succeeded(camrest, turns, {"food": "chinese", "area": "centre", "pricerange": "cheap"}, ["phone", "addr"])
    assert turns[-1].ended_by == "user"


def _noisy_user(domain, goal, requests):
    """A scripted user that answers each system act from its goal with a two-entry N-best list."""
    asked = list(requests)

    def answer(system_act):
        out = []
        for a in acts.parse(system_act):
            name = a.value_of("name")
            if a.type == "inform" and name and name != "none":
                venue = domain.db.by_name(name)
                if not VenueDB.matches(venue, goal):
                    return [("negate()", 0.7), ("affirm()", 0.1)]
                told = [s for s, _ in a.pairs()]
                missing = [r for r in asked if r not in told]
                return [(f"request({missing[0]})", 0.8)] if missing else [("thankyou()|bye()", 0.9)]
            if a.type in ("confirm", "confreq"):
                right = all(goal.get(s, "dontcare") == v for s, v in a.pairs())
                out.append(("affirm()" if right else "negate()", 0.7))
            if a.type in ("request", "confreq") and a.bare_slots():
                slot = a.bare_slots()[0]
                value = goal.get(slot, "dontcare")
                wrong = next(v for v in domain.values(slot) if v != value)
                return [(f"inform({slot}={value})", 0.6), (f"inform({slot}={wrong})", 0.3)]
            if a.type == "select":
                slot = a.pairs()[0][0]
                return [(f"inform({slot}={goal.get(slot, 'dontcare')})", 0.7)]
        return out or [(f"inform(type={goal['type']})", 0.7), ("inform(type=hotel)", 0.2)]

    return answer


def test_user_act_nbest_dialogue_towninfo(towninfo):
    goal = {"type": "bar", "area": "west", "drinks": "beer"}
    user = _noisy_user(towninfo, goal, ["phone"])
    dlg = Dialogue(towninfo, ExpertPolicy(), rng=np.random.default_rng(0))
    turns = [dlg.start()]
    while not turns[-1].ended and len(turns) < 25:
        turns.append(dlg.step(acts=user(turns[-1].act)))
    assert _succeeded(towninfo, turns, goal, ["phone"])
    assert turns[-1].ended and len(turns) < 25


def test_asr_nbest_dialogue_camrestaurants(camrest):
    inputs = [
        [("i want an expensive restaurant in the north", 0.6), ("i want an expensive restaurant in the south", 0.3)],
        [("indian food", 0.7), ("italian food", 0.2)],
        [("yes", 0.8)],
        [("what is the phone number", 0.9)],
        [("thank you goodbye", 0.9)],
    ]
    _, turns = _run(camrest, inputs, kind="asr")
    assert any(t.user_nbest for t in turns[1:])
    assert sum(p for _, p in turns[1].user_nbest) <= 1 + 1e-9
    offers = [a for t in turns for a in acts.parse(t.act) if a.type == "inform" and a.value_of("name")]
    assert offers and offers[0].value_of("pricerange") == "expensive"


def test_split_form_and_its_checks(towninfo):
    dlg = Dialogue(towninfo, ExpertPolicy(), rng=np.random.default_rng(0))
    with pytest.raises(RuntimeError):
        dlg.observe(text="hello")
    dlg.start()
    with pytest.raises(ValueError):
        dlg.observe()
    with pytest.raises(ValueError):
        dlg.observe(text="hi", acts=[("hello()", 1.0)])
    with pytest.raises(ValueError):
        dlg.observe(acts=[("inform(food=", 0.5)])
    state, mask = dlg.observe(text="I want a restaurant")
    assert mask.shape == (len(SUMMARY_ACTIONS),) and state.turn == 1
    with pytest.raises(RuntimeError):
        dlg.observe(text="again")
    with pytest.raises(ValueError):
        dlg.respond("greet")
    turn = dlg.respond("request")
    assert turn.action == "request" and acts.parse(turn.act)[0].type == "request" and not turn.ended
    with pytest.raises(RuntimeError):
        dlg.respond("request")


def test_user_bye_leaves_only_bye(towninfo):
    dlg = Dialogue(towninfo, ExpertPolicy(), rng=np.random.default_rng(0))
    dlg.start()
    _, mask = dlg.observe(text="goodbye")
    assert mask.tolist() == [a == "bye" for a in SUMMARY_ACTIONS]
    turn = dlg.respond("bye")
    assert turn.ended and turn.ended_by == "user" and turn.act == "bye()"
    with pytest.raises(RuntimeError):
        dlg.step(text="hello?")


def test_system_bye_and_turn_limit(towninfo):
    dlg = Dialogue(towninfo, ExpertPolicy(), rng=np.random.default_rng(0))
    dlg.start()
    dlg.observe(text="a restaurant please")
    with pytest.raises(ValueError, match="not allowed"):
        dlg.respond("bye")  # nothing offered yet
    dlg.respond("offer")
    dlg.observe(text="what is the phone number")
    with pytest.raises(ValueError, match="not allowed"):
        dlg.respond("bye")  # the phone is owed
    dlg.respond("inform")
    dlg.observe(text="thanks")
    with pytest.raises(ValueError, match="not allowed"):
        dlg.respond("bye")  # a thank-you alone is not the end: anything else?
    dlg.respond("reqmore")
    dlg.observe(text="no thank you")
    assert dlg.respond("bye").ended_by == "system"
    _, turns = _run(towninfo, ["hmm"] * 10, max_turns=4)
    assert len(turns) == 5 and turns[-1].ended_by == "limit" and not turns[-2].ended


def test_turns_are_json_safe_and_round_trip(towninfo):
    _, turns = _run(towninfo, ["a cheap restaurant", "chinese"])
    for t in turns:
        d = json.loads(json.dumps(t.to_dict()))
        back = SystemTurn.from_dict(d)
        assert back.act == t.act and back.state == t.state
        assert np.array_equal(back.mask, t.mask) and np.allclose(back.features, t.features)
    d = turns[-1].to_dict()
    assert len(d["features"]) == len(turns[-1].features) and d["belief"][0]["prob"] > 0


@pytest.mark.parametrize("policy", [ExpertPolicy(), RandomPolicy()])
def test_restore_mid_dialogue_gives_the_same_next_turn(towninfo, policy):
    lines = ["I need a hotel", "in the north", "expensive please", "what is the address", "bye"]
    for seed in range(100):  # a random policy may say bye early; take the first seed that runs on
        _, turns = _run(towninfo, lines[:4], policy=policy, seed=seed)
        if not any(t.ended for t in turns):
            break
    dlg, _ = _run(towninfo, lines[:2], policy=policy, seed=seed)
    saved = json.loads(json.dumps(dlg.to_dict()))
    rest = [dlg.step(text=x) for x in lines[2:4]]
    restored = Dialogue.from_dict(saved, towninfo, policy)
    again = [restored.step(text=x) for x in lines[2:4]]
    assert [t.to_dict() for t in again] == [t.to_dict() for t in rest]
    with pytest.raises(ValueError):
        Dialogue.from_dict(dict(saved, domain="camrestaurants"), towninfo, policy)


def test_the_bye_rule_shapes_the_mask_and_survives_a_restore(towninfo):
    strict, _ = _run(towninfo, ["I need a hotel"], policy=ExpertPolicy())
    loose, _ = _run(towninfo, ["I need a hotel"], policy=ExpertPolicy(), bye_rule="always")
    bye = SUMMARY_ACTIONS.index("bye")
    assert not strict.last_turn.mask[bye] and loose.last_turn.mask[bye]
    restored = Dialogue.from_dict(json.loads(json.dumps(loose.to_dict())), towninfo, ExpertPolicy())
    assert restored.bye_rule == "always"
    with pytest.raises(ValueError, match="bye rule"):
        Dialogue(towninfo, ExpertPolicy(), bye_rule="sometimes")


def _ints(x):
    if isinstance(x, dict):
        return [i for v in x.values() for i in _ints(v)]
    if isinstance(x, list):
        return [i for v in x for i in _ints(v)]
    return [x] if isinstance(x, int) and not isinstance(x, bool) else []


def test_the_state_holds_no_integer_a_json_reader_would_round(towninfo):
    """The generator's 128-bit state travels as strings: JavaScript and orjson keep integers up to 2**53 / 2**64."""
    dlg, _ = _run(towninfo, ["I need a hotel", "in the north"], policy=RandomPolicy(), seed=3)
    d = dlg.to_dict()
    assert all(abs(i) < 2 ** 53 for i in _ints(d))
    restored = Dialogue.from_dict(json.loads(json.dumps(d)), towninfo, RandomPolicy())
    assert restored.rng.random() == dlg.rng.random()


def test_a_state_stored_with_the_plain_integer_generator_state_still_restores(towninfo):
    dlg, _ = _run(towninfo, ["I need a hotel"], policy=RandomPolicy(), seed=4)
    old = dict(dlg.to_dict(), rng=dlg.rng.bit_generator.state)
    restored = Dialogue.from_dict(json.loads(json.dumps(old)), towninfo, RandomPolicy())
    assert restored.rng.random() == dlg.rng.random()


def test_thanks_mid_dialogue_does_not_end_it(camrest):
    """A user who thanks after each inform (PyDial's habit) still gets every slot it asks for."""
    goal = {"food": "chinese", "area": "centre", "pricerange": "cheap"}
    asked = ["addr", "phone", "postcode"]
    dlg = Dialogue(camrest, ExpertPolicy(), rng=np.random.default_rng(0))
    turns, told = [dlg.start()], {}
    user = "inform(food=chinese,area=centre,pricerange=cheap)"
    while not turns[-1].ended and len(turns) < 20:
        turns.append(dlg.step(acts=[(user, 1.0)]))
        informs = [a for a in acts.parse(turns[-1].act) if a.type == "inform" and a.value_of("name")]
        for a in informs:
            told.update(dict(a.pairs()))
        missing = [r for r in asked if r not in told]
        if informs:
            user = "thankyou()"
        elif "name" in told:
            user = f"request({missing[0]})" if missing else "bye()"
    offered = camrest.db.by_name(told["name"])
    assert VenueDB.matches(offered, goal) and all(r in told for r in asked)
    assert turns[-1].ended_by == "user"


def test_repeated_system_acts_are_counted_in_the_state(towninfo):
    dlg = Dialogue(towninfo, ExpertPolicy(), rng=np.random.default_rng(0))
    dlg.start()
    dlg.observe(text="a restaurant please")
    dlg.respond("request")
    repeats = []
    for _ in range(3):
        state, _ = dlg.observe(text="hmm")
        repeats.append(state.repeats)
        dlg.respond("request")
    assert repeats == [0, 1, 2]
    back = Dialogue.from_dict(json.loads(json.dumps(dlg.to_dict())), towninfo, ExpertPolicy())
    assert back.observe(text="hmm")[0].repeats == 3
    dlg.observe(text="hmm")
    dlg.respond("confirm")
    assert dlg.observe(text="hmm")[0].repeats == 0


def test_something_else_after_the_only_match_is_told_there_is_no_other(towninfo):
    goal = {"type": "restaurant", "food": "chinese", "pricerange": "cheap", "area": "south"}
    (only,) = towninfo.db.query(goal)
    dlg, turns = _run(towninfo, ["I'm looking for a cheap chinese restaurant in the south", "something else"])
    assert only["name"] in turns[1].act
    # the act names the only match again (not name=none, "nothing matches"); the words say it is the only one
    assert f"name={only['name']}" in turns[2].act and "name=none" not in turns[2].act
    text = turns[2].text.lower()
    assert only["name"].lower() in text and "only" in text


def test_pydial_set_closes_on_a_goodbye_its_method_does_not_see(camrest):
    """The user's goodbye (bye mass >= 0.5 over the N-best) leaves bye alone in the mask whatever the set's own
    rule says; on pydial, whose bye needs the top hypothesis's method to be 'finished', that bye must still
    close the dialogue rather than raise (it did: a study crashed on such a turn)."""
    from dm_core.summary import get_action_set

    policy = RandomPolicy(get_action_set("pydial", camrest))
    dlg = Dialogue(camrest, policy, rng=np.random.default_rng(0))
    dlg.start()
    dlg.step(acts=[("inform(food=chinese)", 1.0)])
    turn = dlg.step(acts=[("reqalts()", 0.45), ("bye()", 0.3), ("thankyou()|bye()", 0.25)])
    assert turn.ended and turn.ended_by == "user"
    assert turn.action == "bye" and turn.act == "bye()"


def test_the_cached_signature_check_answers_as_inspect_does():
    from dm_core.dialogue import _accepts_context, _signature_has
    from dm_core.nlg import NLG
    from dm_core.nlu import Parser

    class Plain:
        def parse(self, text):
            return [(text, 1.0)]

    def free(text, context=None):
        return []

    cases = [(Parser.parse, "context"), (Plain().parse, "context"), (free, "context"), (NLG.render, "offered"),
             (Plain.parse, "offered"), (print, "context"), (len, "context"), (None, "context"),
             (lambda context: 0, "context")]
    for fn, name in cases:
        assert _accepts_context(fn, name) == _signature_has(fn, name)
        assert _accepts_context(fn, name) == _signature_has(fn, name)  # the second answer comes from the cache


def test_a_question_about_the_offered_venue_is_answered_not_offered_again(camrest):
    dlg = Dialogue(camrest, ExpertPolicy(), rng=np.random.default_rng(0), explore=False)
    dlg.start()
    offer = dlg.step(text="I want a cheap italian restaurant in the centre")
    assert acts.parse(offer.act)[0].value_of("name") == "pizza hut city centre"
    for question in ("what food does it serve?", "is pizza hut city centre cheap?"):
        turn = dlg.step(text=question)
        assert acts.parse(turn.act)[0].value_of("name") == "pizza hut city centre", turn.act
        assert "Pizza Hut City Centre" in turn.text
        assert not any(w in turn.text.lower() for w in ("how about", "i can recommend", "would suit you")), turn.text


def test_a_question_about_a_venue_never_offered_is_answered(camrest):
    dlg = Dialogue(camrest, ExpertPolicy(), rng=np.random.default_rng(1), explore=False)
    dlg.start()
    dlg.step(text="I want an italian restaurant")
    turn = dlg.step(text="is prezzo cheap?")
    assert turn.act == "inform(name=prezzo,pricerange=moderate)"
    assert "Prezzo" in turn.text and not turn.text.startswith(("How about", "I can recommend")), turn.text
    assert "would suit you" not in turn.text
