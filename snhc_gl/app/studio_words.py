"""The studio's words: what went wrong as the page's user says it (what happened, then
what to do: no path, job id or terminal's remedy), with the technical line for a details
fold; what a clip's entry shows; what its files are saved as and what each is for."""

from __future__ import annotations

import re

PATHS = re.compile(r"(?<![\w.])(?:~|/)[^\s'\"()]*[/.][^\s'\"(),;]*")  # a path in a message

#: The engine's words for what went wrong, as a page's user says them (what, then what to
#: do; no job id, no terminal's remedy such as feature points given by hand).
PLAIN = ((re.compile(r"^the request line \d+: "), ""),
         (re.compile(r"the job [0-9a-f]+ has no text \(or audio\) to speak"),
          "there is nothing to say: type a sentence, or give a recording"),
         (re.compile(r"no face found in [^;]*; .*"),
          "no face was found in that photo: give a photo of one face, looking at the camera, "
          "in good light"),
         (re.compile(r"the job [0-9a-f]{12}\b"), "the clip"))


def plain(message: str) -> str:
    """A message for the page: in its user's words (PLAIN), no path of the server's."""
    message = detail(message)
    for pattern, said in PLAIN:
        message = pattern.sub(said, message)
    return message


def detail(message: str) -> str:
    """The message as the engine said it, for the page's details fold: its paths taken out."""
    return PATHS.sub("the file", message)


#: What each of a clip's files is for, by its ending (the first that fits), said in one line
#: under the page's "for developers".
FILES_SAID = ((".mp4", "the video, with its sound"),
              (".webm", "the video, with its sound, the person on a transparent background "
                        "(VP9 with alpha), for video editors and OBS"),
              (".cues.json", "the mouth shapes and their times, for an animation tool (Rhubarb's "
                             "cue form)"),
              (".marks.jsonl", "each word's and sentence's time, as speech marks (Amazon Polly's "
                               "form)"),
              (".vtt", "the spoken words as subtitles (WebVTT)"),
              (".srt", "the spoken words as subtitles (SubRip)"),
              (".snhc", "the clip as face parameters instead of video, for another snhc-gl to "
                        "play (snhc-gl decode)"),
              (".json", "every frame's face parameters and feature points (the trace), for "
                        "checking or another player"))


def said_of(name: str) -> str:
    return next((words for ending, words in FILES_SAID if name.endswith(ending)), "")


def shown(clip) -> dict:
    """A clip as the page lists it: its words, state, face and voice, and its files (each
    with the name it is saved as and what it is for)."""
    return {"id": clip.id, "text": clip.text[:200], "state": clip.state, "done": clip.done,
            "total": clip.total, "error": clip.error, "face": clip.face, "who": clip.who,
            "voice": clip.voice, "burned": clip.burned,
            "files": {name: f"/files/{clip.id}/{name}" for name in clip.files},
            "names": {name: download_name(clip, name) for name in clip.files},
            "about": {name: said_of(name) for name in clip.files}}


def download_name(clip, name: str) -> str:
    """What a clip's file is saved as: named after its text's first words
    (bob-met-my-mom.mp4, bob-met-my-mom.marks.jsonl), not its job's id."""
    words = re.findall(r"[a-z0-9]+", re.sub(r"<[^>]*>|\[[^\]]*\]", " ", clip.text.lower()))
    slug = "-".join(words[:6])[:48].strip("-") or "clip"
    rest = name[len(clip.id):] if name.startswith(clip.id) else "-" + name
    return slug + rest
