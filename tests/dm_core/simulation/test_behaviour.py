"""Each behaviour knob of the simulated users does what docs/simulation.md says; the named users differ."""

from __future__ import annotations

import numpy as np
import pytest
from sim_helpers import goal_from_venue, none_act, offer_act

from dm_core.acts import canonical, parse
from dm_core.simulation import AgendaUser, UserBehaviour, UserSimulator, get_user, load_users, task_success
from dm_core.simulation.goal import norm


def knobs(**kw) -> UserBehaviour:
    return UserBehaviour(name="test", **kw)


def _setup(towninfo):
    """A goal (type, area, pricerange; wants the phone) from one venue, and a venue of the same type and
    price in another area."""
    for v in towninfo.db.venues:
        others = [w for w in towninfo.db.venues if w["type"] == v["type"] and w["pricerange"] == v["pricerange"]
                  and w["area"] != v["area"] and w.get("phone")]
        if v.get("phone") and others:
            return v, others[0], goal_from_venue(towninfo, v, ["area", "pricerange"], ["phone"])
    raise AssertionError("no such pair of venues")


@pytest.fixture
def setup(towninfo):
    return _setup(towninfo)


def user_with(towninfo, make_user, goal, **kw) -> AgendaUser:
    u = make_user(towninfo, behaviour=knobs(**kw))
    u.reset(goal)
    return u


def test_a_database_checker_rejects_a_wrong_venue_a_stated_checker_takes_it_when_the_act_hides_the_flaw(
        towninfo, make_user, setup):
    venue, other, goal = setup
    offer = offer_act(other, ["type", "pricerange"])  # says nothing of the area, which is wrong
    db = user_with(towninfo, make_user, goal)
    assert db.respond(offer) == f"inform(area={norm(venue['area'])})|reqalts()"
    stated = user_with(towninfo, make_user, goal, offer_check="stated")
    assert stated.respond(offer) == "request(phone)"
    assert stated.respond(offer_act(other, ["area"])) == f"negate(area={norm(venue['area'])})"  # told: rejected


def test_thanks_or_ack_mid_dialogue_without_ending(towninfo, make_user, setup):
    venue, _, goal = setup
    u = user_with(towninfo, make_user, goal, p_thank_mid=1.0)
    reply = u.respond(offer_act(venue, ["type", "area", "pricerange"]))
    assert reply in ("thankyou()", "ack()") and not u.finished
    assert u.respond("reqmore()") == "request(phone)"


def test_acts_per_turn_of_the_behaviour_replace_the_profile(towninfo, setup):
    _, _, goal = setup
    from dm_core.simulation import UserProfile
    three = UserProfile("three", acts_per_turn=(0.0, 0.0, 1.0))
    many = AgendaUser(towninfo, three, np.random.default_rng(0))
    one = AgendaUser(towninfo, three, np.random.default_rng(0), behaviour=knobs(acts_per_turn=(1.0,)))
    many.reset(goal), one.reset(goal)
    assert len(parse(many.respond("hello()"))[0].items) == 3
    assert len(parse(one.respond("hello()"))[0].items) == 1


def test_a_confirm_question_about_the_offered_venue(towninfo, make_user, setup):
    venue, _, goal = setup
    u = user_with(towninfo, make_user, goal, p_confirm_venue=1.0)
    reply = u.respond(offer_act(venue, ["type", "pricerange"]))
    assert reply == f"confirm(name={norm(venue['name'])},area={norm(venue['area'])})"


def test_over_answering_gives_the_untold_constraints_with_the_answer(towninfo, make_user, setup):
    venue, _, goal = setup
    u = user_with(towninfo, make_user, goal, p_overanswer=1.0)
    act = parse(u.respond("request(area)"))[0]
    assert act.type == "inform" and set(act.slots()) == {"type", "area", "pricerange"}
    plain = user_with(towninfo, make_user, goal)
    assert plain.respond("request(area)") == f"inform(area={norm(venue['area'])})"


