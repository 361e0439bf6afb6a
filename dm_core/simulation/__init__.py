"""The simulated user: agenda-based user model, error model, simulated appraisals, user profiles.

``DialogueEnv`` (a gymnasium environment) lives in ``dm_core.simulation.env`` and is imported lazily.
"""

from dm_core.simulation.agenda import AgendaUser, UserConfig
from dm_core.simulation.appraisal import AppraisalConfig, Cue, load_cues
from dm_core.simulation.behaviour import UserBehaviour, get_user, load_users
from dm_core.simulation.errors import ERROR_MODELS, DSTC2ErrorModel, ErrorModel, make_error_model
from dm_core.simulation.goal import Goal, GoalConfig, sample_goal, task_success
from dm_core.simulation.profiles import UserProfile, get_profile, load_profiles
from dm_core.simulation.rewards import TASK_REWARD, task_reward
from dm_core.simulation.simulator import SimReply, UserSimulator

__all__ = [
    "AgendaUser", "AppraisalConfig", "Cue", "DSTC2ErrorModel", "ERROR_MODELS", "ErrorModel", "Goal", "GoalConfig",
    "SimReply", "TASK_REWARD", "UserBehaviour", "UserConfig", "UserProfile", "UserSimulator", "get_profile",
    "get_user", "load_cues", "load_profiles", "load_users", "make_error_model", "sample_goal", "task_reward",
    "task_success",
]


def __getattr__(name: str):
    if name == "DialogueEnv":
        from dm_core.simulation.env import DialogueEnv
        return DialogueEnv
    raise AttributeError(name)
