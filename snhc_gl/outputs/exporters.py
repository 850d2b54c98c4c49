"""Lip-sync cue exports for other tools, behind one small interface: `render(cues, ending)`.

* Rhubarb Lip Sync's formats, by the file's ending: `.tsv` (seconds, shape per change),
  `.json` ({"metadata", "mouthCues": [{start, end, value}]}), `.dat` (Moho switch data:
  `MohoSwitch1`, then `frame shape` with frame = 1 + floor(fps * t)); shapes A-H and X,
  timed as a drawn character shows them (animation/mouth_shapes.py: Rhubarb's habits).
* Amazon Polly's speech marks (`.jsonl`): one JSON object per line, word and viseme events,
  times in ms from the audio's start, words with byte offsets into the input text.
* The 15 Oculus/OpenXR visemes per frame (`.csv`): the weight of each in every frame, from
  the frame's FAP 1 (viseme_select1, viseme_select2, viseme_blend).
* Subtitles (`.vtt` WebVTT, `.srt` SubRip): the words as the text writes them, about seven
  a cue, timed by the same word events as the speech marks.
"""

from __future__ import annotations

import csv
import io
import json
import math
import re
from dataclasses import dataclass, field

from ..animation import mouth_shapes, sampling
from ..core.fap import BLEND_MAX
from ..core.phonetics import MPEG4_VISEMES, PAPER_TO_MPEG4, SILENCE, polly_of, split_diphthong


@dataclass(frozen=True)
class Cues:
    """What every export reads: the utterance's timeline and frames (from `say`)."""

    text: str
    words: list[tuple[str, str, float]]  # (word, written form, start)
    phonemes: list[tuple[str, float, float]]  # (Table 1 symbol or "_", start, end)
    frames: list[tuple[float, int, int, int]]  # (time, viseme_select1, select2, blend)
    fps: float
    duration: float
    sound_file: str = ""
    marks: list[tuple[str, float]] = field(default_factory=list)  # (name, time): marks, tags


def _shapes(cues: Cues) -> list[tuple[float, float, str]]:
    """(start, end, shape): the mouth shapes a drawn character shows (mouth_shapes.py)."""
    if not cues.phonemes:
        return []
    return mouth_shapes.ShapeTrack.of(cues.phonemes).spans(cues.duration)


def rhubarb_tsv(cues: Cues) -> str:
    rows = [(0.0, "X")] if not cues.phonemes or cues.phonemes[0][1] > 0 else []
    rows += [(s, shape) for s, _, shape in _shapes(cues)]
    rows.append((math.floor(cues.duration * 100) / 100, "X"))
    lines = {f"{t:.2f}": shape for t, shape in rows}  # of a cue under 10 ms, the later stands
    return "".join(f"{t}\t{shape}\n" for t, shape in lines.items())


def rhubarb_json(cues: Cues) -> str:
    data = {"metadata": {"soundFile": cues.sound_file, "duration": round(cues.duration, 2)},
            "mouthCues": [{"start": round(s, 2), "end": round(e, 2), "value": shape}
                          for s, e, shape in _shapes(cues)]}
    return json.dumps(data, indent=2) + "\n"


def moho_dat(cues: Cues) -> str:
    lines, last_frame = ["MohoSwitch1"], 0
    for s, _, shape in _shapes(cues):
        frame = 1 + sampling.frame_showing(s, cues.fps)
        if frame <= last_frame:
            continue  # Rhubarb drops a cue that lands on an already-written frame
        lines.append(f"{frame} {shape}")
        last_frame = frame
    end = 1 + sampling.frame_showing(cues.duration, cues.fps)
    if end > last_frame:
        lines.append(f"{end} X")
    return "\n".join(lines) + "\n"


def _words(cues: Cues) -> list[tuple[float, int, int, str]]:
    """(start, byte offset, end offset, written form) of each spoken word, found in the text
    in order (a word not found there is placed, empty, where the last one ended)."""
    text_bytes, cursor, out = cues.text.encode("utf-8"), 0, []
    for word, written, start in cues.words:
        needle = (written or word).encode("utf-8")
        at = text_bytes.lower().find(needle.lower(), cursor)
        if at < 0:
            at, end = cursor, cursor
        else:
            end = at + len(needle)
            cursor = end
        out.append((start, at, end, written or word))
    return out


