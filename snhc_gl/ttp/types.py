"""Value types the text front end hands to the speech and animation stages."""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Sound:
    """One Table 1 phoneme of a word; vowels carry CMUdict's lexical stress (0, 1, 2)."""

    symbol: str
    stress: int | None = None


@dataclass(frozen=True)
class Word:
    text: str
    sounds: tuple[Sound, ...]
    source: str  # "lexicon", "weak form" or "fallback"

    @property
    def symbols(self) -> tuple[str, ...]:
        return tuple(s.symbol for s in self.sounds)


@dataclass(frozen=True)
class Pause:
    """Silence between words from punctuation; `long` after a full stop, short after a comma."""

    mark: str
    long: bool


Token = Word | Pause
