"""Text normalisation: real-world text to speakable words, pauses and expression tags.

Numbers (cardinals, ordinals, decimals, negatives, years, times, currency, percentages),
abbreviations, acronyms, URLs and e-mail addresses become words; Unicode punctuation and
accented Latin letters are folded to ASCII; punctuation becomes pauses (short after a comma,
long after a full stop). Characters that cannot be spoken (other scripts, emoji) are dropped
and counted, so the caller can warn once.
"""

from __future__ import annotations

import re
import unicodedata
from dataclasses import dataclass, field

ONES = ("zero one two three four five six seven eight nine ten eleven twelve thirteen "
        "fourteen fifteen sixteen seventeen eighteen nineteen").split()
TENS = "_ _ twenty thirty forty fifty sixty seventy eighty ninety".split()
SCALES = ((10 ** 12, "trillion"), (10 ** 9, "billion"), (10 ** 6, "million"),
          (1000, "thousand"))
ORDINAL = {"one": "first", "two": "second", "three": "third", "five": "fifth",
           "eight": "eighth", "nine": "ninth", "twelve": "twelfth"}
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
    "rd": "road", "etc": "et cetera", "vs": "versus", "approx": "approximately",
    "dept": "department", "inc": "incorporated", "ltd": "limited", "co": "company",
    "corp": "corporation", "no": "number", "gov": "governor", "sen": "senator",
    "rep": "representative", "gen": "general", "capt": "captain", "lt": "lieutenant",
    "sgt": "sergeant", "jan": "january", "feb": "february", "mar": "march", "apr": "april",
    "jun": "june", "jul": "july", "aug": "august", "sep": "september", "sept": "september",
    "oct": "october", "nov": "november", "dec": "december", "eg": "for example",
    "ie": "that is", "min": "minutes", "hr": "hours", "km": "kilometres", "kg": "kilograms",
}
#: Abbreviations that need their full stop to be recognised (else they are ordinary words).
NEEDS_STOP = {"no", "co", "st", "gen", "rep", "sen", "min", "mar", "jan", "dec", "inc", "rd"}
SYMBOLS = {"&": "and", "+": "plus", "=": "equals", "@": "at", "#": "number", "%": "percent",
           "/": "slash"}
CURRENCY = {"$": ("dollar", "dollars", "cent", "cents"), "£": ("pound", "pounds", "penny", "pence"),
            "€": ("euro", "euros", "cent", "cents"), "¥": ("yen", "yen", "sen", "sen")}
#: Unicode punctuation folded before anything else.
FOLD = {"\u2018": "'", "\u2019": "'", "\u201a": "'", "\u201b": "'", "\u2032": "'",
        "\u201c": '"', "\u201d": '"', "\u201e": '"', "\u00ab": '"', "\u00bb": '"',
        "\u2013": " , ", "\u2014": " , ", "\u2015": " , ", "\u2012": "-", "\u2010": "-",
        "\u2011": "-", "\u2026": " . ", "\u00a0": " ", "\u2009": " ", "\u202f": " ",
        "\u00b7": " ", "\u2022": " , ", "\u00a1": "", "\u00bf": ""}
LONG_PAUSE, SHORT_PAUSE = ".!?", ",;:"
#: English onsets: an unknown all-capitals token is read as a word only if it begins with one.
ONSETS = set(("b bl br c ch cl cr d dr dw f fl fr g gl gn gr gw h j k kl kn kr l m n p ph pl "
              "pr ps qu r s sc sch scr sh shr sk sl sm sn sp sph spl spr st str sw t th thr "
              "tr tw v w wh wr x y z").split())

TAG = re.compile(r"\[[^\[\]]*\]")
_TOKEN = re.compile(r"""
    (?P<tag>\[[^\[\]]*\])
  | (?P<url>(?:https?://|www\.)[^\s,;!?"()]+[^\s,;!?"().:])
  | (?P<email>[A-Za-z0-9._%+-]+@[A-Za-z0-9.-]+\.[A-Za-z]{2,})
  | (?P<money>[$£€¥]\s?\d[\d,]*(?:\.\d+)?(?:\s?(?:million|billion|thousand))?)
  | (?P<time>\d{1,2}:\d{2}(?:\s?[aApP]\.?[mM]\.?)?)
  | (?P<percent>-?\d[\d,]*(?:\.\d+)?\s?%)
  | (?P<ordinal>\d+(?:st|nd|rd|th)\b)
  | (?P<range>\b\d{1,4}-\d{1,4}\b)
  | (?P<number>(?<![\w.])-?\d[\d,]*(?:\.\d+)?|\d[\d,]*(?:\.\d+)?)
  | (?P<abbr>(?:[A-Za-z]\.){2,}|[A-Za-z]+\.)
  | (?P<word>[A-Za-z]+(?:'[A-Za-z]+)*'?)
  | (?P<punct>\.\.\.|[.!?,;:])
  | (?P<symbol>[&+=@#%/])
""", re.VERBOSE)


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


