"""SSML in: the subset espeak-ng implements (src/libespeak-ng/ssml.c), read into tokens.

A text that begins with `<speak` is SSML. The reader walks its elements and gives, in order,
text to transcribe (each front end reads it as it reads plain text, so numbers, tags and
scripts are handled as there) and the tokens the markup makes:

* `prosody` rate/pitch/volume/range and `emphasis` open and close a Prosody (percent of the
  voice asked for). Named values and their percentages are espeak-ng's: rate x-slow..x-fast
  60/80/100/125/160, volume silent..x-loud 0/30/65/100/150/230, pitch x-low..x-high
  70/85/100/110/120, range 20/50/100/140/180; `N%` and `+N%`/`-N%` scale the value in force,
  `+Nst`/`-Nst` semitones, a bare rate number is a factor. espeak-ng reads emphasis from its
  own dictionaries, which phoneme input bypasses, so emphasis is made of the same prosody:
  EMPHASIS below (its volumes are espeak-ng's but moderate's, 115 where espeak-ng's is 100,
  so that it is heard and the jaw follows; the slower rate and higher pitch are ours, as
  stressed words are longer and higher).
* `break` time="700ms" or "1.5s", or strength none..x-strong (espeak-ng's 0/70/140/210/400/800
  ms; strong and x-strong end a sentence): a Pause of exactly that length.
* `s` and `p`: a sentence's end before and after. `mark name`: marks.named.
* `sub alias`: the alias is read instead. `say-as interpret-as` characters/tts:char: spelled;
  digits/tts:digits: digit by digit; date, time, telephone, currency, ordinal, cardinal,
  fraction, unit, address (semiotic.SAY_AS; `format` mdy, dmy, ymd for dates): read as that
  class by a front end that has it (US English's), as plain text by espeak-ng's; any other
  is read as plain text would be.
* xml:lang (on `speak`, `voice`, `s`, `p`, any element): the language of what is inside it
  (a Switch); the front ends read each piece in its language, and a text that changes
  language is spoken in parts, one per language (engine/performances.py).
* `phoneme` and `audio`: their text is read (a warning says so); `metadata`, `desc`,
  `lexicon`, `meta` are skipped. Any other element is refused.
"""

from __future__ import annotations

import logging
import re
import xml.etree.ElementTree as ET
from dataclasses import dataclass, field, replace

from ..core import limits
from ..core.errors import SnhcError
from ..core.limits import MAX_BREAK_SECONDS, MAX_SSML_DEPTH, MAX_TEXT_CHARS
from ..core.tokens import Pause, Prosody, Token
from .marks import named
from .semiotic import SAY_AS

log = logging.getLogger("snhc_gl")

LANG = "{http://www.w3.org/XML/1998/namespace}lang"
NAMED = {
    "rate": {"x-slow": 60, "slow": 80, "medium": 100, "fast": 125, "x-fast": 160},
    "volume": {"silent": 0, "x-soft": 30, "soft": 65, "medium": 100, "loud": 150,
               "x-loud": 230},
    "pitch": {"x-low": 70, "low": 85, "medium": 100, "high": 110, "x-high": 120},
    "range": {"x-low": 20, "low": 50, "medium": 100, "high": 140, "x-high": 180},
}
#: Percent each prosody field may reach (what espeak-ng's settings can take).
BOUNDS = {"rate": (20, 500), "volume": (0, 300), "pitch": (0, 300), "range": (0, 300)}
#: Emphasis level -> (rate, pitch, volume) factors in percent, and whether the face shows it.
EMPHASIS = {"none": (100, 100, 100, False), "reduced": (105, 95, 75, False),
            "moderate": (90, 115, 115, True), "strong": (85, 125, 120, True),
            "x-strong": (80, 135, 150, True)}
BREAKS = {"none": 0.0, "x-weak": 0.07, "weak": 0.14, "medium": 0.21, "strong": 0.4,
          "x-strong": 0.8}
SPELLED = ("characters", "tts:char")
DIGITS = ("digits", "tts:digits")
SKIPPED = ("metadata", "desc", "lexicon", "meta")
READ_AS_TEXT = ("phoneme", "audio")


@dataclass(frozen=True)
class Spelled:
    """Text to say character by character (say-as characters), digits one by one."""

    text: str


