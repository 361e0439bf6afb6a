import itertools

import numpy as np
import pytest

from dm_core.policy import ExpertPolicy
from dm_core.summary import H_STATUSES, P_STATUSES, SUMMARY_ACTIONS, UACT_TYPES, SummaryState

ALL = np.ones(len(SUMMARY_ACTIONS), dtype=bool)


def _s(**kw):
    base = dict(top=0.9, second=0.05, last_uact="inform", p_status="group", h_status="supported",
                requests_pending=False, turn=3)
    base.update(kw)
    return SummaryState(**base)


def _mask(*allowed):
    return np.array([a in allowed for a in SUMMARY_ACTIONS])


def _choose(state, mask=ALL):
    return ExpertPolicy().choose(state, mask, np.random.default_rng(0)).action


def test_greets_at_the_start():
    assert _choose(_s(turn=0, h_status="initial", p_status="initial", last_uact="none")) == "greet"


@pytest.mark.parametrize("state", [_s(h_status="rejected"), _s(h_status="offered", last_uact="reqalts")])
def test_offers_an_alternative_after_a_rejection(state):
    assert _choose(state) == "offeralt"


def test_offers_when_supported_and_unique_whatever_the_belief():
    assert _choose(_s(p_status="unique", top=0.3)) == "offer"


def test_offers_a_group_only_when_nothing_is_left_to_ask():
    s = _s(p_status="group")
    assert _choose(s) == "request"
    assert _choose(s, _mask("offer", "confirm", "bye")) == "offer"


@pytest.mark.parametrize("top, expected", [(0.9, "request"), (0.6, "confreq"), (0.3, "confirm")])
def test_thresholds_on_the_top_hypothesis(top, expected):
    assert _choose(_s(top=top, second=0.1)) == expected


def test_selects_between_two_close_hypotheses():
    assert _choose(_s(top=0.45, second=0.4)) == "select"
    assert _choose(_s(top=0.45, second=0.4), _mask("confirm", "bye", "request")) == "confirm"


def test_informs_requested_slots_and_says_bye_when_completed():
    assert _choose(_s(h_status="accepted", requests_pending=True, last_uact="request")) == "inform"
    assert _choose(_s(h_status="completed", last_uact="negate")) == "bye"
    assert _choose(_s(h_status="completed", last_uact="thankyou")) == "reqmore"
    assert _choose(_s(h_status="completed", last_uact="inform")) == "inform"  # the venue again, against the goal
    assert _choose(_s(h_status="supported", last_uact="bye")) == "bye"


@pytest.mark.parametrize("uact", ["thankyou", "affirm"])
@pytest.mark.parametrize("h_status", ["offered", "accepted", "completed"])
def test_thanks_or_ack_mid_dialogue_is_not_the_end(uact, h_status):
    assert _choose(_s(h_status=h_status, last_uact=uact)) == "reqmore"
    assert _choose(_s(h_status="accepted", last_uact=uact, requests_pending=True)) == "inform"


def test_notfound_tells_the_user_or_checks_a_doubtful_value():
    assert _choose(_s(h_status="notfound", p_status="none", top=0.9)) == "offer"
    assert _choose(_s(h_status="notfound", p_status="none", top=0.4)) == "confirm"


def test_never_chooses_a_masked_action():
    rng = np.random.default_rng(7)
    policy = ExpertPolicy()
    for uact, p, h in itertools.product(UACT_TYPES, P_STATUSES, H_STATUSES):
        for _ in range(3):
            mask = rng.random(len(SUMMARY_ACTIONS)) < 0.4
            mask[rng.integers(len(mask))] = True
            s = _s(last_uact=uact, p_status=p, h_status=h, top=float(rng.random()), second=float(rng.random()) / 2,
                   requests_pending=bool(rng.integers(2)), turn=int(rng.integers(0, 10)))
            d = policy.choose(s, mask, rng)
            assert mask[d.index] and SUMMARY_ACTIONS[d.index] == d.action
            assert [c["allowed"] for c in d.candidates] == mask.tolist()


def test_round_trip_keeps_thresholds():
    p = ExpertPolicy(confident=0.8)
    assert ExpertPolicy.from_dict(p.to_dict()).to_dict() == p.to_dict()
    assert _choose(_s(top=0.75)) == "request"
    assert ExpertPolicy.from_dict(p.to_dict()).choose(_s(top=0.75), ALL, np.random.default_rng(0)).action == "confreq"


def test_a_doubtful_belief_with_nothing_to_confirm_asks_before_offering():
    """b(h1) low (the mass split over values the user never said) and no value left to confirm: ask the next
    slot rather than offer a venue the user said almost nothing about (issue 11: against users who check
    only what the offer states, such an offer was accepted and missed the goal)."""
    s = _s(top=0.4, second=0.35, p_status="group")
    assert _choose(s, _mask("request", "offer", "bye")) == "request"
    assert _choose(s, _mask("offer", "bye")) == "offer"
