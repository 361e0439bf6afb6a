import pytest

from dm_core.belief import HISBelief
from dm_core.summary import (
    ACTION_SETS, SUMMARY_ACTIONS, ActionContext, ActionSet, SummaryAction, action_mask, get_action_set, master_act,
    summarise,
)

from test_summary_state import OFFER, SOUTH_CHINESE


def test_the_default_set_is_his_found_by_name(towninfo):
    his = get_action_set("his", towninfo)
    assert "his" in ACTION_SETS and get_action_set() == his
    assert his.names == SUMMARY_ACTIONS == ("greet", "request", "confreq", "confirm", "select", "offer",
                                            "offeralt", "inform", "reqmore", "bye")
    assert [a.kind for a in his] == list(his.names)
    assert his.index("offer") == 5 and his["offer"].name == "offer" and his.index(5) == 5


def test_an_unknown_set_or_action_is_a_clear_error(towninfo):
    with pytest.raises(ValueError, match="unknown action set 'hiss'.*known: .*his"):
        get_action_set("hiss", towninfo)
    his = get_action_set("his")
    with pytest.raises(ValueError, match="unknown summary action 'dance' in action set 'his'"):
        his.index("dance")
    with pytest.raises(ValueError, match="out of range"):
        his.index(10)


def test_the_set_object_gives_the_shorthands_mask_and_acts(towninfo, driven):
    """``action_mask`` and ``master_act`` are the his set's objects' rules and realisations."""
    his = get_action_set("his")
    b = driven(towninfo, SOUTH_CHINESE)
    b.observe_system_act(OFFER)
    b.update(None, [("request(phone)", 0.9)])
    state = summarise(b, towninfo)
    ctx = ActionContext(b, towninfo, state)
    mask = his.mask(ctx)
    assert mask.tolist() == action_mask(state, b, towninfo).tolist()
    assert mask.tolist() == [a.allowed(ActionContext(b, towninfo, state)) and a.useful(ActionContext(b, towninfo, state))
                             for a in his]
    for a in his:
        assert his.realise(a.name, ActionContext(b, towninfo, state)) == master_act(a.name, b, towninfo)
    assert his.realise("inform", ctx).startswith("inform(name=the little wok")


class _Never(SummaryAction):
    def __init__(self, name):
        self.name = self.kind = name

    def allowed(self, ctx):
        return False

    def realise(self, ctx):
        return f"{self.name}()" if self.name != "greet" else "hello()"


def test_a_set_needs_greet_and_bye_and_an_empty_mask_leaves_bye(towninfo):
    with pytest.raises(ValueError, match="no 'bye' action"):
        ActionSet("t", (_Never("greet"), _Never("reqmore")))
    with pytest.raises(ValueError, match="unique"):
        ActionSet("t", (_Never("greet"), _Never("bye"), _Never("bye")))
    tiny = ActionSet("t", (_Never("greet"), _Never("reqmore"), _Never("bye")))
    assert tiny.mask(ActionContext(HISBelief(towninfo), towninfo)).tolist() == [False, False, True]
    assert len(tiny) == 3 and tiny.names == ("greet", "reqmore", "bye")


def test_the_docs_have_a_row_for_every_action_of_every_set(towninfo):
    from pathlib import Path

    text = (Path(__file__).resolve().parents[3] / "docs" / "dialogue-manager.md").read_text()
    for name in ACTION_SETS:
        assert f"The `{name}` set" in text
        for a in get_action_set(name, towninfo):
            row = f"{a.kind}_s" if getattr(a, "slot", None) else a.name
            assert f"\n| {row} |" in text, (name, row)
            assert a.source