@dataclass(frozen=True)
class SayAs:
    """Text to read as one semiotic class (say-as interpret-as: date, telephone, ...)."""

    text: str
    interpret_as: str
    format: str = ""


@dataclass(frozen=True)
class Switch:
    """From here on the text is in the language `code` (an xml:lang); None: back in the
    text's own."""

    code: str | None


@dataclass
class Document:
    pieces: list[str | Spelled | Switch | Token] = field(default_factory=list)


def is_ssml(text: str) -> bool:
    return text.lstrip().startswith(("<speak", "<?xml"))


def wrapped(text: str) -> str:
    """The text as SSML (--ssml): itself if it is, else inside <speak>."""
    return text if is_ssml(text) else f"<speak>{text}</speak>"


def read(text: str) -> Document:
    """The pieces of an SSML text; SnhcError (what is wrong and where) if it is not SSML
    snhc-gl reads."""
    if len(text) > MAX_TEXT_CHARS:
        raise SnhcError(f"the text has more than {MAX_TEXT_CHARS:,} characters; split it")
    if re.search(r"<!(DOCTYPE|ENTITY)", text, re.IGNORECASE):
        raise SnhcError("the SSML has a DOCTYPE or entity declaration, which snhc-gl does not "
                        "read; remove it")
    try:
        root = ET.fromstring(text.strip())
    except ET.ParseError as exc:
        line, column = exc.position
        reason = str(exc).split(":")[0]
        raise SnhcError(f"the SSML is malformed at line {line}, column {column + 1}: "
                        f"{reason}; check the tags there") from None
    if _name(root) != "speak":
        raise SnhcError(f"the SSML's outer element is <{_name(root)}>, not <speak>")
    reader = _Reader()
    reader.element(root, 0)
    return reader.doc


def _name(el: ET.Element) -> str:
    return el.tag.rsplit("}", 1)[-1]


