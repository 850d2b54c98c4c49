"""Speech: Table 1 phonemes in, audio samples and each phoneme's onset out (espeak-ng).

The phoneme string itself is spoken (espeak's `[[ ]]` input), so the audio and the visemes
come from one phoneme sequence; onsets are read from espeak's phoneme events and aligned
back to that sequence.
"""

from __future__ import annotations

import bisect
from dataclasses import dataclass, replace

import numpy as np

from ..core.errors import SnhcError
from ..core.limits import MAX_RATE_WPM, MIN_RATE_WPM
from ..core.performance import Timed, covering, on_grid, on_ms_grid
from ..core.phonetics import SILENCE
from ..core.tokens import Pause, Prosody, Token, Word
from ..recorded.sequences import match
from . import espeak

SAMPLE_RATE = 22050
DEFAULT_RATE_WPM = 175
DEFAULT_PITCH = 50
VOICE = "en-us"
LEAD_IN = 0.1  # seconds of silence before the first phoneme
RATE_RANGE = (MIN_RATE_WPM, MAX_RATE_WPM)  # words per minute espeak-ng speaks at

#: Table 1 symbol -> espeak-ng en-us mnemonic (ph_english_us; reference/lipsync_peers.md §7.3).
ESPEAK_MNEMONIC = {
    "p": "p", "b": "b", "t": "t", "d": "d", "k": "k", "g": "g", "CH": "tS", "JH": "dZ",
    "f": "f", "v": "v", "TH": "T", "DH": "D", "s": "s", "z": "z", "SH": "S", "ZH": "Z",
    "HH": "h", "m": "m", "n": "n", "nx": "N", "r": "r", "l": "l", "w": "w", "y": "j",
    "IH": "I", "EH": "E", "AE": "a", "OW": "oU", "AH": "V", "UH": "U", "AX": "@",
    "IY": "i:", "EY": "eI", "AY": "aI", "OY": "OI", "UW": "u:", "AW": "aU", "ER": "3:",
    "AA": "A:", "AO": "O:",
}
_UNSTRESSED = {"ER": "3", "IY": "i"}  # rhotic schwa; happY-tensing
_STRESS_MARK = {1: "'", 2: ","}


@dataclass(frozen=True)
class Speech:
    samples: np.ndarray  # int16 mono
    sample_rate: int
    phonemes: tuple[Timed, ...]  # covers [0, duration] without gaps

    @property
    def duration(self) -> float:
        return len(self.samples) / self.sample_rate


def mnemonic(symbol: str, stress: int | None) -> str:
    base = _UNSTRESSED.get(symbol, ESPEAK_MNEMONIC[symbol]) if stress == 0 else \
        ESPEAK_MNEMONIC[symbol]
    return _STRESS_MARK.get(stress, "") + base


def phoneme_text(tokens: tuple[Token, ...], rate_wpm: int = DEFAULT_RATE_WPM,
                 pitch: int = DEFAULT_PITCH) -> str:
    """espeak input for the tokens: words in `[[ ]]`, pauses as punctuation between them,
    a change of prosody as espeak's embedded commands before the next word.

    Phonemes are separated by `|` so that neighbours never fuse into another mnemonic
    (AE + IH would otherwise read as the diphthong `aI`)."""
    parts: list[str] = []
    run: list[str] = []
    prefix = ""
    for tok in tokens:
        if isinstance(tok, Word):
            run.append("|".join(mnemonic(s.symbol, s.stress) for s in tok.sounds))
        elif isinstance(tok, Pause):
            parts.append(prefix + "[[" + " ".join(run) + "]]" + punctuation(tok))
            run, prefix = [], ""
        elif isinstance(tok, Prosody):
            if run:
                parts.append(prefix + "[[" + " ".join(run) + "]]")
                run = []
            prefix = commands(tok, rate_wpm, pitch)
    if run:
        parts.append(prefix + "[[" + " ".join(run) + "]]")
    return " ".join(parts)


def punctuation(pause: Pause) -> str:
    """What espeak-ng is given for a pause: a question's or an exclamation's own mark (its
    intonation), else a full stop or a comma."""
    return pause.mark[0] if pause.intoned else "." if pause.long else ","


