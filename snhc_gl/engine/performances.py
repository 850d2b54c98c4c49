"""One `prepare`: a performance from any source.

* text: the front end (ttp) turns it into words and Table 1 phonemes, espeak-ng speaks them
  (speech/synth.py), and the gestures are planned on that timeline: the starting expression and
  the inline tags' changes, seeded blinks, brow raises on stressed content words;
* a received utterance (a stream's header and performance): its speech is resynthesised
  from its phonemes with the header's voice settings, so the receiver has the sender's
  audio; the face follows the sender's timing even where another espeak-ng differs.

`say`, `encode`, `send`, `decode`, `receive` and the preview all prepare through here.
"""

from __future__ import annotations

import logging
from collections.abc import Iterator
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from .. import ttp
from ..animation import blinks_brows
from ..core import expression as expr
from ..core.errors import SnhcError
from ..recorded.dtw import resample
from ..core.gestures import loudness_of, plan as plan_motion
from ..core.limits import MAX_RECORDING_SECONDS, MAX_SEED, MAX_UTTERANCE_SECONDS
from ..core.performance import Gestures, Performance, Timed, token_times
from ..speech import languages, synth, voices
from ..speech.front_ends import front_end
from ..stream.header import Header
from .request import GestureOptions, Voice

log = logging.getLogger("snhc_gl")



@dataclass(frozen=True)
class Recording:
    """Recorded speech: the audio file, and what it says if known (text with tags)."""

    audio: Path
    transcript: str | None = None
    #: The longest it may be, and what bounds it (a stream's utterance is shorter).
    bound: tuple[float, str] = (MAX_RECORDING_SECONDS, "a recording")

    def as_utterance(self) -> Recording:
        """This recording as one utterance of a stream, which holds at most
        MAX_UTTERANCE_SECONDS (refused at once, from the file's header)."""
        return replace(self, bound=(MAX_UTTERANCE_SECONDS, "a recording sent as a stream"))


def prepare(source: str | Recording | tuple[Header, Performance], seed: int = 0,
            voice: Voice = Voice(), gestures: GestureOptions = GestureOptions()) -> Performance:
    """The performance of `source`: a text to speak; a recording, its phonemes aligned to
    the transcript or recognised; or a received (header, performance) whose audio is made
    again (its own seed, voice and gestures are kept)."""
    if isinstance(source, str):
        return _from_text(source, seed, voice, gestures)
    if isinstance(source, Recording):
        return _from_recording(source, seed, voice, gestures)
    return _from_stream(*source)


def _from_recording(rec: Recording, seed: int, voice: Voice,
                    options: GestureOptions) -> Performance:
    """Nothing is synthesised: the recording is the audio, and the face follows the
    phonemes timed to it by the language's front end: aligned ("alignment"), or recognised
    from the audio alone ("recognition")."""
    from ..recorded import recognise
    _check_seed(seed)
    lang, said = languages.find(voice.language), None
    if rec.transcript is not None:  # (an SSML transcript may name its language)
        said, voice = spoken_in(front_end(lang).transcribe(rec.transcript, lang), voice)
        lang = languages.find(voice.language)
    reader = front_end(lang)
    if rec.transcript is None and not reader.recognises:
        raise SnhcError(f"a recording in {lang.name} needs its transcript (phones are "
                        "recognised from the audio alone in US English only)")
    samples, rate, audio16k = recognise.read_audio(rec.audio, *rec.bound)
    duration = len(samples) / rate
    tokens, timeline, timing = reader.time_recording(said, audio16k, duration, lang,
                                                     voice.rate_wpm, voice.pitch, str(rec.audio))
    return Performance(seed, tokens, timeline,
                       plan_gestures(tokens, timeline, duration, seed, options, samples, rate,
                                     loud_nods=True),
                       len(samples), rate, timing, samples, lang.code)


#: A text is spoken in parts of about this many words (a minute of speech), each cut at the
#: first sentence end after it: memory and time per part stay bounded however long the text.
PART_WORDS = 150
#: s: the silences a part ends and the next begins with where the text was cut at a pause
#: (the mouth at rest at the end, and beginning its first word from rest inside the part)
CUT_PAUSE = (0.3, 0.3)


