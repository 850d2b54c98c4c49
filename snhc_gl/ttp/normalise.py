"""Text normalisation: real-world text to speakable words, pauses and expression tags.

The semiotic classes (semiotic.py: dates, times, telephone numbers, money, measures,
fractions, decades, ordinals, ranges, house numbers, URLs and addresses, cardinals) become
words; so do abbreviations (by context: St. before a name is saint, after one street),
Roman numerals after names and in titles (Henry VIII, World War II) and acronyms (spelled
or read as words, from a table and then by their letters); Unicode punctuation and
accented Latin letters are folded to ASCII; punctuation becomes pauses (short after a comma,
long after a full stop). Characters that cannot be spoken (other scripts, emoji) are dropped
and counted, so the caller can warn once.
"""

from __future__ import annotations

import re
import unicodedata
from dataclasses import dataclass, field
from fractions import Fraction

from .numbers import cardinal, digits, ordinal, roman
from .semiotic import CLASSES, CURRENCY

#: How each letter is said when a token is spelled out (Table 1 symbols, stress digits).
LETTER_NAMES = {
    "a": "EY1", "b": "b IY1", "c": "s IY1", "d": "d IY1", "e": "IY1", "f": "EH1 f",
    "g": "JH IY1", "h": "EY1 CH", "i": "AY1", "j": "JH EY1", "k": "k EY1", "l": "EH1 l",
    "m": "EH1 m", "n": "EH1 n", "o": "OW1", "p": "p IY1", "q": "k y UW1", "r": "AA1 r",
    "s": "EH1 s", "t": "t IY1", "u": "y UW1", "v": "v IY1", "w": "d AH1 b AX0 l y UW0",
    "x": "EH1 k s", "y": "w AY1", "z": "z IY1",
}

#: Abbreviations read out in full; the trailing full stop is part of them, not a pause.
ABBREVIATIONS = {
    "dr": "doctor", "mr": "mister", "mrs": "missus", "ms": "miz", "prof": "professor",
    "jr": "junior", "sr": "senior", "st": "saint", "mt": "mount", "ave": "avenue",
    "rd": "road", "ln": "lane", "blvd": "boulevard", "etc": "et cetera", "vs": "versus",
    "approx": "approximately", "dept": "department", "inc": "incorporated", "ltd": "limited",
    "co": "company", "corp": "corporation", "no": "number", "nos": "numbers",
    "gov": "governor", "sen": "senator", "rep": "representative", "gen": "general",
    "col": "colonel", "capt": "captain", "lt": "lieutenant", "sgt": "sergeant",
    "rev": "reverend", "hon": "honorable", "pres": "president", "ft": "fort",
    "jan": "january", "feb": "february", "mar": "march", "apr": "april", "jun": "june",
    "jul": "july", "aug": "august", "sep": "september", "sept": "september",
    "oct": "october", "nov": "november", "dec": "december", "mon": "monday",
    "tue": "tuesday", "tues": "tuesday", "wed": "wednesday", "thu": "thursday",
    "thur": "thursday", "thurs": "thursday", "fri": "friday", "sat": "saturday",
    "sun": "sunday", "eg": "for example",
    "ie": "that is", "min": "minutes", "hr": "hours", "km": "kilometers", "kg": "kilograms",
}
#: What an abbreviation means after a name (Elm St., Sunset Blvd.) where it differs from
#: what it means before one (St. Louis, Dr. King).
AFTER_A_NAME = {"st": "street", "dr": "drive", "ft": "feet", "rd": "road", "ave": "avenue",
                "blvd": "boulevard", "ln": "lane"}
WEEKDAYS = {"mon", "tue", "tues", "wed", "thu", "thur", "thurs", "fri", "sat", "sun"}
#: Abbreviations read as such without their full stop too, where the neighbours fit.
UNSTOPPED = {"Ave", "Blvd", "St", "Dr", "Rd", "Mt", "Ln"}
#: Abbreviations that need their full stop to be recognised (else they are ordinary words).
NEEDS_STOP = {"no", "co", "st", "gen", "rep", "sen", "min", "mar", "jan", "dec", "inc", "rd",
              "col", "rev", "hon", "pres", "ft", "nos", *WEEKDAYS}
LONG_PAUSE, SHORT_PAUSE = ".!?", ",;:"
SYMBOLS = {"&": "and", "+": "plus", "=": "equals", "@": "at", "#": "number", "%": "percent",
           "/": "slash"}
