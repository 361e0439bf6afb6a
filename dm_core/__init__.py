"""socialdm's dialogue manager: HIS belief tracking, KTD-Q learning and appraisal shaping (pure Python + numpy)."""

__version__ = "0.1.0"
