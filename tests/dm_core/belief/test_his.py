import json

import numpy as np
import pytest

from dm_core.belief import BeliefConfig, HISBelief


def turn(b, system_act, nbest):
    b.observe_system_act(system_act)
    b.update(None, nbest)


def assert_proper(b):
    probs = [p for _, _, p in b.partitions()]
    assert all(p >= 0 for p in probs)
    assert sum(probs) == pytest.approx(1.0, abs=1e-9)
    assert sum(h.prob for h in b.hypotheses()) == pytest.approx(1.0, abs=1e-9)


def test_initial_belief_is_one_root_partition(towninfo):
    b = HISBelief(towninfo)
    assert b.partitions() == [({}, {}, 1.0)]
    (h,) = b.hypotheses()
    assert h.prob == 1.0 and h.goal == {} and set(h.grounding.values()) == {"none"}


def test_value_said_twice_with_high_confidence_dominates(towninfo):
    b = HISBelief(towninfo)
    nbest = [("inform(food=chinese)", 0.8), ("inform(food=thai)", 0.1)]
    turn(b, "request(food)", nbest)
    once = b.probability({"food": "chinese"})
    turn(b, "request(food)", nbest)
    twice = b.probability({"food": "chinese"})
    assert twice > once
    assert twice > 0.9
    top = b.hypotheses(1)[0]
    assert top.goal["food"] == "chinese"
    assert top.goal["type"] == "restaurant"
    assert_proper(b)


def test_low_confidence_value_rises_when_affirmed(towninfo):
    b = HISBelief(towninfo)
    turn(b, "request(food)", [("inform(food=indian)", 0.5), ("inform(food=thai)", 0.2)])
    before = b.probability({"food": "thai"})
    assert b.hypotheses(1)[0].goal.get("food") == "indian"
    turn(b, "confirm(food=thai)", [("affirm()", 0.9)])
    after = b.probability({"food": "thai"})
    assert after > before
    assert b.hypotheses(1)[0].goal.get("food") == "thai"
    assert b.hypotheses(1)[0].grounding["food"] == "grounded"


def test_negated_value_falls(towninfo):
    b = HISBelief(towninfo)
    turn(b, "request(food)", [("inform(food=chinese)", 0.7)])
    before = b.probability({"food": "chinese"})
    turn(b, "confirm(food=chinese)", [("negate()", 0.9)])
    after = b.probability({"food": "chinese"})
    assert after < before
    # an inform's confidence is corrected for the recogniser's value prior (value_prior_correction = 1), so
    # the 0.7 inform left 0.92 on chinese (0.81 uncorrected) and one "no" at 0.9 leaves 0.21 (0.08)
    assert after < 0.25
    assert b.hypotheses(1)[0].goal.get("food") != "chinese"
    assert b.hypotheses(1)[0].grounding["food"] == "denied"


def test_negate_with_a_value_moves_to_that_value(towninfo):
    b = HISBelief(towninfo)
    turn(b, "request(food)", [("inform(food=chinese)", 0.7)])
    turn(b, "confirm(food=chinese)", [("negate(food=indian)", 0.8)])
    assert b.probability({"food": "indian"}) > b.probability({"food": "chinese"})
    assert b.hypotheses(1)[0].goal["food"] == "indian"


def test_contradicting_evidence_moves_mass(towninfo):
    b = HISBelief(towninfo)
    turn(b, "request(food)", [("inform(food=chinese)", 0.7)])
    chinese_before = b.probability({"food": "chinese"})
    turn(b, "request(area)", [("inform(food=indian)", 0.8)])
    assert b.probability({"food": "indian"}) > b.probability({"food": "chinese"})
    assert b.probability({"food": "chinese"}) < chinese_before
    turn(b, "request(area)", [("deny(food=indian)", 0.9)])
    assert b.probability({"food": "indian"}) < 0.2


