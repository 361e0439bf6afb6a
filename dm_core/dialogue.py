"""One entry point for a dialogue: NLU → HIS belief → summary → policy → master act → NLG, turn by turn.

The summary actions are the policy's ``action_set`` (``his`` by default). ``step`` runs a whole turn with the
dialogue's own policy; ``observe`` then ``respond`` split it for
callers that choose the action themselves (gym environments, the server). A dialogue ends on a system
bye, on a user bye (the system replies ``bye()``), or after ``max_turns`` system turns ("limit").
"""

from __future__ import annotations

import functools
import inspect
from dataclasses import dataclass, field, replace
from typing import Any, Callable, Sequence

import numpy as np

from dm_core import acts
from dm_core.domain import Domain
from dm_core.policy.base import Decision, Policy, rule_candidates
from dm_core.summary import ActionContext, FeatureMap, SummaryState, check_bye_rule, get_action_set, summarise
from dm_core.summary.action_set import CLOSE

BYE_MASS = 0.5
BELIEF_TOP_K = 3


def _hypothesis_dict(h: Any) -> dict[str, Any]:
    return {"prob": float(h.prob), "goal": dict(h.goal),
            "excluded": {s: sorted(v) for s, v in h.excluded.items() if v},
            "last_user_act": h.last_user_act, "grounding": dict(h.grounding)}


def _named_venues(nbest: Sequence[tuple[str, float]]) -> tuple[str, ...]:
    """The venues named in the user's most likely act (a question about one is answered, not offered)."""
    if not nbest:
        return ()
    top = max(nbest, key=lambda h: h[1])[0]
    return tuple(dict.fromkeys(n for a in acts.parse(top) if (n := a.value_of("name")) not in (None, "none")))


@dataclass
class SystemTurn:
    """What the system did in one turn, and the state it decided in."""

    index: int
    act: str
    text: str
    action: str
    action_index: int
    state: SummaryState
    mask: np.ndarray
    features: np.ndarray
    candidates: list[dict[str, Any]] = field(default_factory=list)
    belief: list[dict[str, Any]] = field(default_factory=list)
    user_nbest: list[tuple[str, float]] = field(default_factory=list)
    ended: bool = False
    ended_by: str | None = None
    explored: bool = False

    def to_dict(self) -> dict[str, Any]:
        """JSON-safe form (arrays as lists)."""
        return {"index": self.index, "act": self.act, "text": self.text, "action": self.action,
                "action_index": self.action_index, "state": self.state.to_dict(),
                "mask": np.asarray(self.mask, dtype=bool).tolist(),
                "features": np.asarray(self.features, dtype=float).tolist(),
                "candidates": [dict(c) for c in self.candidates], "belief": [dict(b) for b in self.belief],
                "user_nbest": [[a, float(p)] for a, p in self.user_nbest], "ended": self.ended,
                "ended_by": self.ended_by, "explored": self.explored}

    @classmethod
    def from_dict(cls, d: dict[str, Any]) -> "SystemTurn":
        return cls(index=int(d["index"]), act=d["act"], text=d["text"], action=d["action"],
                   action_index=int(d["action_index"]), state=SummaryState.from_dict(d["state"]),
                   mask=np.array(d["mask"], dtype=bool), features=np.array(d["features"], dtype=float),
                   candidates=[dict(c) for c in d.get("candidates", [])],
                   belief=[dict(b) for b in d.get("belief", [])],
                   user_nbest=[(a, float(p)) for a, p in d.get("user_nbest", [])],
                   ended=bool(d.get("ended", False)), ended_by=d.get("ended_by"),
                   explored=bool(d.get("explored", False)))


def _accepts_context(fn: Any, name: str = "context") -> bool:
    """Whether ``fn`` takes a parameter ``name`` (cached per underlying function: a signature does not change)."""
    func = getattr(fn, "__func__", fn)  # a bound method's function: its parameters hold ``name`` if the method's do
    try:
        return _signature_has(func, name)
    except TypeError:  # an unhashable callable: not cached
        return _signature_has.__wrapped__(func, name)


