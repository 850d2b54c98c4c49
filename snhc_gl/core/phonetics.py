"""The paper's phoneme inventory (Table 1) and its 18 visemes (Table 2).

Symbols are written exactly as the paper writes them: consonants mostly in lower case
(`p`, `nx`, `r`), the others in upper case (`CH`, `TH`, `HH`, `AX`, ...).
"""

from __future__ import annotations

import enum
from dataclasses import dataclass

from . import ipa


class PhonemeClass(enum.Enum):
    """Table 1's nine classes (the paper's Fig. 2 classification of US phonetics)."""

    COP = "oral plosive"
    COA = "oral affricate"
    COF = "oral fricative"
    CSN = "sonorant nasal"
    CSL = "sonorant liquid"
    CSG = "sonorant glide"
    VC = "vowel, checked"
    VS = "vowel, schwa"
    VF = "vowel, free"

    @property
    def is_vowel(self) -> bool:
        return self.name.startswith("V")


@dataclass(frozen=True)
class Phoneme:
    symbol: str
    cls: PhonemeClass
    example: str
    description: str
    parts: tuple[str, ...] = ()  # Table 1's "X=A+B" decompositions (affricates, diphthongs)

    @property
    def is_vowel(self) -> bool:
        return self.cls.is_vowel

    @property
    def is_diphthong(self) -> bool:
        return self.is_vowel and bool(self.parts)


_C = PhonemeClass
#: Table 1, row by row, in the paper's order.
TABLE1: tuple[Phoneme, ...] = (
    Phoneme("p", _C.COP, "pin", "Voiceless bilabial plosive"),
    Phoneme("b", _C.COP, "bin", "Voiced bilabial plosive"),
    Phoneme("t", _C.COP, "tin meter", "Voiceless alveolar plosive & alveolar flap"),
    Phoneme("d", _C.COP, "dig", "Voiced alveolar plosive"),
    Phoneme("k", _C.COP, "kin", "Voiceless velar plosive"),
    Phoneme("g", _C.COP, "give", "Voiced velar plosive"),
    Phoneme("CH", _C.COA, "chin", "Voiceless alveolar affricate", ("t", "SH")),
    Phoneme("JH", _C.COA, "edge", "Voiced alveolar affricate", ("d", "ZH")),
    Phoneme("f", _C.COF, "fork", "Voiceless labiodental fricative"),
    Phoneme("v", _C.COF, "vat", "Voiced labiodental fricative"),
    Phoneme("TH", _C.COF, "thin", "Voiceless dental fricative"),
    Phoneme("DH", _C.COF, "this", "Voiced dental fricative"),
    Phoneme("s", _C.COF, "sin", "Voiceless alveolar fricative"),
    Phoneme("z", _C.COF, "zing", "Voiced alveolar fricative"),
    Phoneme("SH", _C.COF, "shin", "Voiceless postalveolar fricative"),
    Phoneme("ZH", _C.COF, "azure", "Voiced postalveolar fricative"),
    Phoneme("HH", _C.COF, "hit", "Voiceless glottal fricative"),
    Phoneme("m", _C.CSN, "aim", "Bilabial nasal"),
    Phoneme("n", _C.CSN, "pan", "Alveolar nasal"),
    Phoneme("nx", _C.CSN, "thing", "Velar nasal"),
    Phoneme("r", _C.CSL, "red", "Retroflex approximant"),
    Phoneme("l", _C.CSL, "lid elbow",
            "Alveolar lateral approximant Velar lateral approximant"),
    Phoneme("w", _C.CSG, "wasp", "Labiovelar sonorant glide"),
    Phoneme("y", _C.CSG, "yard", "Palatal sonorant glide"),
    Phoneme("IH", _C.VC, "pit", "Front close unrounded (lax)"),
    Phoneme("EH", _C.VC, "pet", "Front open-mid unrounded"),
    Phoneme("AE", _C.VC, "pat", "Front open unrounded (tense)"),
    Phoneme("OW", _C.VC, "go", "Back close-mid round"),
    Phoneme("AH", _C.VC, "cut", "Open-mid back unrounded"),
    Phoneme("UH", _C.VC, "book", "Back close-mid unrounded (lax)"),
    Phoneme("AX", _C.VS, "about", "Central close mid (schwa)"),
    Phoneme("IY", _C.VF, "ease", "Front close unrounded"),
    Phoneme("EY", _C.VF, "ate", "Front close-mid unrounded (tense)"),
    Phoneme("AY", _C.VF, "tie", "Diphthong", ("AA", "IH")),
    Phoneme("OY", _C.VF, "toy", "Diphthong", ("AO", "IH")),
    Phoneme("UW", _C.VF, "lose", "Back close round"),
    Phoneme("AW", _C.VF, "foul", "Diphthong", ("AA", "UH")),
    Phoneme("ER", _C.VF, "furs", "Central open-mid unrounded rhoticized"),
    Phoneme("AA", _C.VF, "car", "Back open unrounded"),
    Phoneme("AO", _C.VF, "cause", "Open-mid back round"),
)

