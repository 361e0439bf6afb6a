"""Dialogue state tracking on recorded calls (DSTC2's format): replay, score, and fit the belief's terms."""