def test_dontcare_is_a_value_of_its_own(towninfo):
    b = HISBelief(towninfo)
    turn(b, "request(area)", [("inform(area=dontcare)", 0.8)])
    assert b.hypotheses(1)[0].goal["area"] == "dontcare"
    p_dc = b.probability({"area": "dontcare"})
    assert p_dc > 0.7
    turn(b, "request(food)", [("inform(area=north)", 0.9)])
    assert b.probability({"area": "dontcare"}) < p_dc
    assert b.probability({"area": "north"}) > b.probability({"area": "dontcare"})


def test_splitting_alone_leaves_goal_probabilities_unchanged(towninfo):
    b = HISBelief(towninfo)
    turn(b, "hello()", [("inform(type=restaurant,food=chinese)", 0.6), ("inform(type=bar)", 0.2)])
    questions = [{"food": "chinese"}, {"area": "north"}, {"type": "bar", "drinks": "beer"},
                 {"type": "restaurant", "area": "north", "food": "indian"}, {"pricerange": "dontcare"},
                 {"type": "hotel", "stars": "4"}]
    before = [b.probability(q) for q in questions]
    n_before = len(b.partitions())
    b.observe_system_act("confirm(area=north)")
    b.observe_system_act("select(food=indian,food=thai)")
    b.observe_system_act("confreq(drinks=beer,pricerange=cheap,music)")
    assert len(b.partitions()) > n_before
    after = [b.probability(q) for q in questions]
    assert after == pytest.approx(before, rel=1e-9, abs=1e-12)
    assert_proper(b)


def test_slots_of_other_entity_types_are_ignored(towninfo):
    b = HISBelief(towninfo)
    turn(b, "request(type)", [("inform(type=hotel)", 0.9), ("inform(food=chinese)", 0.05)])
    for goal, excluded, _ in b.partitions():
        if goal.get("type") == "hotel":
            assert "food" not in goal and "food" not in excluded
    assert b.hypotheses(1)[0].goal == {"type": "hotel"}


def test_offer_negated_or_affirmed(towninfo):
    venue = towninfo.db.query({"type": "restaurant", "food": "chinese"})[0]
    offer = f"inform(name={venue['name']},type=restaurant,food=chinese)"
    base = HISBelief(towninfo)
    turn(base, "request(food)", [("inform(food=chinese)", 0.5), ("inform(food=indian)", 0.2)])
    saved = base.to_dict()

    yes = HISBelief.from_dict(towninfo, saved)
    turn(yes, offer, [("affirm()", 0.9)])
    no = HISBelief.from_dict(towninfo, saved)
    turn(no, offer, [("negate()", 0.9)])
    assert yes.probability({"food": "chinese"}) > base.probability({"food": "chinese"})
    assert no.probability({"food": "chinese"}) < base.probability({"food": "chinese"})
    assert yes.offered == no.offered == venue["name"]
    assert yes.offered_history == [venue["name"]]


def test_requests_offers_and_informed_slots_are_tracked(towninfo):
    venue = towninfo.db.query({"type": "bar"})[0]
    b = HISBelief(towninfo)
    turn(b, "hello()", [("inform(type=bar)", 0.9)])
    assert b.offered is None and b.requested == {}
    turn(b, f"inform(name={venue['name']},type=bar)", [("request(phone)", 0.7), ("request(addr)", 0.1)])
    assert b.requested["phone"] > 0.5 > b.requested["addr"] > 0.0
    assert b.user_act_types["request"] == pytest.approx(sum(b.user_act_types.values()) - b.user_act_types.get("null", 0))
    assert b.informed == set()
    b.observe_system_act(f"inform(name={venue['name']},phone={venue['phone']})")
    assert "phone" not in b.requested and b.informed == {"phone"}
    b.update(None, [("reqalts()", 0.9)])
    b.observe_system_act("inform(name=none,type=bar)")
    assert b.offered == "none" and b.informed == set()
    assert b.offered_history == [venue["name"]]
    assert b.turn == 3 and b.last_system_act == "inform(type=bar,name=none)"