#: Unicode punctuation folded before anything else (vulgar fractions: FRACTIONS).
FOLD = {"\u2018": "'", "\u2019": "'", "\u201a": "'", "\u201b": "'", "\u2032": "'",
        "\u201c": '"', "\u201d": '"', "\u201e": '"', "\u00ab": '"', "\u00bb": '"',
        "\u2013": " , ", "\u2014": " , ", "\u2015": " , ", "\u2012": "-", "\u2010": "-",
        "\u2011": "-", "\u2026": " . ", "\u00a0": " ", "\u2009": " ", "\u202f": " ",
        "\u00b7": " ", "\u2022": " , ", "\u00a1": "", "\u00bf": "", "\u2212": "-"}
KEPT = set(CURRENCY) | {"°", "¢"}  # not ASCII, but read (semiotic.py)
#: Acronyms people read as words, and ones they spell, whatever their letters suggest; any
#: other is read as a word when its letters can be (pronounceable), else spelled.
READ_AS_WORDS = {"NASA", "NATO", "UNESCO", "UNICEF", "NAFTA", "OPEC", "FIFA", "AIDS", "COVID",
                 "FEMA", "OSHA", "SARS", "LASER", "RADAR", "SCUBA", "DARPA", "ASEAN", "CERN",
                 "NOAA", "GIF", "PIN", "SIM", "ZIP", "POTUS", "SCOTUS", "UEFA", "NASDAQ"}
SPELLED_OUT = {"FBI", "CIA", "BBC", "CNN", "NBC", "CBS", "ABC", "NFL", "NBA", "MLB", "NHL",
               "IBM", "UN", "EU", "UK", "US", "USA", "HIV", "DNA", "RNA", "CEO", "CFO", "GOP",
               "NYPD", "LAPD", "FAQ", "ATM", "SUV", "TV", "PC", "AI", "GDP", "IMF", "WHO",
               "EPA", "FDA", "CDC", "NHS", "ID", "IQ", "MP", "MVP", "NYC", "DC", "NSA", "IRS",
               "DMV", "URL", "USB", "PDF", "HTML", "CPU", "GPU", "BMW", "UFO", "UCLA", "MIT",
               "NPR", "PBS", "ESPN", "HBO", "NCAA", "WTO", "OECD", "ICU", "ER", "VIP"}
#: Roman numerals: after a ruler's or a pope's name, the ordinal (Henry VIII: the eighth);
#: after a title word, the number (World War II: two); after another name, II-IV are a
#: family's (John Smith III: the third).
REGNAL = set("""henry edward elizabeth george louis charles william james richard john mary
    anne victoria philip benedict gregory pius leo innocent clement paul peter catherine
    frederick alexander nicholas ivan ramses ptolemy otto napoleon constantine justinian
    alfonso ferdinand isabella juan carlos felipe gustav harald olaf christian haakon frederik
    willem wilhelm friedrich ludwig rudolf joseph francis franz boniface urban sixtus martin
    malcolm david robert stephen matilda""".split())
TITLE_WORDS = set("""war chapter part volume vol act scene book bowl phase stage section
    article title type class level grade round season episode series apollo gemini mark
    vatican schedule appendix figure table psalm""".split())
ONSETS = set(("b bl br c ch cl cr d dr dw f fl fr g gl gn gr gw h j k kl kn kr l m n p ph pl "
              "pr ps qu r s sc sch scr sh shr sk sl sm sn sp sph spl spr st str sw t th thr "
              "tr tw v w wh wr x y z").split())

TAG = re.compile(r"\[[^\[\]]*\]")
_TOKEN = re.compile("|".join(
    [r"(?P<tag>\[[^\[\]]*\])"] + [f"(?P<{c.name}>{c.pattern})" for c in CLASSES] + [
        r"(?P<abbr>(?:[A-Za-z]\.){2,}|[A-Za-z]+\.)",
        r"(?P<word>[A-Za-z]+(?:'[A-Za-z]+)*'?)",
        r"(?P<punct>\.\.\.|[.!?,;:])",
        r"(?P<symbol>[&+=@#%/])"]))
_READERS = {c.name: c.read for c in CLASSES}


@dataclass(frozen=True)
class Piece:
    """One normalised token: a word to pronounce (`normalised` if the normaliser made it),
    a pause, or an expression tag (`text` holds the tag's inside)."""

    kind: str  # "word", "pause", "tag"
    text: str
    normalised: bool = False
    spelled: bool = False  # a letter name, spoken as such
    long: bool = False  # pauses: after a full stop
    origin: str = ""  # the text it came from, where the normaliser changed it