PHONEMES: dict[str, Phoneme] = {p.symbol: p for p in TABLE1}

#: Table 2: the 18 visemes (FAP 1 viseme_select) and the phonemes each one shows.
#: Viseme 0 is silence (the neutral face), as in MPEG-4. The paper writes /NX/ in Table 2
#: and `nx` in Table 1; Table 1's spelling is used throughout.
VISEMES: dict[int, tuple[str, ...]] = {
    0: (),
    1: ("p", "b", "m"),
    2: ("f", "v"),
    3: ("TH", "DH"),
    4: ("t", "d", "y"),
    5: ("k", "g"),
    6: ("CH", "JH", "SH", "ZH"),
    7: ("s", "z"),
    8: ("n", "l", "nx"),
    9: ("r", "w"),
    10: ("AA", "AH"),
    11: ("EH", "AE", "EY", "HH"),
    12: ("IH", "IY"),
    13: ("OW",),
    14: ("UH",),
    15: ("UW",),
    16: ("AX",),
    17: ("ER",),
    18: ("AO",),
}

class Viseme(enum.IntEnum):
    """Table 2's visemes by the phonemes they show (0: silence, the neutral face)."""

    SILENCE = 0  # the neutral face
    P_B_M = 1  # lips pressed together
    F_V = 2  # lower lip against the upper teeth
    TH_DH = 3  # tongue between the teeth
    T_D_Y = 4
    K_G = 5
    CH_JH_SH_ZH = 6  # lips pushed forward
    S_Z = 7
    N_L_NX = 8
    R_W = 9  # lips rounded
    AA_AH = 10  # the widest open
    EH_AE_EY_HH = 11
    IH_IY = 12  # lips spread
    OW = 13  # rounded, open
    UH = 14
    UW = 15  # rounded, narrow
    AX = 16
    ER = 17
    AO = 18


_VISEME_OF = {sym: v for v, syms in VISEMES.items() for sym in syms}

#: Share of a diphthong's duration given to its first part. The paper: "shorter duration at
#: the beginning of the utterance and longer at the end".
DIPHTHONG_FIRST_SHARE = 0.4

#: The pseudo-phoneme for silence (pauses, the start and end of an utterance).
SILENCE = "_"


#: Table 1 -> IPA (what the trace shows beside each English phoneme).
TABLE1_IPA = {
    "p": "p", "b": "b", "t": "t", "d": "d", "k": "k", "g": "ɡ", "CH": "tʃ", "JH": "dʒ",
    "f": "f", "v": "v", "TH": "θ", "DH": "ð", "s": "s", "z": "z", "SH": "ʃ", "ZH": "ʒ",
    "HH": "h", "m": "m", "n": "n", "nx": "ŋ", "r": "ɹ", "l": "l", "w": "w", "y": "j",
    "IH": "ɪ", "EH": "ɛ", "AE": "æ", "OW": "oʊ", "AH": "ʌ", "UH": "ʊ", "AX": "ə",
    "IY": "i", "EY": "eɪ", "AY": "aɪ", "OY": "ɔɪ", "UW": "u", "AW": "aʊ", "ER": "ɝ",
    "AA": "ɑ", "AO": "ɔ",
}


def ipa_symbol(ipa_text: str) -> str:
    """The symbol of a phoneme of another language: its IPA between slashes (so that no
    IPA symbol is taken for Table 1's: IPA y is a vowel, Table 1's y the glide j)."""
    return f"/{ipa_text}/"


def is_ipa(symbol: str) -> bool:
    return symbol.startswith("/")


def ipa_of(symbol: str) -> str:
    """The phoneme in IPA ("" for silence)."""
    return symbol[1:-1] if is_ipa(symbol) else TABLE1_IPA.get(symbol, "")


def shown(symbol: str) -> str:
    """The symbol as outputs show it: Table 1's, or the IPA itself."""
    return ipa_of(symbol) if is_ipa(symbol) else symbol


def is_vowel(symbol: str) -> bool:
    return ipa.is_vowel(ipa_of(symbol)) if is_ipa(symbol) else PHONEMES[symbol].is_vowel


def viseme_of(symbol: str) -> Viseme:
    """Table 2's viseme for a phoneme symbol (SILENCE, 0, for silence); an IPA symbol's
    from the IPA table (its first part; a diphthong is split first)."""
    if symbol == SILENCE:
        return Viseme.SILENCE
    if is_ipa(symbol):
        shown_as = ipa.parts(ipa_of(symbol))
        return Viseme(ipa.viseme(shown_as[0])) if shown_as else Viseme.SILENCE
    try:
        return Viseme(_VISEME_OF[symbol])
    except KeyError:
        raise KeyError(f"{symbol!r} is not a phoneme of Table 1 (diphthongs are split "
                       "first: see split_diphthong)") from None