def test_grounding_history(towninfo):
    b = HISBelief(towninfo)
    turn(b, "request(area)", [("null()", 1.0)])
    assert b.hypotheses(1)[0].grounding["area"] == "requested"
    turn(b, "request(area)", [("inform(area=north)", 0.9)])
    assert b.hypotheses(1)[0].grounding["area"] == "informed"
    turn(b, "confreq(area=north,food)", [("inform(food=thai)", 0.9)])
    top = b.hypotheses(1)[0]
    assert top.grounding["area"] == "grounded" and top.grounding["food"] == "informed"


def test_update_with_an_explicit_system_act_equals_observe_then_update(towninfo):
    a, b = HISBelief(towninfo), HISBelief(towninfo)
    nbest = [("inform(food=chinese)", 0.6), ("inform(food=indian)", 0.3)]
    a.update("confirm(food=indian)", nbest)
    b.observe_system_act("confirm(food=indian)")
    b.update("confirm(food=indian)", nbest)
    assert a.to_dict() == b.to_dict()


def test_bad_nbest_raises_and_leaves_the_belief_alone(towninfo):
    b = HISBelief(towninfo)
    turn(b, "request(food)", [("inform(food=chinese)", 0.7)])
    saved = json.dumps(b.to_dict())
    with pytest.raises(ValueError):
        b.update(None, [("inform(food=thai)", -0.2)])
    with pytest.raises(ValueError):
        b.update(None, [("inform(food=thai", 0.5)])
    assert json.dumps(b.to_dict()) == saved


def test_round_trip_through_json_gives_the_same_hypotheses(towninfo, rng):
    b = HISBelief(towninfo, BeliefConfig(max_partitions=12))
    foods = towninfo.values("food")
    for _ in range(6):
        f1, f2 = rng.choice(foods, 2, replace=False)
        turn(b, f"confirm(food={f1})", [(f"inform(food={f2},area=north)", 0.5), ("affirm()", 0.3)])
    text = json.dumps(b.to_dict())
    c = HISBelief.from_dict(towninfo, json.loads(text))
    assert c.hypotheses() == b.hypotheses()
    assert c.partitions() == b.partitions()
    for x in (b, c):
        turn(x, "request(pricerange)", [("inform(pricerange=cheap)", 0.6), ("inform(food=thai)", 0.2)])
    assert c.hypotheses() == b.hypotheses()
    assert json.dumps(c.to_dict()) == json.dumps(b.to_dict())


def test_random_dialogues_keep_a_proper_distribution(towninfo, rng):
    cfg = BeliefConfig(max_partitions=10)
    b = HISBelief(towninfo, cfg)
    slots = [s for s in towninfo.informable]
    system_acts = ["request(area)", "confirm(food=thai)", "confreq(area=north,pricerange)",
                   "select(stars=4,stars=5)", "inform(name=the express,type=restaurant,food=snacks)", "reqmore()"]
    for _ in range(25):
        nbest = []
        for _ in range(int(rng.integers(1, 6))):
            s = str(rng.choice(slots))
            v = str(rng.choice(towninfo.values(s) + ("dontcare",)))
            kind = str(rng.choice(["inform", "deny", "negate", "affirm", "request"]))
            act = {"affirm": "affirm()", "request": f"request({s})"}.get(kind, f"{kind}({s}={v})")
            nbest.append((act, float(rng.uniform(0.01, 0.3))))
        turn(b, str(rng.choice(system_acts)), nbest)
        assert len(b.partitions()) <= cfg.max_partitions
        assert_proper(b)
        assert sum(1 for h in b.hypotheses()) <= cfg.max_partitions * cfg.max_histories


