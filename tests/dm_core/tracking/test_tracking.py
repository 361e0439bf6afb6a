"""DSTC2-format calls written by the test: reading, replaying through NLU and belief, and scoring."""

import json
import math
from argparse import Namespace

import pytest

from dm_core.nlu import Parser
from dm_core.tracking.cli import run_track
from dm_core.tracking.dstc2 import read_calls, system_act, user_act
from dm_core.tracking.scoring import Scorer
from dm_core.tracking.tracker import TurnOutput, track_call


def _turn(i, sys_acts, asr, slu, transcription, goal, requested=()):
    log = {"turn-index": i, "output": {"dialog-acts": sys_acts, "transcript": ""},
           "input": {"live": {"asr-hyps": [{"asr-hyp": t, "score": math.log(p)} for t, p in asr],
                              "slu-hyps": [{"slu-hyp": h, "score": p} for h, p in slu]}}}
    label = {"turn-index": i, "transcription": transcription, "goal-labels": goal,
             "requested-slots": list(requested), "method-label": "byconstraints",
             "semantics": {"json": slu[0][0] if slu else []}}
    return log, label


def _inform(**kv):
    return [{"act": "inform", "slots": [[k, v] for k, v in kv.items()]}]


CALL_A = [
    _turn(0, [{"act": "welcomemsg", "slots": []}], [("i want a cheap restaurant", 0.9)],
          [(_inform(pricerange="cheap"), 0.9)], "i want a cheap restaurant", {"pricerange": "cheap"}),
    _turn(1, [{"act": "request", "slots": [["slot", "area"]]}], [("north", 0.8), ("worth", 0.1)],
          [(_inform(area="north"), 0.8)], "north", {"pricerange": "cheap", "area": "north"}),
    _turn(2, [{"act": "offer", "slots": [["name", "da vinci pizzeria"]]},
              {"act": "inform", "slots": [["pricerange", "cheap"], ["area", "north"]]}],
          [("what is the phone number", 0.95)], [([{"act": "request", "slots": [["slot", "phone"]]}], 0.95)],
          "what is the phone number", {"pricerange": "cheap", "area": "north"}, ["phone"]),
]
CALL_B = [
    _turn(0, [{"act": "welcomemsg", "slots": []}], [("hello", 0.9)], [([{"act": "hello", "slots": []}], 0.9)],
          "i want thai food", {"food": "thai"}),
    _turn(1, [{"act": "request", "slots": [["slot", "food"]]}], [("thai", 0.9)], [(_inform(food="thai"), 0.9)],
          "thai", {"food": "thai"}),
]


@pytest.fixture
def calls_dir(tmp_path):
    names = []
    for name, turns in [("a/voip-1", CALL_A), ("b/voip-2", CALL_B)]:
        folder = tmp_path / name
        folder.mkdir(parents=True)
        (folder / "log.json").write_text(json.dumps({"session-id": name, "turns": [t for t, _ in turns]}))
        (folder / "label.json").write_text(json.dumps({"session-id": name, "turns": [lab for _, lab in turns]}))
        names.append(name)
    (tmp_path / "test.flist").write_text("\n".join(names) + "\n")
    return tmp_path


def test_acts_are_read_into_our_act_strings():
    assert system_act([{"act": "offer", "slots": [["name", "Da Vinci"]]},
                       {"act": "inform", "slots": [["food", "italian"]]}]) == "inform(name=da vinci,food=italian)"
    assert system_act([{"act": "canthelp", "slots": [["food", "thai"]]}]) == "inform(name=none,food=thai)"
    assert system_act([{"act": "expl-conf", "slots": [["area", "north"]]}]) == "confirm(area=north)"
    assert system_act([{"act": "select", "slots": [["area", "north"]]},
                       {"act": "select", "slots": [["area", "south"]]}]) == "select(area=north,area=south)"
    assert user_act([{"act": "inform", "slots": [["this", "dontcare"]]}], ("area",)) == "inform(area=dontcare)"
    assert user_act([{"act": "inform", "slots": [["this", "dontcare"]]}]) == "null()"
    assert user_act([{"act": "request", "slots": [["slot", "phone"]]}, {"act": "thankyou", "slots": []}]) \
        == "request(phone)|thankyou()"


def test_calls_are_read_with_probabilities_and_labels(calls_dir):
    a, b = read_calls(calls_dir)
    assert len(a.turns) == 3 and len(b.turns) == 2
    assert a.turns[1].asr[0] == ("north", pytest.approx(0.8))
    assert a.turns[2].system_act == "inform(name=da vinci pizzeria,area=north,pricerange=cheap)"
    assert a.turns[2].requested == ("phone",) and b.turns[0].goal == {"food": "thai"}


@pytest.mark.parametrize("source", ["asr", "transcription", "slu"])
def test_replay_tracks_the_goal_and_the_requests(calls_dir, camrest, source):
    a, _ = read_calls(calls_dir)
    outputs = track_call(a, camrest, Parser(camrest), source)
    assert outputs[1].joint[0][0] == {"pricerange": "cheap", "area": "north"}
    assert outputs[2].requested.get("phone", 0.0) > 0.5
    assert all(abs(sum(p for _, p in o.joint) - 1.0) < 1e-9 for o in outputs)


