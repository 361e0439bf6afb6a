"""The agenda user answers each system act type from its goal, negotiates, runs out of patience."""

from __future__ import annotations

import numpy as np
import pytest
from sim_helpers import goal_from_venue, none_act, offer_act, oracle_dialogue

from dm_core.acts import parse
from dm_core.simulation import AgendaUser, Goal, GoalConfig, UserConfig, UserProfile, task_success

THREE = UserProfile("three", patience=3, acts_per_turn=(0.0, 0.0, 1.0))


@pytest.fixture
def express(towninfo):
    venue = towninfo.db.venues[0]
    return venue, goal_from_venue(towninfo, venue, ["area", "pricerange"], ["phone"])


@pytest.fixture
def user(towninfo, make_user, express):
    u = make_user(towninfo)
    u.reset(express[1])
    return u


def test_the_agenda_starts_with_the_entity_type_and_ends_with_bye(user, express):
    agenda = user.state()["agenda"]
    assert agenda[0] == f"inform(type={express[0]['type']})"
    assert agenda[-1] == "bye()"
    assert agenda[-2] == "request(phone)"
    assert set(agenda[1:3]) == {f"inform(area={express[0]['area']})", f"inform(pricerange={express[0]['pricerange']})"}
    assert user.respond("hello()") == agenda[0]


def test_request_is_answered_from_the_goal_or_with_dontcare(user, express):
    venue = express[0]
    assert user.respond("request(area)") == f"inform(area={venue['area']})"
    assert user.respond("request(food)") == "inform(food=dontcare)"
    assert f"inform(area={venue['area']})" not in user.state()["agenda"]


def test_confirm_is_affirmed_when_right_and_negated_with_the_true_value_when_wrong(user, express):
    venue = express[0]
    assert user.respond(f"confirm(area={venue['area']})") == "affirm()"
    other = "north" if venue["area"] != "north" else "south"
    assert user.respond(f"confirm(area={other})") == f"negate(area={venue['area']})"
    assert user.respond("confirm(food=chinese)") == "negate(food=dontcare)"


def test_confreq_answers_the_request_and_corrects_a_wrong_value(towninfo, make_user, express):
    venue, goal = express
    u = make_user(towninfo)
    u.reset(goal)
    assert u.respond(f"confreq(area={venue['area']},pricerange)") == f"inform(pricerange={venue['pricerange']})"
    u = make_user(towninfo, THREE)
    u.reset(goal)
    other = "north" if venue["area"] != "north" else "south"
    acts = parse(u.respond(f"confreq(area={other},pricerange)"))
    assert str(acts[0]) == f"negate(area={venue['area']})"
    assert acts[1].type == "inform" and acts[1].value_of("pricerange") == venue["pricerange"]
    assert acts[1].value_of("area") is None


def test_select_picks_the_goal_value(user, express):
    venue = express[0]
    other = "north" if venue["area"] != "north" else "south"
    assert user.respond(f"select(area={other},area={venue['area']})") == f"inform(area={venue['area']})"


def test_a_matching_offer_gets_the_requests_then_thanks_then_bye(user, express):
    venue = express[0]
    assert user.respond("hello()").startswith("inform(")
    assert user.respond(offer_act(venue, ["area"])) == "request(phone)"
    assert user.respond(offer_act({**venue, "phone": "000"}, ["phone"])) == "request(phone)"
    assert user.respond(offer_act(venue, ["phone"])) == "thankyou()"
    assert user.done()
    assert user.respond("reqmore()") == "bye()"
    assert user.finished and not user.gave_up
    assert user.success()


def test_a_wrong_offer_is_rejected_with_the_violated_constraint(towninfo, user, express):
    venue, goal = express
    bad = next(v for v in towninfo.db.venues if v["type"] == venue["type"] and v["area"] != venue["area"]
               and v["pricerange"] == venue["pricerange"])
    assert user.respond(offer_act(bad, [])) == f"inform(area={venue['area']})|reqalts()"
    assert user.respond(offer_act(bad, ["area"])) == f"negate(area={venue['area']})"
    assert user.useless == 1  # offering a rejected venue again wastes a turn
    assert not user.done()


def test_nothing_matches_gives_a_relaxation_then_up(towninfo, make_user, express):
    venue, goal = express
    u = make_user(towninfo)
    u.reset(goal)
    other = "north" if venue["area"] != "north" else "south"
    assert u.respond(none_act({"area": other})) == f"negate(area={venue['area']})"
    assert u.respond(none_act(goal.constraints)) == "bye()"
    assert u.finished and u.gave_up
    plan = Goal(goal.constraints, goal.requests, [{"pricerange": "dontcare"}])
    u.reset(plan)
    assert u.respond(none_act(goal.constraints)) == "inform(pricerange=dontcare)"
    assert u.constraints["pricerange"] == "dontcare"
    assert not u.finished


