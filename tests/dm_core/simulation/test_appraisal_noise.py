"""The appraisal noise forms: delayed ratings, missing ratings (also not at random), partly task-disagreeing ones."""

from __future__ import annotations

import numpy as np
import pytest
from sim_helpers import goal_from_venue, offer_act

from dm_core.acts import parse
from dm_core.simulation import AgendaUser, AppraisalConfig, UserConfig, UserSimulator
from dm_core.simulation.appraisal import MOVES, Taste, move_of


def _script(domain, goal) -> list[str]:
    """System acts a dialogue can take whatever the ratings: good and bad offers, questions, then bye."""
    venues = domain.db.query(goal.constraint_sets()[-1]) or domain.db.venues[:1]
    wrong = next((v for v in domain.db.venues if v not in venues), domain.db.venues[0])
    return ["hello()", "request(area)", offer_act(wrong, []), "request(area)", offer_act(venues[0], []),
            offer_act(venues[0], goal.requests), "request(food)", "bye()"]


def _dialogues(n: int = 30, seed: int = 5, **noise) -> list[list[tuple[int, bool]]]:
    """(rating, late) of every reply of ``n`` scripted dialogues with the user's own goals, error-free."""
    sim = UserSimulator("towninfo", error_rate=0.0, rng=seed, **noise)
    out = []
    for _ in range(n):
        goal = sim.reset()
        turns = []
        for act in _script(sim.domain, goal):
            r = sim.reply(act)
            turns.append((r.appraisal, r.late))
            if r.finished:
                break
        out.append(turns)
    return out


def _ratings(dialogues) -> list[list[int]]:
    return [[r for r, _ in d] for d in dialogues]


def test_the_noise_forms_at_their_defaults_change_nothing():
    base = _dialogues(p_flip=0.2, coverage=0.7)
    assert base == _dialogues(p_flip=0.2, coverage=0.7, delay=0.0, disagree=0.0, coverage_neg=None)
    assert all(not late for d in base for _, late in d)


def test_the_noise_forms_do_not_change_what_the_user_says():
    def said(**noise):
        sim = UserSimulator("towninfo", error_rate=0.2, rng=9, **noise)
        out = []
        for _ in range(20):
            out.append(sim.reset().to_dict())
            out += [(r.true_act, r.nbest) for r in map(sim.reply, _script(sim.domain, sim.goal))]
        return out
    assert said() == said(delay=0.5, disagree=0.5, coverage=0.3, coverage_neg=0.9)


def test_delay_one_gives_every_rating_one_turn_later_and_loses_the_last():
    on_time, late = _ratings(_dialogues()), _dialogues(delay=1.0)
    assert sum(r != 0 for d in on_time for r in d) > 60
    for base, d in zip(on_time, late):
        assert [r for r, _ in d] == [0] + base[:-1]
        assert [flag for _, flag in d] == [False] + [r != 0 for r in base[:-1]]


def test_a_partly_delayed_rating_is_given_once_on_time_or_on_the_next_turn():
    on_time, some = _ratings(_dialogues()), _dialogues(delay=0.5)
    n_late = 0
    for base, d in zip(on_time, some):
        given = [False] * len(base)
        for k, (r, late) in enumerate(d):
            if r == 0:
                continue
            judged = k - 1 if late else k  # the late rating is of the act before
            assert r == base[judged] and not given[judged]
            given[judged] = True
            n_late += late
        # a rating goes missing only when it came late onto a turn rated on time, or on the last turn
        lost = [k for k, b in enumerate(base) if b and not given[k]]
        assert all(k == len(base) - 1 or d[k + 1][0] == base[k + 1] != 0 for k in lost)
    rated = sum(r != 0 for d in on_time for r in d)
    assert 0.3 * rated < n_late < 0.6 * rated


@pytest.fixture
def setting(towninfo):
    venue = towninfo.db.venues[0]
    goal = goal_from_venue(towninfo, venue, ["area", "pricerange"], ["phone"])
    bad = next(v for v in towninfo.db.venues if v["type"] == venue["type"] and v["area"] != venue["area"])
    return goal, offer_act(venue, []), offer_act(bad, [])


def _rate_each(towninfo, goal, act, n=2000, seed=3, **noise) -> np.ndarray:
    """The rating of ``act`` as the first act of ``n`` dialogues of one user."""
    u = AgendaUser(towninfo, "average", np.random.default_rng(seed), UserConfig(appraisal=AppraisalConfig(**noise)))
    out = []
    for _ in range(n):
        u.reset(goal)
        u.respond(act)
        out.append(u.appraise(act))
    return np.array(out)