class _Reader:
    def __init__(self) -> None:
        self.doc = Document()
        self.prosody = Prosody()  # the prosody elements' values in force (no emphasis)
        self.emphasis = "none"
        self.language: str | None = None  # the xml:lang in force (None: the text's own)

    def element(self, el: ET.Element, depth: int) -> None:
        name = _name(el)
        if depth > MAX_SSML_DEPTH:
            raise SnhcError(f"the SSML nests elements deeper than {MAX_SSML_DEPTH}")
        if name in SKIPPED:
            self.text(el.tail)
            return
        saved = (self.prosody, self.emphasis, self.language)
        if LANG in el.attrib:
            self.language = el.attrib[LANG].strip()
            self.doc.pieces.append(Switch(self.language))
        if name in ("speak", "voice", "s", "p") + READ_AS_TEXT:
            if name in ("s", "p"):
                self.doc.pieces.append(Pause(".", True))
            if name in READ_AS_TEXT:
                log.warning("SSML <%s>: its text is read (snhc-gl does not use its %s)", name,
                            "ph" if name == "phoneme" else "audio")
            self.children(el, depth)
            if name in ("s", "p"):
                self.doc.pieces.append(Pause(".", True))
        elif name == "prosody":
            for key in ("rate", "pitch", "volume", "range"):
                if key in el.attrib:
                    self.prosody = replace(self.prosody, **{key: _value(key, el.attrib[key],
                                                                        getattr(self.prosody,
                                                                                key))})
            self.children(el, depth)
        elif name == "emphasis":
            self.emphasis = el.attrib.get("level", "moderate")
            if self.emphasis not in EMPHASIS:
                raise SnhcError(f'the SSML <emphasis level="{self.emphasis}">: a level is one '
                                f"of {', '.join(EMPHASIS)}")
            self.children(el, depth)
        elif name == "break":
            self.doc.pieces.append(_break(el))
        elif name == "mark":
            if not el.attrib.get("name", "").strip():
                raise SnhcError('the SSML <mark> has no name; give <mark name="joy:10"/>')
            self.doc.pieces.append(named(el.attrib["name"]))
        elif name == "sub":
            if "alias" not in el.attrib:
                raise SnhcError('the SSML <sub> has no alias; give <sub alias="what is said">')
            self.doc.pieces.append(" " + el.attrib["alias"] + " ")
        elif name == "say-as":
            how = el.attrib.get("interpret-as", "")
            inside = "".join(el.itertext())
            if how in SPELLED or how in DIGITS:
                self.doc.pieces.append(Spelled(inside))
            elif how in SAY_AS:
                self.doc.pieces.append(SayAs(inside, how, el.attrib.get("format", "")[:8]))
            else:
                self.text(inside)
        else:
            raise SnhcError(f"the SSML element <{name}> is not one snhc-gl reads; it reads "
                            "speak, voice, prosody, emphasis, break, mark, sub, say-as, s, p")
        if name in ("prosody", "emphasis"):
            self.prosody, self.emphasis = saved[:2]
            self.changed()
        if self.language != saved[2]:
            self.language = saved[2]
            self.doc.pieces.append(Switch(self.language))
        self.text(el.tail)

    def children(self, el: ET.Element, depth: int) -> None:
        if _name(el) in ("prosody", "emphasis"):
            self.changed()
        self.text(el.text)
        for child in el:
            self.element(child, depth + 1)

    def text(self, text: str | None) -> None:
        if text and text.strip():
            self.doc.pieces.append(text)

    def changed(self) -> None:
        rate, pitch, volume, stressed = EMPHASIS[self.emphasis]
        p = self.prosody
        self.doc.pieces.append(Prosody(_bounded("rate", p.rate * rate // 100),
                                       _bounded("pitch", p.pitch * pitch // 100),
                                       _bounded("volume", p.volume * volume // 100),
                                       p.range, stressed))


_NUMBER = re.compile(r"^\s*([+-]?)(\d+(?:\.\d+)?)\s*(%|st|hz)?\s*$", re.IGNORECASE)


def _value(key: str, text: str, current: int) -> int:
    """A prosody attribute's value in percent of the voice asked for."""
    word = text.strip().lower()
    if word == "default":
        return 100
    if word in NAMED[key]:
        return NAMED[key][word]
    m = _NUMBER.match(text)
    unit = (m.group(3) or "").lower() if m else ""
    if not m or unit == "hz" or (not unit and key != "rate"):
        raise SnhcError(f'the SSML <prosody {key}="{text}">: give one of '
                        f"{', '.join(NAMED[key])}, a percentage (80%, +10%)"
                        + (", semitones (+2st)" if key != "rate" else ", a factor (0.8)"))
    sign = m.group(1)
    number = limits.number(m.group(2), f'the SSML <prosody {key}="{text.strip()[:24]}">:',
                           0, {"st": 96, "%": 10_000}.get(unit, 100))
    if unit == "st":
        percent = 100 * 2 ** ((-number if sign == "-" else number) / 12)
    elif unit == "%":
        percent = 100 + (-number if sign == "-" else number) if sign else number
    else:  # a rate factor
        percent = 100 * (1 + (-number if sign == "-" else number) if sign else number)
    return _bounded(key, round(current * percent / 100), text)


def _bounded(key: str, percent: int, text: str | None = None) -> int:
    low, high = BOUNDS[key]
    if text is not None and not low <= percent <= high:
        raise SnhcError(f'the SSML <prosody {key}="{text}"> makes {percent}% of the voice; '
                        f"give {low}-{high}%")
    return min(max(percent, low), high)


def _break(el: ET.Element) -> Pause:
    if "time" in el.attrib:
        m = re.match(r"^\s*(\d+(?:\.\d+)?)\s*(ms|s)\s*$", el.attrib["time"])
        if not m:
            raise SnhcError(f'the SSML <break time="{el.attrib["time"]}">: a time is like '
                            "700ms or 1.5s")
        seconds = float(m.group(1)) / (1000 if m.group(2) == "ms" else 1)
        if seconds > MAX_BREAK_SECONDS:
            raise SnhcError(f'the SSML <break time="{el.attrib["time"][:24]}"> is longer than '
                            f"{MAX_BREAK_SECONDS} s; use several")
        return Pause(",", False, round(seconds, 3))
    strength = el.attrib.get("strength", "medium")
    if strength not in BREAKS:
        raise SnhcError(f'the SSML <break strength="{strength}">: a strength is one of '
                        f"{', '.join(BREAKS)}")
    return Pause("." if BREAKS[strength] >= 0.4 else ",", BREAKS[strength] >= 0.4,
                 BREAKS[strength])
