"""The tokens of a text (words with their sounds, pauses, expression marks): what every front
end hands to the speech and animation stages and the stream carries."""

from __future__ import annotations

from dataclasses import dataclass

from .expression import Expression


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
    """Silence between words from punctuation; `long` after a full stop, short after a comma."""

    mark: str
    long: bool


@dataclass(frozen=True)
class Mark:
    """An inline tag: not spoken; from the next word on, an expression (`[joy 12]`) or the
    head's or the eyes' style (`[head lively]`, `[gaze viewer]`)."""

    expression: Expression | None = None
    head: str | None = None
    gaze: str | None = None


Token = Word | Pause | Mark