def test_pruning_keeps_mass_and_the_order_of_kept_partitions(towninfo):
    b = HISBelief(towninfo, BeliefConfig(max_partitions=200))
    turn(b, "request(food)", [("inform(food=chinese)", 0.4), ("inform(food=thai)", 0.2), ("inform(food=indian)", 0.1)])
    turn(b, "request(area)", [("inform(area=north)", 0.5), ("inform(area=south)", 0.2), ("inform(area=east)", 0.1)])
    turn(b, "request(pricerange)", [("inform(pricerange=cheap)", 0.5), ("inform(pricerange=moderate)", 0.3)])
    full = b.partitions()
    limit = len(full) - 4
    assert limit > 8
    d = b.to_dict()
    d["config"]["max_partitions"] = limit
    small = HISBelief.from_dict(towninfo, d)
    small.update(None, [("null()", 1.0)])
    pruned = small.partitions()
    assert len(pruned) == limit
    assert sum(p for _, _, p in pruned) == pytest.approx(1.0)
    before = {(json.dumps(g, sort_keys=True), json.dumps({s: sorted(v) for s, v in e.items()}, sort_keys=True)): p
              for g, e, p in full}
    kept = [(before[k], p) for k, p in (((json.dumps(g, sort_keys=True),
                                          json.dumps({s: sorted(v) for s, v in e.items()}, sort_keys=True)), p)
                                        for g, e, p in pruned) if k in before]
    assert kept, "some partitions survive untouched"
    assert [p for _, p in kept] == pytest.approx([p for p, _ in kept])
    assert [p for _, p in kept] == sorted((p for _, p in kept), reverse=True)
    assert full[0][:2] == pruned[0][:2]
    assert small.probability({}) == pytest.approx(1.0)


def test_camrestaurants_splits_only_on_mentioned_values(camrest):
    b = HISBelief(camrest)
    foods = camrest.values("food")
    assert len(foods) > 80
    nbest = [(f"inform(food={foods[3]})", 0.6), (f"inform(food={foods[40]})", 0.2)]
    turn(b, "request(food)", nbest)
    assert len(b.partitions()) == 3
    turn(b, "request(food)", nbest)
    assert len(b.partitions()) == 3
    turn(b, "request(area)", [("inform(area=centre)", 0.7)] if "centre" in camrest.values("area")
         else [(f"inform(area={camrest.values('area')[0]})", 0.7)])
    top = b.hypotheses(1)[0]
    assert top.goal["food"] == foods[3] and "area" in top.goal
    assert len(b.partitions()) == 6
    assert_proper(b)
    c = HISBelief.from_dict(camrest, json.loads(json.dumps(b.to_dict())))
    assert c.hypotheses() == b.hypotheses()


def test_config_validates_and_round_trips():
    cfg = BeliefConfig(max_partitions=20, inconsistency=0.05, prior="uniform")
    assert BeliefConfig.from_dict(cfg.to_dict()) == cfg
    with pytest.raises(ValueError):
        BeliefConfig(inconsistency=0.0)
    with pytest.raises(ValueError):
        BeliefConfig.from_dict({"nonsense": 1})


def test_uniform_prior_gives_equal_shares(towninfo):
    b = HISBelief(towninfo, BeliefConfig(prior="uniform", dontcare_prior=0.2))
    areas = towninfo.values("area")
    shares = [b.probability({"area": a}) for a in areas]
    assert shares == pytest.approx([0.8 / len(areas)] * len(areas))
    assert b.probability({"area": "dontcare"}) == pytest.approx(0.2)
    assert np.isclose(sum(shares) + b.probability({"area": "dontcare"}), 1.0)


def test_a_slot_with_every_value_mentioned_leaves_no_empty_partition(towninfo):
    b = HISBelief(towninfo)
    turn(b, "request(type)", [("inform(type=hotel)", 0.9)])
    turn(b, "request(hasparking)", [("inform(hasparking=yes)", 0.5), ("inform(hasparking=no)", 0.2),
                                     ("inform(hasparking=dontcare)", 0.2)])
    hotel_parts = [(g, e) for g, e, _ in b.partitions() if g.get("type") == "hotel"]
    assert {g.get("hasparking") for g, _ in hotel_parts} == {"yes", "no", "dontcare"}
    assert not any("hasparking" in e for _, e in hotel_parts)
    assert_proper(b)
    c = HISBelief.from_dict(towninfo, json.loads(json.dumps(b.to_dict())))
    turn(c, "confirm(hasparking=yes)", [("affirm()", 0.9)])
    assert c.hypotheses(1)[0].goal["hasparking"] == "yes"