def test_missing_not_at_random_rates_the_replies_judged_bad_at_their_own_rate(towninfo, setting):
    goal, good, bad = setting
    good_r = _rate_each(towninfo, goal, good, coverage=0.25, coverage_neg=1.0)
    bad_r = _rate_each(towninfo, goal, bad, coverage=0.25, coverage_neg=1.0)
    assert abs(np.mean(good_r == 1) - 0.25) < 0.04 and np.all(bad_r == -1)
    # the user decides to rate on its own judgement; a flip then spoils the rating it gives
    flipped = _rate_each(towninfo, goal, bad, coverage=0.0, coverage_neg=1.0, p_flip=1.0)
    assert np.all(flipped == 1)
    assert np.array_equal(_rate_each(towninfo, goal, good, coverage=0.4),
                          _rate_each(towninfo, goal, good, coverage=0.4, coverage_neg=0.4))


def test_taste_rates_kinds_of_move_and_is_one_per_user():
    assert move_of(parse("inform(name=x,area=north)")[0]) == "offer"
    assert move_of(parse("inform(area=north)")[0]) == "inform"
    taste = Taste({"offer": 1, "confirm": -1, "request": -1})
    assert taste.rate(parse("inform(name=x)")) == 1 and taste.rate(parse("confirm(area=north)")) == -1
    assert taste.rate(parse("inform(name=x)|confirm(area=north)")) == 0 and taste.rate(parse("hello()")) == 0
    drawn = Taste.draw(np.random.default_rng(0))
    assert set(drawn.liking) == set(MOVES) and set(drawn.liking.values()) <= {-1, 0, 1}
    assert drawn == Taste.draw(np.random.default_rng(0))
    sim = UserSimulator("towninfo", error_rate=0.0, rng=4, disagree=1.0)
    ratings = {}
    for _ in range(20):
        sim.reset()
        for act in ("hello()", "request(area)", "request(food)"):
            ratings.setdefault(act, set()).add(sim.reply(act).appraisal)
    assert all(len(v) == 1 for v in ratings.values())  # a user's taste does not change from one dialogue to the next


def _task_and_rating(seeds: range, **noise) -> np.ndarray:
    """(sign of the task cues' ψ, rating) of every reply of a few scripted dialogues with each seed's user."""
    rows = []
    for seed in seeds:
        sim = UserSimulator("towninfo", error_rate=0.0, rng=seed, **noise)
        for _ in range(3):
            goal = sim.reset()
            for act in _script(sim.domain, goal):
                r = sim.reply(act)
                rows.append((np.sign(r.psi), r.appraisal))
                if r.finished:
                    break
    return np.array(rows)


def test_fully_disagreeing_ratings_are_independent_of_the_task_cues():
    def gap(rows):
        """P(rating +1 | task good) − P(rating +1 | task bad)."""
        return np.mean(rows[rows[:, 0] > 0, 1] == 1) - np.mean(rows[rows[:, 0] < 0, 1] == 1)
    task = _task_and_rating(range(300))
    taste = _task_and_rating(range(300), disagree=1.0)
    assert np.array_equal(task[:, 0], taste[:, 0])  # the same dialogues
    assert gap(task) == 1.0
    assert abs(gap(taste)) < 0.06
    assert np.mean(taste[:, 1] == 1) == pytest.approx(np.mean(taste[:, 1] == -1), abs=0.05)
    half = _task_and_rating(range(300), disagree=0.5)
    assert 0.3 < gap(half) < 0.7


def test_taste_ratings_keep_the_user_s_polarity_and_a_user_who_has_left_rates_nothing():
    assert np.all(_task_and_rating(range(40), disagree=1.0, cues="pos")[:, 1] >= 0)
    sim = UserSimulator("towninfo", error_rate=0.0, rng=1, disagree=1.0)
    sim.reset()
    sim.reply("bye()")
    assert [sim.reply(a).appraisal for a in ("hello()", "request(area)", "confirm(area=north)")] == [0, 0, 0]


@pytest.mark.parametrize("bad", [{"delay": 1.5}, {"disagree": -0.1}, {"coverage_neg": "high"}, {"p_flip": True},
                                 {"coverage": float("nan")}, {"delay": None}])
def test_noise_out_of_range_is_refused_by_name(bad):
    name = next(iter(bad))
    with pytest.raises(ValueError, match=f"appraisal {name} must be a number in \\[0, 1\\]"):
        AppraisalConfig(**bad)