@dataclass
class Normalised:
    pieces: list[Piece] = field(default_factory=list)
    dropped: list[str] = field(default_factory=list)  # characters that cannot be spoken


def _vulgar(ch: str) -> str | None:
    """A vulgar fraction character (½, ¾) as ' 1/2' (after a number: 1½ -> 1 1/2)."""
    if unicodedata.category(ch) != "No" or "FRACTION" not in unicodedata.name(ch, ""):
        return None
    f = Fraction(unicodedata.numeric(ch)).limit_denominator(100)
    return f" {f.numerator}/{f.denominator} "


def fold(text: str) -> tuple[str, list[str]]:
    """Unicode punctuation to ASCII, accents stripped (café -> cafe); characters that are
    neither ASCII nor foldable are dropped and returned."""
    text = re.sub(r"(\d)\s?\u2013\s?(\d)", r"\1-\2", text)  # an en dash in 10–15: a range
    text = "".join(FOLD.get(ch) or _vulgar(ch) or ch for ch in text)
    out, dropped = [], []
    for ch in unicodedata.normalize("NFKD", text):
        if ch.isascii() or ch in KEPT:
            out.append(ch)
        elif unicodedata.combining(ch):
            continue  # the accent of a folded Latin letter
        elif unicodedata.category(ch).startswith(("Z", "C")):
            out.append(" ")
        else:
            dropped.append(ch)
            out.append(" ")
    return re.sub(r"(\d) (\d+/\d+) ", r"\1 \2 ", "".join(out)), dropped


def pronounceable(word: str) -> bool:
    """Can an unknown all-capitals token be read as a word (NASA) rather than spelled (FBI)?"""
    w = word.lower()
    if len(w) < 3 or not re.search(r"[aeiouy]", w):
        return False
    onset = re.match(r"[^aeiouy]*", w).group(0)
    if onset and onset not in ONSETS:
        return False
    return not re.search(r"[^aeiouy]{4,}", w) and not re.search(r"[aeiou]{3,}", w)


def spell(letters: str, origin: str) -> list[Piece]:
    return [Piece("word", ch.lower(), normalised=True, spelled=True, origin=origin)
            for ch in letters if ch.isalpha()]


def digit_words(digit: str, origin: str) -> list[Piece]:
    """A digit read on its own ("7": seven)."""
    return _words(digits(digit), origin)


def words_of(words: list[str], origin: str, known=lambda w: False) -> list[Piece]:
    """A class reader's words as pieces: "," a short pause, "#part" a part of an address
    (read as a word if it can be, else spelled)."""
    out: list[Piece] = []
    for w in words:
        if w == ",":
            out.append(Piece("pause", ","))
        elif w.startswith("#"):
            part = w[1:]
            if part.lower() == "www" or part.upper() in SPELLED_OUT or not (
                    known(part) or pronounceable(part)):
                out += spell(part, origin)
            else:
                out.append(Piece("word", part.lower(), normalised=True, origin=origin))
        else:
            out += _words([w], origin)
    return out


def _words(words: list[str], origin: str) -> list[Piece]:
    out = []
    for w in words:
        for part in w.split("-"):
            if part:
                out.append(Piece("word", part, normalised=True, origin=origin))
    return out


def normalise(text: str, known=lambda w: False) -> Normalised:
    """Pieces of a text. `known(word)` tells whether the lexicon has a word (used to decide
    between reading and spelling acronyms and address parts)."""
    folded, dropped = fold(text)
    result = Normalised(dropped=dropped)
    pieces = result.pieces
    matches = list(_TOKEN.finditer(folded))
    alpha = [m.group() for m in matches if m.lastgroup == "word"]
    shouting = len(alpha) >= 4 and sum(w.isupper() for w in alpha) / len(alpha) > 0.6
    for i, m in enumerate(matches):
        kind, tok = m.lastgroup, m.group()
        before = matches[i - 1].group() if i else ""
        if kind == "tag":
            pieces.append(Piece("tag", tok[1:-1]))
        elif kind in _READERS:
            words = _READERS[kind](tok, before)
            if kind == "date" and words[:1] == ["the"] and before.lower() == "the":
                words = words[1:]  # the 1st of May
            pieces += words_of(words, tok, known)
            nxt = matches[i + 1].group() if i + 1 < len(matches) else ""
            if tok.endswith(".") and (not nxt or nxt[:1].isupper()):  # at 9 a.m. Then
                pieces.append(Piece("pause", ".", long=True))
        elif kind == "abbr":
            pieces += _abbreviation(tok, matches, i, known)
        elif kind == "word" and tok in UNSTOPPED:  # Lexington Ave, Mt Lee
            pieces += _abbreviation(tok + ".", matches, i, known, stopped=False)
        elif kind == "word":
            after = matches[i + 1].group() if i + 1 < len(matches) else ""
            pieces += _roman(tok, before, after) or _word(tok, known, shouting)
        elif kind == "punct":
            pieces.append(Piece("pause", tok, long=tok[0] in LONG_PAUSE))
        elif kind == "symbol":
            pieces += _words([SYMBOLS[tok]], tok)
    return result


