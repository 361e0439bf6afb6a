"""Text normalisation: case, punctuation, contractions, common misspellings, fillers and stutters.

The parser and the lexicon both go through ``tokens`` so that synonyms may be written naturally
("doesn't matter", "4-star") and still match what users type.
"""

from __future__ import annotations

import re

FILLERS = frozenset({"uh", "um", "uhm", "umm", "er", "erm", "ehm", "ah", "hmm", "mm", "like"})

SPELLING = {
    "wot": "what", "wat": "what", "whats": "what is", "wots": "what is", "wats": "what is",
    "wheres": "where is", "thats": "that is",
    "theres": "there is", "hows": "how is", "im": "i am", "ive": "i have", "dont": "do not",
    "doesnt": "does not", "didnt": "did not", "isnt": "is not", "arent": "are not", "wasnt": "was not",
    "cant": "can not", "cannot": "can not", "wont": "will not", "wouldnt": "would not",
    "pls": "please", "plz": "please", "pleas": "please", "plese": "please", "u": "you", "ur": "your",
    "thx": "thanks", "thanx": "thanks", "thnks": "thanks", "yeh": "yeah", "yea": "yeah",
    "okey": "okay", "k": "ok", "lookin": "looking", "wanna": "want to", "gonna": "going to",
    "dunno": "do not know", "goodbye": "good bye",
}

_S_IS = frozenset({"what", "that", "it", "there", "where", "here", "who", "how", "he", "she"})
_CLAUSE_BREAK = re.compile(r"[,.;:!?]+")
_NON_WORD = re.compile(r"[^a-z0-9' ]+")
_CONTRACTION = re.compile(r"\b([a-z]+)'(s|m|re|ve|d|ll|t)\b")
_AFFIRM_NOISE = re.compile(r"\b(uh huh|mm hmm|mhm)\b")
_GLUED_DIGITS = re.compile(r"(?<=[a-z(\[{<=_*#@$%^+|\\])\d+")
_NEG = {"can't": "can not", "won't": "will not", "shan't": "shall not"}


def _expand(match: re.Match) -> str:
    word, suffix = match.group(1), match.group(2)
    if suffix == "t" and word.endswith("n"):
        return f"{word[:-1]} not"
    if suffix == "s":
        return f"{word} is" if word in _S_IS else word + "s"
    return f"{word} " + {"m": "am", "re": "are", "ve": "have", "d": "would", "ll": "will"}.get(suffix, suffix)


def clauses(text: str) -> list[list[str]]:
    """Split ``text`` into clauses (at punctuation) of normalised tokens; empty clauses dropped.

    Digits glued to a word or a bracket ("alert(1)", "room101") are part of that word, never a number.
    """
    text = text.lower().replace("\u2019", "'").replace("&", " and ")
    text = _GLUED_DIGITS.sub("", text)
    text = _AFFIRM_NOISE.sub(lambda m: m.group(0).replace(" ", ""), text)
    for k, v in _NEG.items():
        text = text.replace(k, v)
    out: list[list[str]] = []
    for part in _CLAUSE_BREAK.split(text):
        part = _NON_WORD.sub(" ", part.replace("-", " ").replace("/", " "))
        part = _CONTRACTION.sub(_expand, part).replace("'", "")
        words: list[str] = []
        for raw in part.split():
            for w in SPELLING.get(raw, raw).split():
                if w in FILLERS or (words and words[-1] == w):
                    continue
                words.append(w)
        if words:
            out.append(words)
    return out


def tokens(text: str) -> tuple[str, ...]:
    """All normalised tokens of ``text`` in one sequence (used for lexicon phrases)."""
    return tuple(w for c in clauses(text) for w in c)