def polly_speech_marks(cues: Cues) -> str:
    """Word events (with byte offsets of the written word in the text), `ssml` events (a
    mark's name where it is in the text) and viseme events."""
    text_bytes = cues.text.encode("utf-8")
    events = [(start, 0, {"time": round(start * 1000), "type": "word", "start": at,
                          "end": end, "value": value}) for start, at, end, value in _words(cues)]
    cursor = 0
    for name, time in cues.marks:  # Polly's "ssml" events: <mark>s (and inline tags)
        needle = name.encode("utf-8")
        at = text_bytes.find(needle, cursor)
        at, end = (cursor, cursor) if at < 0 else (at, at + len(needle))
        cursor = end
        events.append((time, -1, {"time": round(time * 1000), "type": "ssml", "start": at,
                                  "end": end, "value": name}))
    previous = None
    for sym, start, _ in cues.phonemes:
        parts = [(SILENCE, start, start)] if sym == SILENCE else split_diphthong(sym, start, _)
        for part, s, _e in parts:
            value = "sil" if part == SILENCE else polly_of(part)
            if value != previous:
                events.append((s, 1, {"time": round(s * 1000), "type": "viseme",
                                      "value": value}))
                previous = value
    events.sort(key=lambda e: (e[0], e[1]))
    return "".join(json.dumps(e[2], separators=(",", ":")) + "\n" for e in events)


def oculus_csv(cues: Cues) -> str:
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(["time"] + list(MPEG4_VISEMES))
    for t, v1, v2, blend in cues.frames:
        weights = [0.0] * len(MPEG4_VISEMES)
        a = blend / BLEND_MAX
        weights[PAPER_TO_MPEG4[v1]] += a
        weights[PAPER_TO_MPEG4[v2]] += 1 - a
        w.writerow([f"{t:.4f}"] + [f"{x:.4f}" for x in weights])
    return buf.getvalue()


MARKUP = re.compile(r"<[^>]*>|\[[^\]]*\]")  # SSML tags, inline tags: not shown in subtitles
WORDS_A_CUE = 7


def subtitles(cues: Cues) -> list[tuple[float, float, str]]:
    """(start, end, text) of each cue: about WORDS_A_CUE words, each as the text writes it
    with the punctuation after it (tags and SSML markup left out; the words one written
    word is spoken as, "7:30" as two, shown once), until the next cue or the last phoneme."""
    data, spoken = cues.text.encode("utf-8"), []
    for word in _words(cues):  # a word not found after the last is the last one's ("7:30")
        if not spoken or word[1] != word[2]:
            spoken.append(word)
    words = []
    for k, (start, at, _, value) in enumerate(spoken):
        upto = spoken[k + 1][1] if k + 1 < len(spoken) else len(data)
        written = " ".join(MARKUP.sub("", data[at:upto].decode("utf-8", "replace")).split())
        words.append((written or value, start))
    end = max((e for sym, _, e in cues.phonemes if sym != SILENCE), default=0.0)
    return [(words[k][1], words[k + WORDS_A_CUE][1] if k + WORDS_A_CUE < len(words) else end,
             " ".join(w for w, _ in words[k:k + WORDS_A_CUE]))
            for k in range(0, len(words), WORDS_A_CUE)]


def _stamp(t: float, comma: bool = False) -> str:
    ms = round(t * 1000)
    return f"{ms // 3_600_000:02d}:{ms // 60_000 % 60:02d}:{ms // 1000 % 60:02d}" + \
        f"{',' if comma else '.'}{ms % 1000:03d}"


def webvtt(cues: Cues) -> str:
    """WebVTT: &, < and > escaped in the text (so no "-->" ends a cue)."""
    out = ["WEBVTT", ""]
    for start, end, text in subtitles(cues):
        text = text.replace("&", "&amp;").replace("<", "&lt;").replace(">", "&gt;")
        out += [f"{_stamp(start)} --> {_stamp(end)}", text, ""]
    return "\n".join(out)


def srt(cues: Cues) -> str:
    """SubRip: numbered cues, times with a comma."""
    out = []
    for k, (start, end, text) in enumerate(subtitles(cues), 1):
        out += [str(k), f"{_stamp(start, True)} --> {_stamp(end, True)}",
                text.replace("-->", "->"), ""]
    return "\n".join(out)


#: The one registry of exports: file ending -> writer.
EXPORTERS = {".tsv": rhubarb_tsv, ".json": rhubarb_json, ".dat": moho_dat,
             ".jsonl": polly_speech_marks, ".csv": oculus_csv, ".vtt": webvtt, ".srt": srt}
#: Each export option (sinks.Targets) and the endings it writes.
OPTIONS = {"cues": (".tsv", ".json", ".dat"), "speech_marks": (".jsonl",),
           "visemes": (".csv",), "subtitles": (".vtt", ".srt")}


def render(cues: Cues, ending: str) -> str:
    """`cues` in the format that `ending` (".tsv", ...) names."""
    return EXPORTERS[ending](cues)