@pytest.mark.parametrize("form, expected", [
    ("negate", "negate(area={true})"),
    ("deny", "deny(area=nowhere,area={true})"),
    ("inform_not", "inform(area!=nowhere,area={true})"),
])
def test_negation_forms(towninfo, make_user, setup, form, expected):
    venue, _, goal = setup
    u = user_with(towninfo, make_user, goal, negation=form)
    assert u.respond("confirm(area=nowhere)") == canonical(expected.format(true=norm(venue["area"])))


def test_deny_keeps_its_order_and_inform_not_parses():
    assert str(parse("deny(food=thai,food=indian)")[0]) == "deny(food=thai,food=indian)"
    act = parse("inform(area=north,food!=thai)")[0]
    assert act.pairs() == (("area", "north"),) and act.negated_pairs() == (("food", "thai"),)


def test_asking_for_an_alternative_after_a_correct_venue_then_taking_it_if_there_is_none(towninfo, make_user, setup):
    venue, _, goal = setup
    u = user_with(towninfo, make_user, goal, p_reqalts_after_offer=1.0)
    assert u.respond(offer_act(venue, ["type", "area", "pricerange"])) == "reqalts()"
    assert u.respond(none_act(goal.constraints)) == f"inform(name={norm(venue['name'])})"
    assert u.respond(offer_act(venue, ["type", "area", "pricerange"])) == "request(phone)"


def test_a_goal_change_after_the_first_offer_moves_the_goal_and_success(towninfo, make_user, setup):
    venue, _, goal = setup
    u = user_with(towninfo, make_user, goal, p_goal_change=1.0)
    offer = offer_act(venue, ["type", "area", "pricerange", "phone"])
    reply = parse(u.respond(offer))
    assert [a.type for a in reply] == ["inform", "reqalts"]
    (slot, value), = reply[0].pairs()
    assert u.goal.constraints[slot] == value != goal.constraints[slot]
    assert towninfo.db.count(u.goal.constraints)
    assert task_success(goal, towninfo, [offer]) and not task_success(u.goal, towninfo, [offer])


def test_patience_spent_on_repeats_only(towninfo, make_user, setup):
    _, _, goal = setup
    wasted = user_with(towninfo, make_user, goal)
    repeats = user_with(towninfo, make_user, goal, patience_on="repeats")
    for u in (wasted, repeats):
        for act in ("hello()", "null()", "hello()", "null()", "hello()", "null()"):
            u.respond(act)
    assert wasted.gave_up and not repeats.gave_up  # patience 3: the fourth wasted turn is one too many
    for _ in range(5):
        repeats.respond("request(food)")
    assert repeats.gave_up


def test_a_user_who_hangs_up_is_heard_for_certain(towninfo, setup):
    _, _, goal = setup
    for hangs_up in (False, True):
        sim = UserSimulator(towninfo, error_rate=1.0, nbest=3, rng=3, user=knobs(hangs_up=hangs_up))
        sim.reset(goal)
        for _ in range(7):
            reply = sim.reply("null()")
        assert sim.user.gave_up and reply.true_act == "bye()"
        assert (reply.nbest == [("bye()", 1.0)]) == hangs_up


def test_today_s_user_is_the_default_and_the_shipped_users_differ():
    users = load_users()
    assert get_user(None) == users["socialdm"] == UserBehaviour("socialdm", **{
        k: v for k, v in users["socialdm"].to_dict().items() if k != "name"})
    assert {"socialdm", "act-checker", "dstc2-caller"} <= set(users)
    base = users["socialdm"].to_dict()
    for name in ("act-checker", "dstc2-caller"):
        other = users[name].to_dict()
        differ = {k for k in base if k not in ("name", "description", "sources") and base[k] != other[k]}
        assert len(differ) >= 5, (name, differ)
    with pytest.raises(KeyError, match="unknown simulated user"):
        get_user("nobody")


def test_bad_knobs_are_refused():
    with pytest.raises(ValueError):
        knobs(offer_check="psychic")
    with pytest.raises(ValueError):
        knobs(p_thank_mid=1.5)
    with pytest.raises(ValueError):
        knobs(p_goal_change=0.7, p_reqalts_after_offer=0.7)
