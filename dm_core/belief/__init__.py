"""The Hidden Information State belief tracker (Young et al. 2010): user-goal partitions split on demand."""

from dm_core.belief.config import BeliefConfig
from dm_core.belief.grounding import STATES as GROUNDING_STATES
from dm_core.belief.his import HISBelief, Hypothesis

__all__ = ["BeliefConfig", "GROUNDING_STATES", "HISBelief", "Hypothesis"]
