"""Subtitles: WebVTT cues of the words a run spoke, timed by its speech marks, each word
as the text writes it."""

from __future__ import annotations

import re
import time

MARKUP = re.compile(r"<[^>]*>|\[[^\]]*\]")  # SSML tags, inline tags: not shown


def webvtt(marks: list[dict], text: str, end: float, per_cue: int = 7) -> str:
    """WebVTT cues of the speech marks' words, about `per_cue` words each, each word as the
    text writes it with the punctuation after it (tags and SSML markup left out); the last
    cue ends at `end` (the speech's last phoneme)."""
    data, spoken = text.encode("utf-8"), []
    for m in marks:  # the words one written word is spoken as ("7:30" says two) are one
        if m["type"] == "word" and (not spoken or m["start"] != spoken[-1]["start"]):
            spoken.append(m)
    words = []
    for k, m in enumerate(spoken):
        upto = spoken[k + 1]["start"] if k + 1 < len(spoken) else len(data)
        written = " ".join(MARKUP.sub("", data[m["start"]:upto].decode("utf-8", "replace"))
                           .split()) or m["value"]
        words.append((_cue_text(written), m["time"] / 1000))

    def stamp(t: float) -> str:
        return time.strftime("%H:%M:%S", time.gmtime(t)) + f".{int(t * 1000) % 1000:03d}"
    out = ["WEBVTT", ""]
    for k in range(0, len(words), per_cue):
        cue = words[k:k + per_cue]
        until = words[k + per_cue][1] if k + per_cue < len(words) else end
        out += [f"{stamp(cue[0][1])} --> {stamp(until)}", " ".join(w for w, _ in cue), ""]
    return "\n".join(out)


def _cue_text(text: str) -> str:
    """Text as a WebVTT cue holds it: &, < and > escaped (so no "-->" ends the cue)."""
    return text.replace("&", "&amp;").replace("<", "&lt;").replace(">", "&gt;")