def _abbreviation(tok: str, matches, i: int, known, stopped: bool = True) -> list[Piece]:
    """An abbreviation, by its neighbours; `stopped`: written with its full stop (which may
    also end the sentence)."""
    body = tok.rstrip(".")
    key = body.lower().replace(".", "")
    at_end = i + 1 == len(matches) or (matches[i + 1].group()[:1].isupper() and key == "etc")
    if "." in body:  # e.g. i.e. U.S.A.
        if key in ABBREVIATIONS:
            return _words(ABBREVIATIONS[key].split(), tok)
        return spell(key, tok) + ([Piece("pause", ".", long=True)] if at_end else [])
    before = matches[i - 1].group() if i else ""
    nxt = matches[i + 1].group() if i + 1 < len(matches) else ""
    if key in AFTER_A_NAME and before[:1].isupper() and before.isalpha() \
            and not nxt[:1].isupper():  # Elm St. (not St. Louis)
        out = _words([AFTER_A_NAME[key]], tok)
        return out + ([Piece("pause", ".", long=True)] if stopped and (
            not nxt or nxt[:1].isupper()) else [])
    if key in ABBREVIATIONS and (key not in NEEDS_STOP or _fits(key, matches, i)) and (
            stopped or key not in AFTER_A_NAME or nxt[:1].isupper()):
        out = _words(ABBREVIATIONS[key].split(), tok)
        return out + ([Piece("pause", ".", long=True)] if stopped and at_end else [])
    if not stopped:
        return _word(body, known, False)
    # Not an abbreviation: a word ending a sentence.
    return (_roman(body, before, ".") or _word(body, known, False)) + [
        Piece("pause", ".", long=True)]


def _fits(key: str, matches, i: int) -> bool:
    """Short abbreviations that are also words ('no.', 'co.') need a fitting neighbour."""
    nxt = matches[i + 1].group() if i + 1 < len(matches) else ""
    if key in WEEKDAYS:  # Sat., Jan. 6 (not "sat.")
        return matches[i].group()[:1].isupper()
    if key in ("no", "nos"):
        return nxt[:1].isdigit()
    return bool(nxt[:1].isupper() or nxt[:1].isdigit()) if key != "st" else bool(nxt[:1].isupper())


def _roman(tok: str, before: str, after: str) -> list[Piece]:
    """A Roman numeral after a ruler's name, a title word or a family name (REGNAL,
    TITLE_WORDS); [] if `tok` is not one there. "I" only where it cannot be the pronoun
    (Elizabeth I of England, World War I.); C, D, L, M alone are letters (type C)."""
    n = roman(tok) if tok.isupper() and tok not in ("C", "D", "L", "M") else None
    if n is None or not before[:1].isalpha():
        return []
    if tok == "I" and after[:1].isalpha() and after not in ("of", "and"):
        return []
    name = before.lower()
    if name in REGNAL:
        return _words(["the"] + ordinal(n), tok)
    if name in TITLE_WORDS and (before[:1].isupper() or n >= 2):  # (not "the war I fought")
        return _words(cardinal(n), tok)
    if before[:1].isupper() and before[1:].islower() and 2 <= n <= 4:  # John Smith III
        return _words(["the"] + ordinal(n), tok)
    return []


def _word(tok: str, known, shouting: bool) -> list[Piece]:
    word = tok.strip("'")
    if not word:
        return []
    if word in READ_AS_WORDS and not shouting:
        return [Piece("word", word)]
    if word in SPELLED_OUT and not shouting:
        return spell(word, tok)
    if word.isupper() and len(word) >= 2 and not shouting:
        # An acronym: read as a word when it can be (NASA), else letter by letter (FBI).
        # Short ones are read only when the lexicon knows them (CMUdict spells CIA itself).
        readable = pronounceable(word) and (len(word) > 3 or known(word))
        if not readable and not (len(word) > 3 and known(word)):
            return spell(word, tok)
    return [Piece("word", word)]