def split_diphthong(symbol: str, start: float, end: float) -> list[tuple[str, float, float]]:
    """The parts of a phoneme as (symbol, start, end); a diphthong gives two, shorter first
    (an IPA diphthong of three vowels: the first part as long, the others sharing the rest)."""
    if is_ipa(symbol):
        shown_as = ipa.parts(ipa_of(symbol))
        if len(shown_as) < 2:
            return [(symbol, start, end)]
        mid = start + (end - start) * DIPHTHONG_FIRST_SHARE
        step = (end - mid) / (len(shown_as) - 1)
        return [(ipa_symbol(shown_as[0]), start, mid)] + [
            (ipa_symbol(p), mid + step * k, mid + step * (k + 1))
            for k, p in enumerate(shown_as[1:])]
    ph = PHONEMES.get(symbol)
    if ph is None or not ph.is_diphthong:
        return [(symbol, start, end)]
    first, second = ph.parts
    mid = start + (end - start) * DIPHTHONG_FIRST_SHARE
    return [(first, start, mid), (second, mid, end)]


# ---- crosswalks to other viseme sets (reference/lipsync_peers.md §1.3, §3) -----------------

#: MPEG-4's 15 visemes (FAP 1 viseme_select; the Oculus/OpenXR set uses the same names).
MPEG4_VISEMES = ("sil", "PP", "FF", "TH", "DD", "kk", "CH", "SS", "nn", "RR", "aa", "E", "ih",
                 "oh", "ou")

#: The paper's viseme (Table 2) -> MPEG-4's. 16 (schwa) is shown as E, 17 (ER) as RR, 18 (AO)
#: as oh, 15 (UW) with 14 (UH) as ou; the rest keep their number.
PAPER_TO_MPEG4 = {v: v for v in range(15)} | {15: 14, 16: 11, 17: 9, 18: 13}

#: MPEG-4's viseme -> the paper's viseme whose FAPs draw it (for .fap files from elsewhere).
MPEG4_TO_PAPER = {v: Viseme(v) for v in range(15)}

#: Preston Blair's mouth shapes as Rhubarb names them, in its order: A-F the basic six
#: (closed, teeth, open, wide, rounded, puckered), G (f v), H (l) and X (rest) optional.
RHUBARB_SHAPES = "ABCDEFGHX"
#: The paper's viseme -> Rhubarb Lip Sync's mouth shape (A-H, X; Hanna-Barbera letters).
PAPER_TO_RHUBARB = {0: "X", 1: "A", 2: "G", 3: "B", 4: "B", 5: "B", 6: "B", 7: "B", 8: "B",
                    9: "F", 10: "D", 11: "C", 12: "B", 13: "F", 14: "F", 15: "F", 16: "C",
                    17: "E", 18: "E"}
#: The other way: each mouth shape as the paper's viseme drawing it (a Moho track's shape,
#: a drawn character's): the first viseme PAPER_TO_RHUBARB gives that shape, and for H,
#: Rhubarb's long L that no viseme is given as, viseme 8 (n, l).
RHUBARB_TO_PAPER = {shape: min((v for v, s in PAPER_TO_RHUBARB.items() if s == shape),
                               default=8) for shape in RHUBARB_SHAPES}

#: Table 1 phoneme -> Amazon Polly's en-US viseme (phoneme based, as Polly's table is).
PHONEME_TO_POLLY = {
    "p": "p", "b": "p", "m": "p", "t": "t", "d": "t", "n": "t", "l": "t", "CH": "S", "JH": "S",
    "SH": "S", "ZH": "S", "TH": "T", "DH": "T", "f": "f", "v": "f", "k": "k", "g": "k",
    "HH": "k", "nx": "k", "y": "i", "r": "r", "s": "s", "z": "s", "w": "u", "AX": "@",
    "ER": "E", "AE": "a", "AY": "a", "AW": "a", "AA": "a", "EY": "e", "EH": "E", "IY": "i",
    "IH": "i", "UW": "u", "UH": "u", "AH": "E", "AO": "O", "OY": "O", "OW": "o",
}

#: The paper's viseme -> Polly's, for the phonemes of other languages (IPA), which Polly's
#: English table does not name: the Polly viseme its English phonemes of that viseme have.
VISEME_TO_POLLY = {1: "p", 2: "f", 3: "T", 4: "t", 5: "k", 6: "S", 7: "s", 8: "t", 9: "r",
                   10: "a", 11: "E", 12: "i", 13: "o", 14: "u", 15: "u", 16: "@", 17: "E",
                   18: "O"}


def polly_of(part: str) -> str:
    """Polly's viseme of a phoneme part (after split_diphthong)."""
    return VISEME_TO_POLLY[viseme_of(part)] if is_ipa(part) else PHONEME_TO_POLLY[part]