def commands(p: Prosody, rate_wpm: int, pitch: int) -> str:
    """espeak-ng's embedded commands for a prosody (what its own SSML reader makes of
    `prosody`): speed in words per minute, pitch 0-100, amplitude (100 normal) and pitch
    range (50 normal), each the voice's value times the percentage, within espeak's range."""
    def within(value: float, low: int, high: int) -> int:
        return min(max(round(value), low), high)
    return (f"\x01{within(rate_wpm * p.rate / 100, *RATE_RANGE)}S "
            f"\x01{within(pitch * p.pitch / 100, 0, 100)}P "
            f"\x01{within(p.volume, 0, 300)}A \x01{within(50 * p.range / 100, 0, 100)}R ")


def timed_pauses(speech: Speech, tokens: tuple[Token, ...]) -> Speech:
    """The speech with each timed pause (an SSML break) exactly its length: the silence
    espeak-ng made from the end of the word before it to the start of the word after is
    replaced by that many seconds of silence; one before the first word starts that word
    that late, one after the last ends the speech that long after it (a long text's parts
    begin and end with one)."""
    breaks, words, lead = [], 0, None
    for tok in tokens:
        if isinstance(tok, Word):
            words += 1
        elif isinstance(tok, Pause) and tok.seconds is not None:
            if words:
                breaks.append((words - 1, tok.seconds))
            else:
                lead = tok.seconds
    if not breaks and lead is None:
        return speech
    timeline, samples, rate = list(speech.phonemes), speech.samples, speech.sample_rate
    spoken = [k for k, seg in enumerate(timeline) if seg.word_index >= 0]
    if not spoken:
        return speech
    for before, seconds in reversed(breaks):
        last = max(k for k in spoken if timeline[k].word_index == before)
        after = next((k for k in range(last + 1, len(timeline))
                      if timeline[k].word_index >= 0), None)
        end = timeline[last].end
        resume = on_ms_grid(end + seconds)
        start = timeline[after].start if after is not None else len(samples) / rate
        samples = np.concatenate([samples[:round(end * rate)],
                                  np.zeros(round(resume * rate) - round(end * rate), np.int16),
                                  samples[round(start * rate):]])
        shift = resume - start
        timeline = timeline[:last + 1] + ([Timed(SILENCE, end, resume)] if resume > end else []) \
            + ([replace(seg, start=seg.start + shift, end=seg.end + shift)
                for seg in timeline[after:]] if after is not None else [])
    if lead is not None:
        first = next(k for k, seg in enumerate(timeline) if seg.word_index >= 0)
        start, begin = timeline[first].start, on_ms_grid(lead)
        samples = np.concatenate([np.zeros(round(begin * rate), np.int16),
                                  samples[round(start * rate):]])
        timeline = [Timed(SILENCE, 0.0, begin)] + [
            replace(seg, start=seg.start + begin - start, end=seg.end + begin - start)
            for seg in timeline[first:]]
    return Speech(samples, rate, on_grid(tuple(timeline), len(samples) / rate))


def with_variant(voice: str, variant: str) -> str:
    """espeak-ng's name of a language's voice with a variant (`en-us+f3`)."""
    return f"{voice}+{variant}" if variant else voice


def check_voice(rate_wpm: int, pitch: int) -> None:
    if not RATE_RANGE[0] <= rate_wpm <= RATE_RANGE[1]:
        raise SnhcError(f"the speaking rate {rate_wpm} is out of range; give "
                        f"{MIN_RATE_WPM}-{MAX_RATE_WPM} words per minute")
    if not 0 <= pitch <= 100:
        raise SnhcError(f"the voice pitch {pitch} is out of range; give 0-100")


