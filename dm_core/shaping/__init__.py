"""Rewards from appraisals: potential-based shaping of the users' thumbs-up/down (paper §2.12).

Variants (``make_shaper(variant, **params)``): ``none``; ``cumulative`` (A, a running appraisal score as
potential); ``learned`` (B, a Kalman-fitted state potential Φ̂(s) ≈ E[ψ | s]); ``advice`` (C, a fitted
state–action potential with Wiewiora's look-ahead advice); ``naive`` (D, r + λψ, not potential-based).
"""

from dm_core.shaping.base import Shaper, make_shaper, shaper_class, shaper_from_dict
from dm_core.shaping.cumulative import CumulativeShaper
from dm_core.shaping.learned import AdviceShaper, LearnedPotentialShaper
from dm_core.shaping.simple import NaiveShaper, NoShaper

__all__ = [
    "AdviceShaper", "CumulativeShaper", "LearnedPotentialShaper", "NaiveShaper", "NoShaper", "Shaper",
    "make_shaper", "shaper_class", "shaper_from_dict",
]
