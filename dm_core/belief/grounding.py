"""Dialogue history d: one grounding state per slot, updated deterministically from (system act, user act).

States: ``none`` (not talked about), ``informed`` (the user gave a value), ``grounded`` (the user affirmed
the system's confirmation of it, or let an implicit confirmation pass), ``denied`` (the user rejected the
value the system checked with a bare no, or denied a value), ``requested`` (the system asked and has no answer yet).
"""

from __future__ import annotations

import functools

import numpy as np

from dm_core.belief.acts_info import SystemActInfo, UserActInfo

STATES = ("none", "informed", "grounded", "denied", "requested")
NONE, INFORMED, GROUNDED, DENIED, REQUESTED = range(len(STATES))
STATE_INDEX = {s: i for i, s in enumerate(STATES)}
SPOKEN_STATES = (INFORMED, GROUNDED, DENIED)  # the user has spoken about the slot (the summary's ``SPOKEN``)
_IDENTITY = np.arange(len(STATES), dtype=np.int8)
_IMPLICIT = np.array([NONE, GROUNDED, GROUNDED, DENIED, REQUESTED], dtype=np.int8)


@functools.lru_cache(maxsize=4096)
def transition(slots: tuple[str, ...], system: SystemActInfo, user: UserActInfo) -> np.ndarray:
    """Table T (slots x states, read-only): the new state of slot s is ``T[s, old]``.

    A correction with values (``negate(s=w)``) denies the slots it corrects, not every value the system
    checked: after an offer that also stated the venue's price, "no, near the post office" is no word
    about the price. A yes to an offer grounds the values the user had given; the venue's other attributes
    the offer stated stay the user's unspoken slots (the user took the venue, not a new constraint).
    """
    informed = {s: v for s, v in user.informs}
    denied = {s for s, _ in user.denies}
    confirmed = dict(system.confirmed)
    checked = dict(system.checked)
    asked = set(system.asked)
    objects = user.negate or bool(user.denies)
    bare_negate = user.negate and not informed
    table = np.empty((len(slots), len(STATES)), dtype=np.int8)
    for i, slot in enumerate(slots):
        if slot in denied or (slot in checked and bare_negate):
            table[i] = DENIED
        elif slot in informed:
            table[i] = GROUNDED if checked.get(slot) == informed[slot] and not user.negate else INFORMED
        elif slot in checked and user.affirm:
            table[i] = _IMPLICIT if system.offer is not None else GROUNDED
        elif slot in checked and slot not in confirmed and not objects:
            table[i] = _IMPLICIT
        elif slot in asked:
            table[i] = REQUESTED
        else:
            table[i] = _IDENTITY
    table.setflags(write=False)
    return table
