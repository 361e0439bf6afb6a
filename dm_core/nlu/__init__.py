"""Natural-language understanding: typed text or an ASR N-best list to an N-best list of user acts."""

from dm_core.nlu.parser import ACT_ORDER, Parser

__all__ = ["ACT_ORDER", "Parser"]
