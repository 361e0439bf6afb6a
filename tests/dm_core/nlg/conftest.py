"""NLG fixtures: the act samplers (from nlg_helpers) and a small PyDial-format domain of our own."""

from __future__ import annotations

import json
import sqlite3

import pytest

from dm_core.domain import load_pydial
from nlg_helpers import sample_system_acts, sample_user_acts


@pytest.fixture
def system_acts():
    return sample_system_acts


@pytest.fixture
def user_acts():
    return sample_user_acts


@pytest.fixture
def tiny_pydial(tmp_path):
    """A made-up PyDial-format domain (cinemas) the NLG has no templates for."""
    rules = {
        "type": "cinema",
        "requestable": ["name", "genre", "district", "haswheelchair", "phone", "addr", "screens"],
        "system_requestable": ["genre", "district", "haswheelchair"],
        "informable": {"genre": ["horror", "comedy", "french"], "district": ["old town", "harbour"],
                       "haswheelchair": ["0", "1"], "name": ["the roxy", "kino one"]},
        "discourseAct": ["hello"], "method": ["byconstraints"],
    }
    (tmp_path / "Cinemas-rules.json").write_text(json.dumps(rules))
    con = sqlite3.connect(tmp_path / "Cinemas-dbase.db")
    con.execute('create table "Cinemas" (id integer, name text, genre text, district text, haswheelchair text, '
                'phone text, addr text, screens text)')
    con.executemany('insert into "Cinemas" values (?,?,?,?,?,?,?,?)', [
        (1, "the roxy", "horror", "old town", "1", "555 0101", "1 quay street", "3"),
        (2, "kino one", "french", "harbour", "0", "555 0202", "2 dock road", "not available"),
    ])
    con.commit()
    con.close()
    return load_pydial(tmp_path / "Cinemas-rules.json")
