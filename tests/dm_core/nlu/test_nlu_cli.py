import io
import json

from dm_core.cli import main


def test_parse_one_utterance_from_arguments(capsys):
    assert main(["parse", "what", "is", "the", "phone", "number"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out == {"text": "what is the phone number", "nbest": [{"acts": "request(phone)", "score": 1.0}]}


def test_parse_lines_from_stdin_in_order(capsys, monkeypatch):
    monkeypatch.setattr("sys.stdin", io.StringIO("hello\ncheap thai in the east\n\n"))
    assert main(["parse", "--domain", "camrestaurants"]) == 0
    lines = [json.loads(x) for x in capsys.readouterr().out.splitlines()]
    assert [x["text"] for x in lines] == ["hello", "cheap thai in the east", ""]
    assert lines[0]["nbest"][0]["acts"] == "hello()"
    assert lines[1]["nbest"][0]["acts"] == "inform(area=east,food=thai,pricerange=cheap)"
    assert lines[2]["nbest"] == [{"acts": "null()", "score": 1.0}]
    assert all(sum(h["score"] for h in x["nbest"]) <= 1.0 for x in lines)
