"""The tokens of a text (words with their sounds, pauses, marks, prosody): what every front
end hands to the speech and animation stages and the stream carries."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

from .expression import Expression

INTONATION = "?!"  # pause marks the voice is given as they are


@dataclass(frozen=True)
class Sound:
    """One Table 1 phoneme of a word; vowels carry CMUdict's lexical stress (0, 1, 2)."""

    symbol: str
    stress: int | None = None


@dataclass(frozen=True)
class Word:
    text: str
    sounds: tuple[Sound, ...]
    source: str  # "lexicon", "weak form", "rules" or "normaliser"
    origin: str = ""  # the written token it was read from, where the normaliser changed it

    @property
    def symbols(self) -> tuple[str, ...]:
        return tuple(s.symbol for s in self.sounds)


@dataclass(frozen=True)
class Pause:
    """Silence between words: from punctuation (`long` after a full stop, short after a
    comma; espeak-ng's own length), or an SSML break of exactly `seconds`."""

    mark: str
    long: bool
    seconds: float | None = None

    @property
    def intoned(self) -> bool:
        """A question's or an exclamation's end, which the voice speaks with its intonation
        (a question rises)."""
        return self.mark[:1] in INTONATION

    def merged(self, other: Pause) -> Pause:
        """One pause for two in a row: the longer kind, and the longer break."""
        times = [p.seconds for p in (self, other) if p.seconds is not None]
        first = self if self.long >= other.long else other
        return Pause(first.mark, self.long or other.long, max(times) if times else None)


@dataclass(frozen=True)
class Mark:
    """An inline tag: not spoken; from the next word on, an expression (`[joy 12]`) or the
    head's or the eyes' style (`[head lively]`, `[gaze viewer]`)."""

    expression: Expression | None = None
    head: str | None = None
    gaze: str | None = None
    name: str = ""  # the tag's inside, or an SSML mark's name (speech marks, the trace)


@dataclass(frozen=True)
class Prosody:
    """From the next word on, how the voice speaks, in percent of the voice asked for
    (--rate, --pitch; espeak-ng's volume and pitch range): an SSML `prosody` or
    `emphasis` opening or closing. `emphasis`: the words are stressed (SSML emphasis
    moderate or more), which the face shows too."""

    rate: int = 100
    pitch: int = 100
    volume: int = 100
    range: int = 100
    emphasis: bool = False


@dataclass(frozen=True)
class Language:
    """From here on the text is in another language (espeak-ng's code): an SSML xml:lang.
    A text with one is spoken in parts, one per language (engine/performances.py)."""

    code: str


Token = Word | Pause | Mark | Prosody | Language


def with_sounds(tokens: tuple[Token, ...], sounds: list) -> tuple[Token, ...]:
    """The tokens with each word's sounds replaced by the next of `sounds` (one sequence
    of Sound a word, in order): what a voice spoke for them."""
    words = iter(sounds)
    return tuple(dataclasses.replace(t, sounds=tuple(next(words))) if isinstance(t, Word)
                 else t for t in tokens)


def tidy(tokens: list[Token]) -> tuple[Token, ...]:
    """No pause before the first word or after the last (but a question's or an
    exclamation's end), none twice in a row (merged), and no change of prosody or language
    that nothing is spoken in (the last prosody before a word holds)."""
    out: list[Token] = []
    for tok in tokens:
        if isinstance(tok, Pause):
            if out and isinstance(out[-1], Pause):
                out[-1] = out[-1].merged(tok)
                continue
            if not any(isinstance(t, Word) for t in out):
                continue
        elif isinstance(tok, Prosody):
            k = len(out)  # a change replaces the changes since the last word
            while k and not isinstance(out[k - 1], Word):
                k -= 1
            out[k:] = [t for t in out[k:] if not isinstance(t, Prosody)]
        out.append(tok)
    end = [t for t in out[-1:] if isinstance(t, Pause) and t.intoned]
    while out and isinstance(out[-1], (Pause, Prosody, Language)):
        out.pop()
    return tuple(out + end)