def fold(text: str) -> tuple[str, list[str]]:
    """Unicode punctuation to ASCII, accents stripped (café -> cafe); characters that are
    neither ASCII nor foldable are dropped and returned."""
    text = "".join(FOLD.get(ch, ch) for ch in text)
    out, dropped = [], []
    for ch in unicodedata.normalize("NFKD", text):
        if ch.isascii():
            out.append(ch)
        elif unicodedata.combining(ch):
            continue  # the accent of a folded Latin letter
        elif ch in CURRENCY:
            out.append(ch)
        elif unicodedata.category(ch).startswith(("Z", "C")):
            out.append(" ")
        else:
            dropped.append(ch)
            out.append(" ")
    return "".join(out), dropped


def cardinal(n: int) -> list[str]:
    if n < 0:
        return ["minus"] + cardinal(-n)
    if n < 20:
        return [ONES[n]]
    if n < 100:
        return [TENS[n // 10]] + ([ONES[n % 10]] if n % 10 else [])
    if n < 1000:
        return [ONES[n // 100], "hundred"] + (cardinal(n % 100) if n % 100 else [])
    for scale, name in SCALES:
        if n >= scale:
            rest = cardinal(n % scale) if n % scale else []
            return cardinal(n // scale) + [name] + rest
    raise AssertionError(n)


def ordinal(n: int) -> list[str]:
    words = cardinal(n)
    last = words[-1]
    if last in ORDINAL:
        words[-1] = ORDINAL[last]
    elif last.endswith("y"):
        words[-1] = last[:-1] + "ieth"
    else:
        words[-1] = last + "th"
    return words


def year(n: int) -> list[str]:
    """1999 -> nineteen ninety nine; 1905 -> nineteen oh five; 2000 -> two thousand;
    2024 -> twenty twenty four."""
    if 2000 <= n <= 2009 or n % 1000 == 0:
        return cardinal(n)
    hi, lo = divmod(n, 100)
    if lo == 0:
        return cardinal(hi) + ["hundred"]
    return cardinal(hi) + (["oh"] + cardinal(lo) if lo < 10 else cardinal(lo))


def number(text: str) -> list[str]:
    """'-3.14' -> minus three point one four; '1,250' -> one thousand two hundred fifty;
    a plain four-digit number from 1000 to 2099 is read as a year."""
    neg = text.startswith("-")
    body = text.lstrip("-").replace(",", "")
    whole, _, frac = body.partition(".")
    if not whole:
        whole = "0"
    n = int(whole)
    if not neg and not frac and "," not in text and len(whole) == 4 and 1000 <= n <= 2099:
        words = year(n)
    elif len(whole) > 15:
        words = [ONES[int(d)] for d in whole]  # too long to say as one number
    else:
        words = cardinal(n)
    if frac:
        words += ["point"] + [ONES[int(d)] for d in frac]
    return (["minus"] if neg else []) + words


def money(text: str) -> list[str]:
    symbol, amount = text[0], text[1:].strip()
    scale = ""
    for s in ("million", "billion", "thousand"):
        if amount.endswith(s):
            amount, scale = amount[: -len(s)].strip(), s
    one, many, sub_one, sub_many = CURRENCY[symbol]
    whole, _, frac = amount.replace(",", "").partition(".")
    if scale:  # $3.5 million -> three point five million dollars
        return number(amount) + [scale, many]
    units = int(whole or 0)
    cents = int((frac + "00")[:2]) if frac else 0
    words = []
    if units or not cents:
        words += cardinal(units) + [one if units == 1 else many]
    if cents:
        words += (["and"] if units else []) + cardinal(cents) + [sub_one if cents == 1 else sub_many]
    return words


def clock(text: str) -> list[str]:
    """'7:30' -> seven thirty; '7:05 pm' -> seven oh five p m; '7:00' -> seven o'clock."""
    m = re.match(r"(\d{1,2}):(\d{2})\s?([aApP])?", text)
    h, mins, ampm = int(m.group(1)), int(m.group(2)), m.group(3)
    words = cardinal(h)
    if mins == 0:
        words += [] if ampm else ["o'clock"]
    elif mins < 10:
        words += ["oh"] + cardinal(mins)
    else:
        words += cardinal(mins)
    if ampm:
        words += [ampm.lower(), "m"]
    return words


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
    return _words(number(digit), origin)


def _words(words: list[str], origin: str) -> list[Piece]:
    out = []
    for w in words:
        for part in w.split("-"):
            if part:
                out.append(Piece("word", part, normalised=True, origin=origin))
    return out


def _address(text: str, known) -> list[Piece]:
    """URLs and e-mail addresses: 'www.example.com/news' -> w w w dot example dot com slash news."""
    text = re.sub(r"^https?://", "", text)
    out: list[Piece] = []
    for part in re.split(r"([./@:_-])", text):
        if not part:
            continue
        sep = {".": "dot", "/": "slash", "@": "at", ":": "colon", "_": "underscore",
               "-": "dash"}.get(part)
        if sep:
            out.append(Piece("word", sep, normalised=True, origin=text))
        elif part.isdigit():
            out += _words([ONES[int(d)] for d in part], text)
        elif part.lower() == "www" or not (known(part) or pronounceable(part)):
            out += spell(part, text)
        else:
            out.append(Piece("word", part.lower(), normalised=True, origin=text))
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
        if kind == "tag":
            pieces.append(Piece("tag", tok[1:-1]))
        elif kind in ("url", "email"):
            pieces += _address(tok, known)
        elif kind == "money":
            pieces += _words(money(tok.replace(" ", "")), tok)
        elif kind == "time":
            pieces += _words(clock(tok), tok)
        elif kind == "percent":
            pieces += _words(number(tok.rstrip("% ")) + ["percent"], tok)
        elif kind == "ordinal":
            pieces += _words(ordinal(int(tok[:-2])), tok)
        elif kind == "range":  # 1990-1995
            a, b = tok.split("-")
            pieces += _words(number(a) + ["to"] + number(b), tok)
        elif kind == "number":
            pieces += _words(number(tok), tok)
        elif kind == "abbr":
            pieces += _abbreviation(tok, matches, i, known)
        elif kind == "word":
            pieces += _word(tok, known, shouting)
        elif kind == "punct":
            pieces.append(Piece("pause", tok, long=tok[0] in LONG_PAUSE))
        elif kind == "symbol":
            pieces += _words([SYMBOLS[tok]], tok)
    return result


def _abbreviation(tok: str, matches, i: int, known) -> list[Piece]:
    body = tok.rstrip(".")
    key = body.lower().replace(".", "")
    at_end = i + 1 == len(matches) or (matches[i + 1].group()[:1].isupper() and key == "etc")
    if "." in body:  # e.g. i.e. U.S.A.
        if key in ABBREVIATIONS:
            return _words(ABBREVIATIONS[key].split(), tok)
        return spell(key, tok) + ([Piece("pause", ".", long=True)] if at_end else [])
    if key in ABBREVIATIONS and (key not in NEEDS_STOP or _fits(key, matches, i)):
        out = _words(ABBREVIATIONS[key].split(), tok)
        return out + ([Piece("pause", ".", long=True)] if at_end else [])
    # Not an abbreviation: a word ending a sentence.
    return _word(body, known, False) + [Piece("pause", ".", long=True)]


def _fits(key: str, matches, i: int) -> bool:
    """Short abbreviations that are also words ('no.', 'co.') need a fitting neighbour."""
    nxt = matches[i + 1].group() if i + 1 < len(matches) else ""
    if key == "no":
        return nxt[:1].isdigit()
    return bool(nxt[:1].isupper() or nxt[:1].isdigit()) if key != "st" else bool(nxt[:1].isupper())


def _word(tok: str, known, shouting: bool) -> list[Piece]:
    word = tok.strip("'")
    if not word:
        return []
    if word.isupper() and len(word) >= 2 and not shouting:
        # An acronym: read as a word when it can be (NASA), else letter by letter (FBI).
        # Short ones are read only when the lexicon knows them (CMUdict spells CIA itself).
        readable = pronounceable(word) and (len(word) > 3 or known(word))
        if not readable and not (len(word) > 3 and known(word)):
            return spell(word, tok)
    return [Piece("word", word)]