@functools.lru_cache(maxsize=256)  # bounded: callables made per dialogue would otherwise pile up
def _signature_has(fn: Any, name: str) -> bool:
    try:
        return name in inspect.signature(fn).parameters
    except (TypeError, ValueError):
        return False


def _rng_state(rng: np.random.Generator) -> dict[str, Any]:
    """The generator's state with integers beyond 53 bits as decimal strings, which every JSON reader keeps."""
    return _map_ints(rng.bit_generator.state, lambda i: str(i) if abs(i) >= 2 ** 53 else i)


def _rng_from_state(state: dict[str, Any]) -> np.random.Generator:
    """Inverse of ``_rng_state``; also takes the plain-integer form that states stored before it used."""
    bit_gen = getattr(np.random, state["bit_generator"])()
    bit_gen.state = _map_ints(state, int, strings=True)
    return np.random.Generator(bit_gen)


def _map_ints(x: Any, fn: Callable[[Any], Any], strings: bool = False) -> Any:
    if isinstance(x, dict):
        return {k: v if k == "bit_generator" else _map_ints(v, fn, strings) for k, v in x.items()}
    if isinstance(x, (list, np.ndarray)):
        return [_map_ints(v, fn, strings) for v in (x.tolist() if isinstance(x, np.ndarray) else x)]
    if (isinstance(x, int) and not isinstance(x, bool)) or (strings and isinstance(x, str)):
        return fn(x)
    return x