def test_hypotheses_follow_every_change_and_callers_cannot_alter_them(towninfo, rng):
    b = HISBelief(towninfo, BeliefConfig(max_partitions=8))
    foods, areas = towninfo.values("food"), towninfo.values("area")
    for _ in range(8):
        f, a = str(rng.choice(foods)), str(rng.choice(areas))
        b.observe_system_act(f"confreq(food={f},area)")
        fresh = HISBelief.from_dict(towninfo, b.to_dict())
        assert b.hypotheses() == fresh.hypotheses()
        b.update(None, [(f"inform(area={a})", 0.6), (f"inform(food={f})", 0.2)])
        top = b.hypotheses(2)
        top[0].goal["area"] = "nowhere"
        top[0].grounding.clear()
        fresh = HISBelief.from_dict(towninfo, b.to_dict())
        assert b.hypotheses() == fresh.hypotheses()
        assert b.partitions() == fresh.partitions()


def test_a_confirm_question_about_a_venue_leaves_the_goal_and_asks_about_the_venue(camrest):
    b = HISBelief(camrest)
    turn(b, "request(food)", [("inform(food=european)", 1.0)])
    turn(b, "inform(name=galleria,food=european)", [("request(phone)", 1.0)])
    before = b.probability({"food": "european"})
    assert camrest.db.by_name("meghna")["food"] == "indian"
    turn(b, "inform(name=galleria,phone=01223 362054)", [("confirm(name=meghna,food=indian)", 1.0)])
    assert b.probability({"food": "european"}) == pytest.approx(before, abs=1e-6)
    assert b.hypotheses(1)[0].goal["food"] == "european"
    assert b.offered == "meghna" and "meghna" not in b.offered_history
    assert b.requested.get("food") == pytest.approx(1.0)
    assert BeliefConfig.from_dict(b.to_dict()["config"]) == b.config
    assert HISBelief.from_dict(camrest, b.to_dict()).offered == "meghna"


def test_a_clear_value_is_believed_when_the_partitions_are_at_their_cap(towninfo):
    """A trace against a simulated user: after a noisy over-answer the belief holds max_partitions
    partitions; the user's next answer, heard for certain, must still become the top hypothesis. Before,
    the new split doubled the partitions and recombination merged it straight back (its halves were the
    only mergeable leaves), so the system asked for the price range again and again."""
    b = HISBelief(towninfo)
    b.update("hello()", [("inform(type=restaurant)", 0.773), ("inform(type=bar)", 0.217),
                         ("confirm(type=restaurant)", 0.009)])
    b.update("request(food)", [("inform(food=dontcare)", 0.9935), ("inform(food=chinese)", 0.0039),
                               ("inform(food=fusion)", 0.0026)])
    b.update("request(near)", [("inform(area=south,near=dontcare,stars=2)", 0.76),
                               ("inform(area=central,near=dontcare,pricerange=expensive)", 0.24)])
    assert len(b.parts) == b.config.max_partitions
    b.update("request(pricerange)", [("inform(pricerange=expensive)", 1.0)])
    assert b.probability({"pricerange": "expensive"}) >= 0.8
    assert b.hypotheses(1)[0].goal.get("pricerange") == "expensive"
    assert len(b.parts) <= b.config.max_partitions
    assert_proper(b)


