"""Scoring a letter-to-sound front end against CMUdict: word accuracy and phoneme error rate,
stress ignored, a hypothesis counted right when it equals any of a word's pronunciations."""

from __future__ import annotations

from collections.abc import Iterable, Sequence

#: Table 1 symbol -> ARPAbet, stress dropped (AX is unstressed AH, nx is NG).
PAPER_TO_ARPABET = {"AX": "AH", "nx": "NG", "HH": "HH", "CH": "CH", "JH": "JH", "TH": "TH",
                    "DH": "DH", "SH": "SH", "ZH": "ZH"}

#: espeak-ng en-us mnemonics -> ARPAbet (reference/lipsync_peers.md §7.3); some are two.
ESPEAK_TO_ARPABET = {
    "p": "P", "b": "B", "t": "T", "d": "D", "k": "K", "g": "G", "tS": "CH", "dZ": "JH",
    "f": "F", "v": "V", "T": "TH", "D": "DH", "s": "S", "z": "Z", "S": "SH", "Z": "ZH",
    "h": "HH", "m": "M", "n": "N", "N": "NG", "l": "L", "r": "R", "w": "W", "j": "Y",
    "t#": "T", "t2": "T", "d#": "D", "z#": "Z", "z/2": "Z", "l/2": "L", "r-": "R", "r/": "R",
    "?": "T", "n-": "AH N", "m-": "AH M", "@L": "AH L", "w#": "W", "x": "K",
    "@": "AH", "@2": "AH", "@5": "AH", "a#": "AH", "3": "ER", "3:": "ER", "a": "AE",
    "a2": "AE", "aa": "AE", "A:": "AA", "A@": "AA R", "A#": "AE", "0": "AA", "0#": "AA",
    "02": "AH", "O2": "AO", "O:": "AO", "O": "AO", "O@": "AO R", "o@": "AO R", "V": "AH",
    "U": "UH", "u:": "UW", "U@": "UH R", "E": "EH", "E2": "EH", "E#": "EH", "e#": "EH",
    "e@": "EH R", "I": "IH", "I2": "IH", "I#": "IH", "I2#": "IH", "i": "IY", "i:": "IY",
    "i@": "IY AH", "i@3": "IH R", "eI": "EY", "aI": "AY", "OI": "OY", "aU": "AW",
    "oU": "OW", "oU#": "OW", "aI@": "AY AH", "aI3": "AY ER", "aU@": "AW ER", "IR": "ER",
    "VR": "ER", "o:": "OW", "e:": "EY", "A~": "AA N", "O~": "AO N", "@r": "ER", "3:r": "ER",
}


def paper_to_arpabet(symbols: Iterable[str]) -> tuple[str, ...]:
    return tuple(PAPER_TO_ARPABET.get(s, s.upper()) for s in symbols)


def espeak_to_arpabet(mnemonics: str) -> tuple[str, ...]:
    """'h @ l 'oU' -> ('HH', 'AH', 'L', 'OW'); stress and length marks are dropped, unknown
    mnemonics are kept as they are (so they count as errors)."""
    out: list[str] = []
    for tok in mnemonics.split():
        tok = tok.strip("',%=_|;")
        if tok:
            out.extend(ESPEAK_TO_ARPABET.get(tok, tok).split())
    return tuple(out)


def edit_distance(a: Sequence[str], b: Sequence[str]) -> int:
    row = list(range(len(b) + 1))
    for i, x in enumerate(a, 1):
        diag, row[0] = row[0], i
        for j, y in enumerate(b, 1):
            diag, row[j] = row[j], min(row[j] + 1, row[j - 1] + 1, diag + (x != y))
    return row[-1]


def score(pairs: Iterable[tuple[Sequence[str], Sequence[Sequence[str]]]]) -> tuple[float, float]:
    """(word accuracy, phoneme error rate) of (hypothesis, references) pairs. The error of a
    word is its edit distance to the nearest reference, over that reference's length."""
    words = right = errors = length = 0
    for hyp, refs in pairs:
        hyp = tuple(hyp)
        refs = [tuple(r) for r in refs]
        words += 1
        right += hyp in refs
        e, n = min((edit_distance(hyp, r), len(r)) for r in refs)
        errors += e
        length += n
    if not words:
        raise ValueError("nothing to score")
    return right / words, errors / max(length, 1)
