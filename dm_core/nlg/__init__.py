"""Language generation: system acts -> words for participants, user acts -> words for the simulated user."""

from dm_core.nlg.phrases import Phrases, finish
from dm_core.nlg.system import NLG
from dm_core.nlg.templates import TemplateError, load_templates
from dm_core.nlg.user import UserNLG

__all__ = ["NLG", "Phrases", "TemplateError", "UserNLG", "finish", "load_templates"]
