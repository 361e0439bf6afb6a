"""What the turn, appraisal and end requests store (their writes bypass ORM objects): rows agree with the replies."""

from __future__ import annotations

from sqlalchemy import func, select

from server_helpers import rate, say, start
from server.models import ConsentRecord, Condition, DialogueSession, EndAnswer, Participant, PolicyUpdate, Turn


def _dialogue(client, participant_id: str) -> tuple[str, dict, list[int]]:
    """A rated dialogue ended by the participant; returns its id, the end reply and each system turn's rating."""
    s = start(client, participant_id=participant_id, condition="social", scenario_id="s1")
    sid = s["session_id"]
    ratings = [1]
    rate(client, sid, 0, "f0", 1)
    for i, acts in enumerate(["inform(type=restaurant)", "inform(food=chinese,pricerange=cheap)", "request(phone)"]):
        reply = say(client, sid, f"t{i}", acts=acts).json()
        ratings.append(-1 if i % 2 else 1)
        rate(client, sid, reply["index"], f"f{i + 1}", ratings[-1])
        if reply["ended"]:
            break
    end = client.post(f"/api/v1/sessions/{sid}/end", json={"task_success": True, "rating": 5}).json()
    return sid, end, ratings


def test_stored_rows_agree_with_the_replies(client):
    sid, end, ratings = _dialogue(client, "worker-storage")
    sid2, _, ratings2 = _dialogue(client, "worker-storage")
    db = client.app.state.trials.db
    with db.read.begin() as s:
        sess = s.get(DialogueSession, sid)
        turns = s.scalars(select(Turn).where(Turn.session_id == sid).order_by(Turn.index)).all()
        assert sess.turns == len(turns) == len(ratings)
        assert sess.finalized and sess.answered and sess.ended
        assert sess.completion_code == end["completion_code"] and sess.success == end["success"]
        learned = [t for t in turns if t.reward is not None]
        assert [t.index for t in learned] == list(range(len(turns)))
        assert sess.task_return == sum(t.reward for t in learned)
        assert [t.appraisal for t in learned] == ratings
        assert all(t.update_seq is not None and t.shaped_reward is not None for t in learned)
        cond = s.get(Condition, sess.condition_id)
        seqs = s.scalars(select(PolicyUpdate.seq).where(PolicyUpdate.condition_id == cond.id)
                         .order_by(PolicyUpdate.seq)).all()
        assert list(seqs) == list(range(1, cond.head_seq + 1)) and cond.head_seq == len(ratings) + len(ratings2)
        assert {t.update_seq for t in learned} <= set(seqs)
        other = s.get(DialogueSession, sid2)
        assert other.participant_id == sess.participant_id
        assert s.scalar(select(func.count()).select_from(Participant)) == 1
        consents = s.scalars(select(ConsentRecord.session_id).where(ConsentRecord.participant_id == sess.participant_id))
        assert set(consents) == {sid, sid2}
        answer = s.scalars(select(EndAnswer).where(EndAnswer.session_id == sid)).one()
        assert answer.task_success is True and answer.rating == 5


def test_a_second_end_is_refused_and_changes_nothing(client):
    sid, end, _ = _dialogue(client, "worker-twice")
    again = client.post(f"/api/v1/sessions/{sid}/end", json={"task_success": False})
    assert again.status_code == 409
    with client.app.state.trials.db.read.begin() as s:
        sess = s.get(DialogueSession, sid)
        assert sess.completion_code == end["completion_code"]
        assert s.scalar(select(func.count()).select_from(EndAnswer).where(EndAnswer.session_id == sid)) == 1