def test_a_no_match_ruling_out_the_users_value_or_one_it_does_not_mind_is_corrected(towninfo, make_user, express):
    """A no-match's ``slot!=value`` items are checked against the goal, as PyDial's user checks every item of a
    no-match: ruling out the user's own value, or a value of a slot it does not mind about, is corrected by
    saying what it wants; ruling out a value it does not want is not."""
    venue, goal = express
    other = "north" if venue["area"] != "north" else "south"
    wanted = dict(goal.constraints)
    for ruled_out, reply in (({"pricerange": venue["pricerange"]}, f"inform(pricerange={venue['pricerange']})"),
                             ({"food": "chinese"}, "inform(food=dontcare)")):
        u = make_user(towninfo)
        u.reset(goal)
        assert u.respond(none_act(wanted, ruled_out)) == reply
        assert not u.finished
    u = make_user(towninfo)
    u.reset(goal)
    assert u.respond(none_act(wanted, {"area": other})) == "bye()"
    assert u.gave_up


def test_informs_answer_requests_and_a_wrong_value_is_asked_again(user, express):
    venue = express[0]
    user.respond(offer_act(venue, []))
    assert user.respond("inform(phone=000)") == "request(phone)"
    assert user.respond(f"inform(phone={venue['phone']})") == "thankyou()"


def test_reqmore_before_the_goal_is_met_does_not_end(user):
    out = user.respond("reqmore()")
    assert out != "bye()" and not user.finished


def test_bye_repeat_and_null(user):
    first = user.respond("hello()")
    assert user.respond("repeat()") == first
    assert user.useless == 1
    before = user.useless
    user.respond("null()")
    assert user.useless == before + 1
    assert user.respond("bye()") == "bye()"
    assert user.finished and not user.success()


def test_patience_ends_a_dialogue_that_repeats_itself(towninfo, make_user, express):
    for profile in ("average", "impatient"):
        u = AgendaUser(towninfo, profile, np.random.default_rng(1))
        u.reset(express[1])
        turns = 0
        while not u.finished and turns < 30:
            u.respond("request(area)")
            turns += 1
        assert u.finished and u.gave_up
        assert turns == u.profile.patience + 2
        assert not u.success()


def test_a_repeat_after_a_recognition_error_is_forgiven(user):
    user.respond("request(area)")
    user.note_recognition(False)
    user.respond("request(area)")
    assert user.useless == 0
    user.note_recognition(True)
    user.respond("request(area)")
    assert user.useless == 1


def test_the_number_of_acts_per_turn_depends_on_the_profile(towninfo):
    def mean_items(profile):
        u = AgendaUser(towninfo, profile, np.random.default_rng(3), UserConfig(goal=GoalConfig(min_constraints=4)))
        n = []
        for _ in range(200):
            u.reset()
            n.append(sum(max(1, len(a.items)) for a in parse(u.respond("hello()"))))
        return np.mean(n)
    assert mean_items("impatient") > mean_items("average") + 0.3


def test_set_profile_switches_in_mid_run(towninfo, express):
    u = AgendaUser(towninfo, "average", np.random.default_rng(0))
    u.reset(express[1])
    u.set_profile("impatient")
    assert u.profile.name == "impatient"
    for _ in range(u.profile.patience + 2):
        u.respond("null()")
    assert u.gave_up


@pytest.mark.parametrize("domain_name", ["towninfo", "camrest"])
@pytest.mark.parametrize("profile", ["average", "impatient"])
def test_a_perfect_system_succeeds(domain_name, profile, request):
    domain = request.getfixturevalue(domain_name)
    u = AgendaUser(domain, profile, np.random.default_rng(5), UserConfig(goal=GoalConfig(p_nomatch=0.4)))
    relaxed = 0
    for _ in range(100):
        goal, system, said = oracle_dialogue(u)
        relaxed += not goal.matched(domain)
        assert task_success(goal, domain, system), (goal, system, said)
        assert u.finished and not u.gave_up
        assert said[-1] == "bye()" or "thankyou" in said[-1]
    assert relaxed > 20


def test_a_system_offering_wrong_venues_fails(towninfo):
    u = AgendaUser(towninfo, "average", np.random.default_rng(2))
    for _ in range(50):
        goal = u.reset()
        bad = [v for v in towninfo.db.venues if not any(towninfo.db.matches(v, c) for c in goal.constraint_sets())]
        system = ["hello()"]
        said = [u.respond("hello()")]
        for v in bad[:10]:
            system.append(offer_act(v, goal.requests))
            said.append(u.respond(system[-1]))
            if u.finished:
                break
        assert not task_success(goal, towninfo, system)
        assert not any("thankyou" in s for s in said)
        assert all({a.type for a in parse(s)} & {"reqalts", "negate", "bye"} for s in said[1:])


def test_the_user_is_deterministic_per_seed(camrest):
    def run(seed):
        u = AgendaUser(camrest, "average", np.random.default_rng(seed))
        out = []
        for _ in range(5):
            out.append(u.reset().to_dict())
            out += [u.respond(a) for a in ("hello()", "request(food)", "request(area)", "confirm(pricerange=cheap)")]
        return out
    assert run(11) == run(11)
    assert run(11) != run(12)


def test_respond_gives_canonical_act_strings(towninfo):
    u = AgendaUser(towninfo, "impatient", np.random.default_rng(4))
    for _ in range(30):
        goal = u.reset()
        for act in ("hello()", "request(area)", "confreq(type=bar,near)", "inform(name=none)", "reqmore()"):
            out = u.respond(act)
            assert "|".join(str(a) for a in parse(out)) == out
