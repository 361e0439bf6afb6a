import argparse

from dm_core.chat import run_chat
from dm_core.cli import build_parser


def _chat(monkeypatch, capsys, lines, *argv):
    feed = iter(lines)

    def fake_input(prompt=""):
        try:
            return next(feed)
        except StopIteration:
            raise EOFError from None

    monkeypatch.setattr("builtins.input", fake_input)
    args = build_parser().parse_args(["chat", *argv])
    assert isinstance(args, argparse.Namespace)
    assert run_chat(args) == 0
    return capsys.readouterr().out


def test_a_person_gets_a_cheap_chinese_restaurant_in_the_south_and_its_phone(monkeypatch, capsys, towninfo):
    out = _chat(monkeypatch, capsys, ["I'm looking for a cheap chinese restaurant in the south",
                                      "what is the phone number?", "thank you, goodbye", "never read"])
    venue = towninfo.db.query({"type": "restaurant", "food": "chinese", "pricerange": "cheap", "area": "south"})[0]
    system = [line for line in out.splitlines() if line.startswith("System: ")]
    assert len(system) == 4
    assert venue["name"].lower() in out.lower() and venue["phone"] in out


def test_verbose_shows_partitions_and_the_summary_action(monkeypatch, capsys):
    out = _chat(monkeypatch, capsys, ["I want a bar in the west", "bye"], "--verbose", "--seed", "3")
    assert "summary:" in out and "-> " in out
    assert "type=bar" in out
    assert out.count("System: ") == 3


def test_end_of_input_ends_the_chat(monkeypatch, capsys):
    out = _chat(monkeypatch, capsys, [], "--domain", "camrestaurants")
    assert out.count("System: ") == 1