def test_scores_follow_the_challenge_rules(calls_dir, camrest):
    a, b = read_calls(calls_dir)
    sc = Scorer()
    for call in (a, b):
        sc.add_call(call, track_call(call, camrest, Parser(camrest), "slu"))
    r = sc.report()
    # call B's first turn labels thai before anyone said it: wrong under schedule 1, and counted in
    # schedule 2 too because the label is set; every other turn is right
    assert r["joint/1"]["n"] == 5 and r["joint/1"]["acc"] == pytest.approx(4 / 5)
    assert r["food/2"]["n"] == 2 and r["food/2"]["acc"] == pytest.approx(1 / 2)
    assert r["area/2"]["n"] == 2 and r["area/1"]["n"] == 5
    assert r["requested/1"]["acc"] == pytest.approx(1.0)


def test_l2_of_a_certain_right_and_a_certain_wrong_answer(calls_dir):
    _, b = read_calls(calls_dir)
    right = TurnOutput({"food": {"thai": 1.0}}, [({"food": "thai"}, 1.0)], {})
    wrong = TurnOutput({"food": {"greek": 1.0}}, [({"food": "greek"}, 1.0)], {})
    sc = Scorer()
    sc.add_call(b, [right, wrong])
    r = sc.report()
    assert r["joint/1"]["acc"] == pytest.approx(0.5)
    assert r["joint/1"]["l2"] == pytest.approx(math.sqrt(2) / 2)
    assert r["food/1"]["l2"] == pytest.approx(math.sqrt(2) / 2)


def test_the_command_prints_scores_and_writes_tracker_output(calls_dir, tmp_path, capsys):
    out = tmp_path / "track.json"
    args = Namespace(data=str(calls_dir), flist=None, domain="camrestaurants", source="slu", config=None,
                     limit=None, folds=2, output=str(out))
    assert run_track(args) == 0
    report = json.loads(capsys.readouterr().out)
    assert report["calls"] == 2 and len(report["folds"]) == 2
    assert report["all"]["joint/1"]["acc"] == pytest.approx(4 / 5)
    written = json.loads(out.read_text())
    turns = written["sessions"][0]["turns"]
    assert len(turns) == 3 and turns[1]["goal-labels"]["area"]["north"] > 0.5
    assert turns[1]["goal-labels-joint"][0]["slots"] == {"pricerange": "cheap", "area": "north"}


def test_the_act_type_table_counts_the_labelled_user_acts(calls_dir):
    from dm_core.tracking.fit import act_type_table

    calls = read_calls(calls_dir)
    table = act_type_table(calls)["table"]
    # both requests are answered by an inform: (2 + 1) / (2 + 14 user act types)
    assert table["request"]["inform"] == pytest.approx(3 / 16, abs=1e-5)
    assert table["hello"]["hello"] > table["hello"]["bye"]


def test_cross_validation_writes_parameters_the_command_reads(calls_dir, tmp_path, camrest, capsys):
    from dm_core.tracking.fit import load_fitted

    out = tmp_path / "fitted.json"
    args = Namespace(data=str(calls_dir), flist=None, domain="camrestaurants", source="asr", config=None,
                     limit=None, folds=2, output=None, fit=str(out), sample=2, seed=0)
    assert run_track(args) == 0
    report = json.loads(capsys.readouterr().out)
    assert [f["calls"] for f in report["folds"]] == [1, 1]
    config, power = load_fitted(out)
    assert config.act_types and (tmp_path / "fitted_act_types.json").exists() and power > 0
    args = Namespace(data=str(calls_dir), flist=None, domain="camrestaurants", source="asr", config=str(out),
                     limit=None, folds=1, output=None)
    assert run_track(args) == 0
    assert json.loads(capsys.readouterr().out)["all"]["joint/1"]["n"] == 5


def test_goal_changes_are_counted_where_the_user_informs_a_slot_it_had_set(tmp_path):
    from dm_core.tracking.fit import goal_changes

    turns = [
        _turn(0, [{"act": "welcomemsg", "slots": []}], [("thai", 0.9)], [(_inform(food="thai"), 0.9)], "thai",
              {"food": "thai"}),
        _turn(1, [{"act": "canthelp", "slots": [["food", "thai"]]}], [("greek", 0.9)],
              [(_inform(food="greek"), 0.9)], "greek", {"food": "greek"}),
        _turn(2, [{"act": "request", "slots": [["slot", "food"]]}], [("greek", 0.9)],
              [(_inform(food="greek"), 0.9)], "greek", {"food": "greek"}),
    ]
    folder = tmp_path / "c" / "voip-3"
    folder.mkdir(parents=True)
    (folder / "log.json").write_text(json.dumps({"session-id": "c", "turns": [t for t, _ in turns]}))
    (folder / "label.json").write_text(json.dumps({"session-id": "c", "turns": [lab for _, lab in turns]}))
    (tmp_path / "c.flist").write_text("c/voip-3\n")
    changes = goal_changes(read_calls(tmp_path), prior=0.1, weight=10.0)
    assert changes == {"inform_none": pytest.approx((1 + 1) / 11, abs=1e-4),
                       "request": pytest.approx((0 + 1) / 11, abs=1e-4)}


def test_the_focus_baseline_follows_the_slu_mass(calls_dir):
    from dm_core.tracking.tracker import track_focus

    a, _ = read_calls(calls_dir)
    out = track_focus(a)
    assert out[0].slots["pricerange"] == {"cheap": pytest.approx(0.9)}
    assert out[1].joint[0][0] == {"pricerange": "cheap", "area": "north"}
    assert out[1].joint[0][1] == pytest.approx(0.9 * 0.8)
    assert out[2].requested == {"phone": pytest.approx(0.95)}