def parts(text: str, seed: int = 0, voice: Voice = Voice(),
          gestures: GestureOptions = GestureOptions()) -> Iterator[Performance]:
    """The performances of a text's parts, each prepared when it is reached (seeds seed,
    +1, ...; each part starts with the expression the one before ended with). A text of
    one part gives exactly `prepare(text, ...)`."""
    _check_seed(seed)
    start = gestures.expression
    for k, tokens in enumerate(split_parts(transcribe(text, voice.language))):
        tokens, voice = spoken_in(tokens, voice)  # the next part goes on in its language
        perf = _from_tokens(tokens, (seed + k) % (MAX_SEED + 1), voice,
                            replace(gestures, expression=start))
        g = perf.gestures
        start = expr.at(perf.duration, g.start, sorted(g.changes, key=lambda c: c.time))
        yield perf


def split_parts(tokens: tuple[ttp.Token, ...]) -> list[tuple[ttp.Token, ...]]:
    """Tokens cut into parts: where the language changes (the Language token starts the
    next part), after PART_WORDS words at the next long pause (a sentence end), after twice
    that at any pause, after three times that anywhere. The pause at a cut ends the part and
    begins the next, timed (CUT_PAUSE): the mouth comes to rest inside the one and begins
    its first word from rest inside the other, as in one; a tag goes with the next word."""
    out: list[tuple[ttp.Token, ...]] = []
    part: list[ttp.Token] = []
    words = 0
    for tok in tokens:
        if isinstance(tok, ttp.Language) and words:
            out.append(tuple(part))
            part, words = [], 0
        if isinstance(tok, ttp.Pause) and (not words or (words >= PART_WORDS and tok.long)
                                           or words >= 2 * PART_WORDS):
            if words:  # this pause, timed, ends this part and begins the next
                out.append(tuple(part) + (replace(tok, seconds=CUT_PAUSE[0]),))
                part, words = [replace(tok, seconds=CUT_PAUSE[1])], 0
            continue
        if isinstance(tok, ttp.Word):
            if words >= 3 * PART_WORDS:
                out.append(tuple(part))
                part, words = [], 0
            words += 1
        part.append(tok)
    if any(isinstance(t, ttp.Word) for t in part) or not out:
        out.append(tuple(part))
    elif part:  # tags after the last word stay with it
        out[-1] += tuple(part)
    return out


def _check_seed(seed: int) -> None:
    if not 0 <= seed <= MAX_SEED:
        raise SnhcError(f"the random seed {seed} is out of range; give 0-{MAX_SEED}")


def transcribe(text: str, language: str = languages.DEFAULT) -> tuple[ttp.Token, ...]:
    """The words, pauses and marks of a text in `language`, by its front end; SnhcError if
    it has no words to speak there."""
    lang = languages.find(language)
    return front_end(lang).transcribe(text, lang)


def _from_text(text: str, seed: int, voice: Voice, options: GestureOptions) -> Performance:
    _check_seed(seed)
    tokens, voice = spoken_in(transcribe(text, voice.language), voice)
    return _from_tokens(tokens, seed, voice, options)


def spoken_in(tokens: tuple[ttp.Token, ...],
              voice: Voice) -> tuple[tuple[ttp.Token, ...], Voice]:
    """The tokens of one performance without their Language tokens, and the voice in the
    language they are in; SnhcError if it changes after the first word (only `parts`
    speaks such a text, a part to each language)."""
    first = next((i for i, t in enumerate(tokens) if isinstance(t, ttp.Word)), len(tokens))
    if any(isinstance(t, ttp.Language) for t in tokens[first:]):
        raise SnhcError("the text changes language midway (an SSML xml:lang): say, encode, "
                        "send and batch speak it in parts, one per language, but a preview "
                        "line or a recording's transcript is in one language")
    for tok in tokens[:first]:
        if isinstance(tok, ttp.Language):
            voice = replace(voice, language=tok.code)
    return tuple(t for t in tokens if not isinstance(t, ttp.Language)), voice


def _from_tokens(tokens: tuple[ttp.Token, ...], seed: int, voice: Voice,
                 options: GestureOptions) -> Performance:
    lang = languages.find(voice.language)
    name = voices.resolve(voice.name, lang)
    tokens, spoken = speak(tokens, lang, voice.rate_wpm, voice.pitch, name)
    return Performance(seed, tokens, spoken.phonemes,
                       plan_gestures(tokens, spoken.phonemes, spoken.duration, seed, options,
                                     spoken.samples, spoken.sample_rate),
                       len(spoken.samples), spoken.sample_rate, "synthesis", spoken.samples,
                       lang.code, voices.canonical(name))


def speak(tokens: tuple[ttp.Token, ...], lang: languages.Language, rate_wpm: int,
          pitch: int, voice: str = "") -> tuple[tuple[ttp.Token, ...], synth.Speech]:
    """The tokens (with their sounds) and their speech, in the language and the voice."""
    return front_end(lang).speak(tokens, lang, rate_wpm, pitch, voice)