def synthesize(tokens: tuple[Token, ...], rate_wpm: int = DEFAULT_RATE_WPM,
               pitch: int = DEFAULT_PITCH, variant: str = "") -> Speech:
    """The tokens spoken by espeak-ng's US English voice (`variant`: one of its variants,
    voices.py)."""
    check_voice(rate_wpm, pitch)
    samples, rate, events = espeak.synthesize(phoneme_text(tokens, rate_wpm, pitch),
                                               with_variant(VOICE, variant), rate_wpm, pitch)
    if rate != SAMPLE_RATE:
        raise RuntimeError(f"espeak-ng produced {rate} Hz audio, expected {SAMPLE_RATE}")
    # espeak starts speaking at sample 0; a short silence first lets the face start at rest
    # and move into the first phoneme before its sound, as a speaker's mouth leads the voice.
    lead = round(LEAD_IN * rate)
    samples = np.concatenate([np.zeros(lead, np.int16), samples])
    events = [(kind, name, sample + lead) for kind, name, sample, _ in events]
    words = [t for t in tokens if isinstance(t, Word)]
    expected = [(s.symbol, s.stress, w.text, i) for i, w in enumerate(words) for s in w.sounds]
    return Speech(samples, rate, _timeline(expected, events, len(samples) / rate))


def _strip(name: str) -> str:
    return name.lstrip("',%=")


def _timeline(expected: list[tuple[str, int | None, str, int]],
              events: list[tuple[int, str, int]], duration: float) -> tuple[Timed, ...]:
    """Align espeak's phoneme events with the expected phonemes; fill silence between."""
    phon = [(_strip(name), sample / SAMPLE_RATE) for kind, name, sample in events
            if kind == espeak.EVENT_PHONEME]
    spoken = [(n, t) for n, t in phon if n and not n.startswith("_") and n != ";"]
    # A pause starts at the first `_` event of a run (`_:` then `_`).
    pauses = [t for k, (n, t) in enumerate(phon)
              if n.startswith("_") and (k == 0 or not phon[k - 1][0].startswith("_"))]
    want = [_strip(mnemonic(sym, st)) for sym, st, _, _ in expected]
    matched = match(want, [n for n, _ in spoken])
    onsets: list[float | None] = [None if j is None else spoken[j][1] for j in matched]
    if not any(o is not None for o in onsets):
        raise RuntimeError("espeak-ng reported no phoneme events for the utterance")
    _fill_missing(onsets)
    # Each phoneme ends at the next onset, or at the pause that follows it.
    out: list[Timed] = []
    cursor = 0.0
    for k, (sym, stress, word, index) in enumerate(expected):
        start = max(onsets[k], cursor)
        nxt = onsets[k + 1] if k + 1 < len(expected) else duration
        at = bisect.bisect_left(pauses, start)  # the first pause from the onset on
        cursor = pauses[at] if at < len(pauses) and pauses[at] < nxt else nxt
        out.append(Timed(sym, start, cursor, word, stress, index))
    return on_grid(share_zero_length(covering(out, duration)), duration)


def _fill_missing(onsets: list[float | None]) -> None:
    """Phonemes espeak merged away get onsets spread between their known neighbours."""
    known = [i for i, o in enumerate(onsets) if o is not None]
    for before, after in zip([None] + known, known + [None]):
        first = 0 if before is None else before + 1
        last = len(onsets) if after is None else after
        for i in range(first, last):
            if before is None:
                onsets[i] = onsets[after]
            elif after is None:
                onsets[i] = onsets[before]
            else:
                f = (i - before) / (after - before)
                onsets[i] = onsets[before] + f * (onsets[after] - onsets[before])




def share_zero_length(timeline: tuple[Timed, ...]) -> tuple[Timed, ...]:
    """espeak gives some phonemes no time of their own (the r of an en-us rhotic vowel, say);
    such a phoneme takes the last third of the phoneme before it, so that it is shown."""
    out = list(timeline)
    for i in range(1, len(out)):
        cur, prev = out[i], out[i - 1]
        if cur.symbol != SILENCE and cur.end - cur.start < 1e-4 and prev.symbol != SILENCE:
            cut = prev.end - (prev.end - prev.start) / 3
            out[i - 1] = replace(prev, end=cut)
            out[i] = replace(cur, start=cut, end=max(cur.end, prev.end))
    return tuple(out)

