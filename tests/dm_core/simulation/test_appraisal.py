"""Simulated appraisals: the cues fire on the right system acts; profiles, filters, flips and coverage."""

from __future__ import annotations

import json

import numpy as np
import pytest
from sim_helpers import goal_from_venue, none_act, offer_act

from dm_core.simulation import AgendaUser, AppraisalConfig, UserConfig, load_cues
from dm_core.simulation.appraisal import polarize, psi


@pytest.fixture
def setting(towninfo):
    venue = towninfo.db.venues[0]
    goal = goal_from_venue(towninfo, venue, ["area", "pricerange"], ["phone"])
    bad = next(v for v in towninfo.db.venues if v["type"] == venue["type"] and v["area"] != venue["area"])
    return venue, goal, bad


def _user(towninfo, goal, profile="average", seed=0, **appraisal):
    u = AgendaUser(towninfo, profile, np.random.default_rng(seed), UserConfig(appraisal=AppraisalConfig(**appraisal)))
    u.reset(goal)
    return u


def _say(u, act):
    """The rating of ``act`` and the cues that counted (fired, with a non-zero weight for this user)."""
    u.respond(act)
    rating = u.appraise(act)
    weights = {c.name: u.profile.cue_weights.get(c.name, c.weight) for c in u.cues}
    return rating, {k for k, v in u.last_cues.items() if v and weights[k]}


def test_offers_and_answers(towninfo, setting):
    venue, goal, bad = setting
    u = _user(towninfo, goal)
    assert _say(u, "hello()") == (0, set())
    assert _say(u, offer_act(bad, [])) == (-1, {"wrong_info"})
    assert _say(u, offer_act(venue, [])) == (1, {"good_offer"})
    assert _say(u, offer_act(venue, ["phone"])) == (1, {"gave_requested"})
    assert _say(u, "bye()") == (0, set())


def test_early_bye_and_wrong_values(towninfo, setting):
    venue, goal, _ = setting
    u = _user(towninfo, goal)
    u.respond("hello()")
    assert _say(u, offer_act({**venue, "phone": "000"}, ["phone"])) == (0, {"good_offer", "wrong_info"})
    assert _say(u, "inform(phone=000)") == (-1, {"wrong_info"})
    assert _say(u, "bye()") == (-1, {"early_bye"})


def test_saying_nothing_matches_when_something_does_is_wrong_info(towninfo, setting):
    _, goal, _ = setting
    u = _user(towninfo, goal)
    assert _say(u, none_act(goal.constraints)) == (-1, {"wrong_info"})


def test_redundant_requests_and_repetitions(towninfo, setting):
    venue, goal, _ = setting
    u = _user(towninfo, goal)
    assert _say(u, "request(area)") == (0, set())
    assert _say(u, f"confirm(area={venue['area']})") == (0, set())
    assert _say(u, "request(area)") == (-1, {"redundant_request"})
    assert _say(u, "request(area)") == (-1, {"redundant_request", "repetition"})
    assert _say(u, "request(food)") == (0, set())
    u.note_recognition(False)
    assert _say(u, "request(food)") == (0, set())
    assert _say(u, "repeat()") == (-1, {"repetition"})


def test_catching_a_misrecognised_value_is_positive(towninfo, setting):
    venue, goal, _ = setting
    other = "north" if venue["area"] != "north" else "south"
    u = _user(towninfo, goal)
    u.respond("request(area)")
    assert _say(u, f"confirm(area={other})") == (1, {"caught_error"})
    assert _say(u, f"confreq(area={venue['area']},pricerange)") == (0, set())


def test_the_impatient_user_dislikes_confirmations_and_long_dialogues(towninfo, setting):
    venue, goal, _ = setting
    other = "north" if venue["area"] != "north" else "south"
    avg, imp = _user(towninfo, goal), _user(towninfo, goal, "impatient")
    for u in (avg, imp):
        u.respond("request(area)")
    right = f"confirm(area={venue['area']})"
    assert _say(avg, right) == (0, set()) and _say(imp, right) == (-1, {"explicit_confirm"})
    avg, imp = _user(towninfo, goal), _user(towninfo, goal, "impatient")
    for u in (avg, imp):
        u.respond("request(area)")
    wrong = f"confirm(area={other})"
    assert _say(avg, wrong) == (1, {"caught_error"}) and _say(imp, wrong) == (1, {"caught_error"})
    for u in (avg, imp):
        while u.turn < u.profile.long_dialogue_after:
            u.respond("request(food)" if u.turn % 2 else "request(near)")
    assert _say(avg, "request(stars)")[0] == 0
    assert _say(imp, "request(hasparking)") == (-1, {"long_dialogue"})