class Dialogue:
    """A dialogue session over one domain with one policy; serialisable with ``to_dict``/``from_dict``."""

    def __init__(self, domain: Domain, policy: Policy, *, parser: Any = None, nlg: Any = None,
                 belief_config: Any = None, max_turns: int = 30, rng: np.random.Generator | None = None,
                 explore: bool = True, bye_rule: str = "strict") -> None:
        from dm_core.belief import HISBelief

        self.domain = domain
        self.policy = policy
        self.rng = rng if rng is not None else np.random.default_rng()
        if nlg is None:
            from dm_core.nlg import NLG

            nlg = NLG(domain, rng=self.rng)
        self._parser = parser
        self.nlg = nlg
        self.belief_config = belief_config
        self.belief = HISBelief(domain, belief_config)
        self.max_turns = int(max_turns)
        self.explore = bool(explore)
        self.bye_rule = check_bye_rule(bye_rule)
        self.actions = getattr(policy, "action_set", None) or get_action_set()
        self.feature_map: FeatureMap = getattr(policy, "feature_map", None) or FeatureMap()
        self.turn_index = -1
        self.appraisal_sum = 0.0
        self.repeats = 0
        self.last_turn: SystemTurn | None = None
        self.ended = False
        self.ended_by: str | None = None
        self._pending: dict[str, Any] | None = None
        render = getattr(nlg, "render", None)
        self._nlg_context = tuple(k for k in ("offered", "named") if _accepts_context(render, k))

    @property
    def parser(self) -> Any:
        """The NLU parser for text and ASR turns (the domain's default one, built on first use when none was given)."""
        if self._parser is None:
            from dm_core.nlu import Parser

            self._parser = Parser(self.domain)
        return self._parser

    @property
    def last_act(self) -> str | None:
        return self.last_turn.act if self.last_turn else None

    def start(self) -> SystemTurn:
        """The system's opening turn (index 0): always a greeting."""
        if self.last_turn is not None:
            raise RuntimeError("dialogue already started")
        state = self._summarise()
        i = self.actions.index("greet")
        mask = np.zeros(len(self.actions), dtype=bool)
        mask[i] = True
        ctx = ActionContext(self.belief, self.domain, state, self.bye_rule)
        return self._speak(Decision("greet", i, rule_candidates(i, mask, self.actions)), state, mask, [], None, ctx)

    def _user_nbest(self, text: str | None, asr: Sequence | None, user_acts: Sequence | None) -> list[tuple[str, float]]:
        given = [x is not None for x in (text, asr, user_acts)]
        if sum(given) != 1:
            raise ValueError("give exactly one of text, asr or acts")
        ctx = {"context": self.last_act} if self.last_act else {}
        if text is not None:
            if not isinstance(text, str):
                raise ValueError("text must be a string")
            parser = self.parser
            return list(parser.parse(text, **ctx) if _accepts_context(parser.parse) else parser.parse(text))
        if asr is not None:
            hyps = [(str(t), float(c)) for t, c in asr]
            if not hyps or any(not np.isfinite(c) or c < 0 for _, c in hyps):
                raise ValueError("ASR N-best must be a non-empty list of (transcript, confidence >= 0)")
            parser = self.parser
            parsed = parser.parse_nbest(hyps, **ctx) if _accepts_context(parser.parse_nbest) else parser.parse_nbest(hyps)
            return list(parsed)
        out = []
        for a, p in user_acts:
            p = float(p)
            if not np.isfinite(p) or p < 0:
                raise ValueError(f"bad score {p!r} for user act {a!r}")
            out.append((acts.canonical(a), p))
        if not out or sum(p for _, p in out) > 1 + 1e-6:
            raise ValueError("user-act N-best must be non-empty with scores summing to at most 1")
        return out

    def appraise(self, value: float) -> None:
        """Record the user's final rating (+1/−1) of the last system turn; call it before the next ``observe``.

        The running sum enters the summary state (``appraisal_sum``), the social score of shaping variant A.
        """
        value = float(value)
        if not np.isfinite(value):
            raise ValueError("appraisal must be a finite number")
        self.appraisal_sum += value

    def _summarise(self) -> SummaryState:
        state = summarise(self.belief, self.domain, self.feature_map.slots)
        if self.appraisal_sum or self.repeats:
            state = replace(state, appraisal_sum=self.appraisal_sum, repeats=self.repeats)
        return state

    def observe(self, text: str | None = None, asr: Sequence | None = None,
                acts: Sequence | None = None) -> tuple[SummaryState, np.ndarray]:
        """Take the user's turn and update the belief; returns the summary state and the action mask."""
        if self.last_turn is None:
            raise RuntimeError("call start() first")
        if self.ended:
            raise RuntimeError("the dialogue has ended")
        if self._pending is not None:
            raise RuntimeError("observe() called twice without respond()")
        nbest = self._user_nbest(text, asr, acts)
        self.belief.update(None, nbest)
        state = self._summarise()
        ctx = ActionContext(self.belief, self.domain, state, self.bye_rule)
        mask = self.actions.mask(ctx)
        user_bye = sum(p for a, p in nbest if "bye" in acts_types(a)) >= BYE_MASS
        if user_bye:
            mask = np.zeros_like(mask)
            mask[self.actions.index("bye")] = True
        self._pending = {"state": state, "mask": mask, "nbest": nbest, "user_bye": user_bye, "ctx": ctx}
        return state, mask.copy()

    def respond(self, action: str | int | Decision) -> SystemTurn:
        """Speak the given summary action (it must be allowed by the mask ``observe`` returned)."""
        if self._pending is None:
            raise RuntimeError("call observe() before respond()")
        p = self._pending
        if isinstance(action, Decision):
            decision = action
        else:
            i = self.actions.index(action)
            decision = Decision(self.actions.names[i], i, rule_candidates(i, p["mask"], self.actions))
        if not p["mask"][decision.index]:
            raise ValueError(f"summary action {decision.action!r} is not allowed in this state")
        self._pending = None
        return self._speak(decision, p["state"], p["mask"], p["nbest"], "user" if p["user_bye"] else None, p["ctx"])

    def step(self, text: str | None = None, asr: Sequence | None = None,
             acts: Sequence | None = None) -> SystemTurn:
        """One full turn: observe the user, let the policy choose, respond."""
        state, mask = self.observe(text=text, asr=asr, acts=acts)
        return self.respond(self.policy.choose(state, mask, self.rng, explore=self.explore))

    def _speak(self, decision: Decision, state: SummaryState, mask: np.ndarray,
               nbest: list[tuple[str, float]], ended_by: str | None, ctx: ActionContext) -> SystemTurn:
        # the user's goodbye closes the dialogue whatever the set's own bye rule reads in the belief
        act = CLOSE if ended_by == "user" else self.actions.realise(decision.action, ctx)
        context: dict[str, tuple[str, ...]] = {}
        if "offered" in self._nlg_context:
            context["offered"] = tuple(self.belief.offered_history)
        if "named" in self._nlg_context:
            context["named"] = _named_venues(nbest)
        text = self.nlg.render(act, **context)
        self.repeats = self.repeats + 1 if self.last_turn is not None and act == self.last_turn.act else 0
        self.belief.observe_system_act(act)
        self.turn_index += 1
        if ended_by is None and decision.action == "bye":
            ended_by = "system"
        if ended_by is None and self.turn_index >= self.max_turns:
            ended_by = "limit"
        turn = SystemTurn(
            index=self.turn_index, act=act, text=text, action=decision.action,
            action_index=decision.index, state=state, mask=mask, features=self.feature_map.features(state),
            candidates=decision.candidates, belief=[_hypothesis_dict(h) for h in self.belief.hypotheses(BELIEF_TOP_K)],
            user_nbest=list(nbest), ended=ended_by is not None, ended_by=ended_by, explored=decision.explored,
        )
        self.last_turn = turn
        self.ended, self.ended_by = turn.ended, ended_by
        return turn

    def to_dict(self) -> dict[str, Any]:
        """JSON-safe session state: belief, counters, last turn and the rng state."""
        if self._pending is not None:
            raise RuntimeError("cannot save between observe() and respond()")
        return {"version": 1, "domain": self.domain.key, "belief": self.belief.to_dict(),
                "turn_index": self.turn_index, "appraisal_sum": self.appraisal_sum, "repeats": self.repeats, "max_turns": self.max_turns, "explore": self.explore,
                "bye_rule": self.bye_rule,
                "last_turn": self.last_turn.to_dict() if self.last_turn else None,
                "ended": self.ended, "ended_by": self.ended_by, "rng": _rng_state(self.rng)}

    @classmethod
    def from_dict(cls, d: dict[str, Any], domain: Domain, policy: Policy, *, parser: Any = None,
                  nlg: Any = None, belief_config: Any = None) -> "Dialogue":
        """Restore a session saved by ``to_dict``; the next turn is the one the saved dialogue would take."""
        from dm_core.belief import HISBelief

        if d.get("domain") not in (None, domain.key):
            raise ValueError(f"session is for domain {d.get('domain')!r}, not {domain.key!r}")
        dlg = cls(domain, policy, parser=parser, nlg=nlg, belief_config=belief_config,
                  max_turns=d.get("max_turns", 30), rng=_rng_from_state(d["rng"]), explore=d.get("explore", True),
                  bye_rule=d.get("bye_rule", "strict"))
        dlg.belief = HISBelief.from_dict(domain, d["belief"])
        dlg.turn_index = int(d["turn_index"])
        dlg.appraisal_sum = float(d.get("appraisal_sum", 0.0))
        dlg.repeats = int(d.get("repeats", 0))
        dlg.last_turn = SystemTurn.from_dict(d["last_turn"]) if d.get("last_turn") else None
        dlg.ended, dlg.ended_by = bool(d.get("ended", False)), d.get("ended_by")
        return dlg


def acts_types(act_string: str) -> tuple[str, ...]:
    """The act types of a canonical act string (empty if it does not parse)."""
    try:
        return tuple(a.type for a in acts.parse(act_string))
    except acts.ActParseError:
        return ()