@pytest.mark.parametrize("change", ["inform(near=cinema)|reqalts()", "inform(near=cinema)"])
def test_a_change_of_mind_to_a_value_split_away_earlier_is_believed(towninfo, change):
    """A trace against act-checker (TownInfo, dstc2 errors): the first offer named "near the cinema" and the user
    denied it; later, offered a venue near the main square, it said for certain it wants one near the cinema
    after all. The near = cinema partitions had been recombined away from the goal's other values, so the
    goal-change redraw (which keeps the rest of the goal) had nowhere to go: P(near = cinema) stayed at 0.05
    and the policy answered about the venue the user had just turned down."""
    b = HISBelief(towninfo)
    b.update("hello()", [("inform(type=restaurant)", 1.0)])
    b.update("inform(type=restaurant,name=the express,area=central,food=snacks,near=cinema,pricerange=cheap)",
             [("deny(near=cinema,near=main square,pricerange=cheap,pricerange=moderate)", 1.0)])
    b.update("request(area)", [("inform(area=dontcare)", 1.0)])
    assert b.probability({"near": "cinema"}) < 0.01
    b.update("inform(type=restaurant,name=the old lantern,food=chinese,near=main square,pricerange=moderate)",
             [(change, 1.0)])
    assert b.probability({"near": "cinema"}) >= 0.8
    goal = b.hypotheses(1)[0].goal
    assert goal["near"] == "cinema" and goal["pricerange"] == "moderate" and goal["area"] == "dontcare"
    assert len(b.parts) <= b.config.max_partitions
    assert_proper(b)


def test_an_ok_after_an_answer_is_not_taken_for_a_request_for_something_else(towninfo):
    """A trace against act-checker: "ok" heard at 0.77, reqalts() at 0.12. With P(ack | inform) a quarter of
    P(affirm | inform) in the act-type table, the reqalts hypothesis brought more mass, the expert offered
    another venue (there was none: "no such venue") and the user gave up."""
    b = HISBelief(towninfo)
    turn(b, "hello()", [("inform(type=bar)", 0.99)])
    turn(b, "request(near)", [("inform(area=north,drinks=soft drinks,near=dontcare,pricerange=expensive)", 0.9)])
    turn(b, "inform(type=bar,name=the greyhound lounge,area=north,drinks=soft drinks,pricerange=expensive)",
         [("request(addr)", 0.84)])
    turn(b, "inform(name=the greyhound lounge,addr=88 regent street)",
         [("ack()", 0.77), ("reqalts()", 0.12), ("thankyou()", 0.07)])
    assert b.hypotheses(1)[0].last_user_act == "ack()"
    assert b.user_act_types["ack"] > 0.5


OSTERIA = "inform(type=restaurant,name=the little osteria,area=central,food=italian,near=tourist info,pricerange=expensive)"


def test_a_correction_of_one_slot_after_an_offer_denies_nothing_else(towninfo):
    """A trace against socialdm's user: the offer stated the venue's price too; "no, near the post office"
    marked every stated slot denied, so "not expensive" became a user constraint, and after the user relaxed
    near to the tourist info the system said nothing matched, though the little osteria does."""
    from dm_core.summary import summarise

    b = HISBelief(towninfo)
    turn(b, "hello()", [("inform(type=restaurant)", 0.9)])
    turn(b, "request(food)", [("inform(area=central,food=italian)", 0.9)])
    turn(b, OSTERIA, [("negate(near=post office)", 0.96)])
    h = b.hypotheses(1)[0]
    assert h.grounding["pricerange"] == "none" and h.grounding["near"] == "informed"
    turn(b, "inform(type=restaurant,name=none,area=central,food=italian,near=post office)",
         [("inform(near=tourist info)", 0.9)])
    assert summarise(b, towninfo).p_status != "none"


def test_yes_to_an_offer_grounds_the_users_values_not_the_venues_others(towninfo):
    b = HISBelief(towninfo)
    turn(b, "hello()", [("inform(type=restaurant)", 0.9)])
    turn(b, "request(food)", [("inform(food=italian)", 0.9)])
    before = b.probability({"pricerange": "expensive"})
    turn(b, OSTERIA, [("affirm()", 0.9)])
    h = b.hypotheses(1)[0]
    assert h.grounding["food"] == "grounded" and h.grounding["pricerange"] == "none"
    assert b.probability({"pricerange": "expensive"}) > before  # taking the venue is still evidence