def _from_stream(header: Header, u: Performance) -> Performance:
    if header.recorded:
        return u  # its own audio came with it (stream.session)
    try:
        lang = languages.find(header.language)
    except SnhcError:
        lang = None
    if lang is None:
        raise SnhcError(f"the stream's language {header.language!r} is not one of this "
                        "snhc-gl's (snhc-gl languages lists them)")
    name = _voice_here(header.voice, lang, header.sample_rate)
    _, spoken = speak(u.tokens, lang, header.rate_wpm, header.pitch, name)
    samples = spoken.samples
    if spoken.sample_rate != header.sample_rate:  # another voice, at its own rate
        samples = resample(samples, spoken.sample_rate, header.sample_rate).astype(np.int16)
    if spoken.phonemes != u.timeline or len(samples) != u.samples:
        log.warning("the resynthesised speech differs from the sender's (another voice or "
                    "espeak-ng?); the face follows the sender's timing")
        samples = fit_length(samples, u.samples)
    gestures = u.gestures if u.gestures.loudness is not None else replace(
        u.gestures, loudness=loudness_of(u.timeline, samples, header.sample_rate))
    return Performance(u.seed, u.tokens, u.timeline, gestures, u.samples,
                       header.sample_rate, u.timing, samples, lang.code, header.voice)


def _voice_here(name: str, lang: languages.Language, rate: int) -> str:
    """The stream's voice if this machine has it (at the stream's rate), else espeak-ng's
    default with a warning (the audio then differs; the face does not)."""
    try:
        voices.check(name, lang)
        if voices.sample_rate(name) == rate:
            return name
        problem = f"this {name or 'espeak'} speaks at {voices.sample_rate(name)} Hz"
    except SnhcError as exc:
        problem = str(exc)
    log.warning("the stream's voice %s is not here (%s); espeak-ng speaks instead",
                name, problem)
    return ""



def fit_length(samples: np.ndarray, n: int) -> np.ndarray:
    """`samples` cut or padded with silence to n."""
    return np.concatenate([samples[:n], np.zeros(max(0, n - len(samples)), samples.dtype)])


def plan_gestures(tokens: tuple[ttp.Token, ...], timeline: tuple[Timed, ...],
                  duration: float, seed: int, options: GestureOptions,
                  samples: np.ndarray | None = None, rate: int = synth.SAMPLE_RATE,
                  loud_nods: bool = False) -> Gestures:
    """The expression script (start + inline tags), blinks, brow raises, the head's gestures
    and sway, the eyes' saccades, the tween and each vowel's loudness of an utterance
    (`samples`: its audio; with `loud_nods`, a recording's, it also tells the loud syllables
    to nod on, its timeline having no stress marks)."""
    changes, styles = [], []
    for tok, when in token_times(tokens, timeline):  # a mark takes effect with the next word
        if isinstance(tok, ttp.Mark) and tok.expression is not None:
            changes.append(expr.Change(when, tok.expression))
        elif isinstance(tok, ttp.Mark) and (tok.head or tok.gaze):
            styles.append((when, tok.head, tok.gaze))
    content = {i for i, w in enumerate(ttp.words_of(tokens))
               if w.source != "weak form" and len(w.sounds) >= 3}
    nods, saccades, sway = plan_motion(seed, timeline, duration, options.head, options.gaze,
                                       samples if loud_nods else None, rate, tuple(styles))
    return Gestures(
        start=options.expression, changes=tuple(changes),
        blinks=tuple(blinks_brows.blinks(seed, duration)) if options.blinks else (),
        brows=tuple(blinks_brows.brow_raises(seed, timeline, content, marked_words(tokens)))
        if options.brows else (),
        nods=nods, saccades=saccades, sway=sway, gaze=options.gaze, tween=options.tween,
        loudness=loudness_of(timeline, samples, rate) if samples is not None else ())


def marked_words(tokens: tuple[ttp.Token, ...]) -> frozenset[int]:
    """The words (by index) the brows mark: those spoken with emphasis, and each question's
    last."""
    out, words, stressed = set(), 0, False
    for tok in tokens:
        if isinstance(tok, ttp.Prosody):
            stressed = tok.emphasis
        elif isinstance(tok, ttp.Word):
            if stressed:
                out.add(words)
            words += 1
        elif isinstance(tok, ttp.Pause) and tok.mark[:1] == "?" and words:
            out.add(words - 1)
    return frozenset(out)
