"""Simulation fixtures: a one-act-per-turn profile and a user factory (helpers are in sim_helpers)."""

from __future__ import annotations

import numpy as np
import pytest

from dm_core.simulation import AgendaUser, UserProfile


@pytest.fixture
def one_act() -> UserProfile:
    return UserProfile("one", patience=3, acts_per_turn=(1.0,))


@pytest.fixture
def make_user(one_act):
    def make(domain, profile=None, seed: int = 0, **kw) -> AgendaUser:
        return AgendaUser(domain, profile or one_act, np.random.default_rng(seed), **kw)
    return make