@pytest.mark.parametrize("cues, good, bad", [("all", 1, -1), ("positive", 1, 0), ("negative", 0, -1)])
def test_positive_or_negative_cues_only(towninfo, setting, cues, good, bad):
    venue, goal, bad_venue = setting
    u = _user(towninfo, goal, cues=cues)
    assert _say(u, offer_act(bad_venue, []))[0] == bad
    assert _say(u, offer_act(venue, []))[0] == good


def test_flip_and_coverage_rates(towninfo, setting):
    venue, goal, _ = setting
    act = offer_act(venue, [])

    def ratings(**noise):
        u = _user(towninfo, goal, seed=3, **noise)
        out = []
        for _ in range(2000):
            u.reset(goal)
            u.respond(act)
            out.append(u.appraise(act))
        return np.array(out)

    flipped = ratings(p_flip=0.3)
    assert abs(np.mean(flipped == -1) - 0.3) < 0.04 and np.all(flipped != 0)
    sparse = ratings(coverage=0.25)
    assert abs(np.mean(sparse == 1) - 0.25) < 0.04 and np.all(sparse >= 0)


def test_the_noise_stream_does_not_depend_on_the_settings(towninfo, setting):
    venue, goal, _ = setting
    acts = ["hello()", "request(area)", offer_act(venue, []), offer_act(venue, ["phone"]), "bye()"]
    def replies(**noise):
        u = _user(towninfo, None, seed=8, **noise)
        out = []
        for _ in range(20):
            u.reset()
            for a in acts:
                out.append(u.respond(a))
                u.appraise(a)
        return out
    assert replies() == replies(p_flip=0.5, coverage=0.5)


def test_cue_table_and_score(tmp_path):
    cues = load_cues()
    names = {c.name for c in cues}
    assert {"good_offer", "wrong_info", "redundant_request", "early_bye", "repetition",
            "gave_requested", "caught_error"} <= names
    values = {"good_offer": 1.0, "repetition": 1.0}
    assert psi(values, cues) == pytest.approx(0.5)
    assert psi(values, cues, {"repetition": 2.0}) == pytest.approx(-1.0)
    assert psi(values, cues, polarity="negative") == pytest.approx(-0.5)
    assert [polarize(x) for x in (0.3, 0.0, -2.0)] == [1, 0, -1]
    bad = tmp_path / "cues.json"
    bad.write_text(json.dumps({"cues": [{"name": "no_such_cue", "polarity": "+", "weight": 1}]}))
    with pytest.raises(ValueError):
        load_cues(bad)
    with pytest.raises(ValueError):
        AppraisalConfig(cues="sideways")


def test_the_careful_user_wants_what_they_said_checked_before_an_offer(towninfo, setting):
    venue, goal, _ = setting
    avg, careful = _user(towninfo, goal), _user(towninfo, goal, "careful")
    for u in (avg, careful):
        u.respond("request(area)")
    assert _say(avg, offer_act(venue, [])) == (1, {"good_offer"})
    assert _say(careful, offer_act(venue, [])) == (0, {"good_offer", "unchecked_offer"})
    careful = _user(towninfo, goal, "careful")
    careful.respond("request(area)")
    for _ in range(len(goal.constraints)):  # confirm whatever was told and not yet grounded
        unchecked = sorted(careful.told - careful.grounded)
        if not unchecked:
            break
        check = "confirm(" + ",".join(f"{s}={goal.constraints[s]}" for s in unchecked) + ")"
        assert _say(careful, check) == (1, {"confirm_told"})
    assert careful.told <= careful.grounded
    assert _say(careful, offer_act(venue, [])) == (1, {"good_offer"})
