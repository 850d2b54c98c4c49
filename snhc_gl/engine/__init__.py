"""The engine: the one door of every front end (the command line, batch jobs, the preview,
the studio, a receiver). A front end builds a typed request (`SayOptions`: voice, gestures,
look, targets, expressions, seed, fps) and calls a command; none builds another's argv, and
none imports below the engine (tests/test_layers.py).

    from snhc_gl.engine import SayOptions, Targets, say
    say("Welcome to here.", SayOptions(targets=Targets(Path("hello.mp4"))))

commands: say, encode, decode, send, receive, render a .fap or Moho track; request: the
request types and their checks; catalogue: the languages, voices, expressions, styles,
renderers and characters a front end offers, and a text's phonemes; live: a window's
session (idling, utterances typed or received); sheet: contact sheets; performances,
take, frame_loop, streamed: what the commands are made of.

May import: core, ttp, recorded, speech, face, animation, render, outputs, stream.
"""

from ..core import limits
from ..core.expression import DEFAULT_INTENSITY, MAX_INTENSITY, NEUTRAL, Expression
from ..core.expression_library import Library
from ..core.files import Outputs, check_writable, write_bytes
from ..core.performance import Performance
from ..face.character import character_file, files_of, is_character
from ..face.landmarks import LANDMARK_NAMES
from ..face.model import Face
from ..face.overlay import draw_fit
from ..face.sources import fit_face, load_face
from ..outputs.exporters import OPTIONS as EXPORT_ENDINGS
from ..outputs.sinks import OUTPUT_KINDS, OUTPUTS, Targets
from ..outputs.video import write_wav_to
from ..render.screen import Screen
from ..stream.link import END_OF_STREAM, Received, accept_stream, parse_address, subscribe
from ..stream.relay import run_relay
from ..ttp.ssml import wrapped as as_ssml
from .catalogue import (CHARACTER_PREFIX, DEFAULT_LANGUAGE, DEFAULT_PITCH, DEFAULT_RATE_WPM,
                        GAZE_STYLES, HEAD_STYLES, PLACES, RENDERERS, Language, aligned_words,
                        characters, check_voice, expression_names, find_language,
                        language_table, phoneme_rows, voice_listing, voice_sample)
from .commands import (EncodeResult, check_stream_face, decode, drawable, encode, perform,
                       performances_of, receive, render_fap, render_utterance, say, send)
from .frame_loop import Played, Stage, play
from .live import Live, Utterance, label, link_utterances, stream_utterances
from .performances import MAX_SEED, Recording, parts, prepare, transcribe
from .request import (GestureOptions, Look, SayOptions, Voice, check_fps, check_request,
                      check_targets, library_of, parse_expression, stage_of)
from .sheet import write_sheets
from .take import frames, take_of

__all__ = [
    # commands
    "say", "encode", "decode", "send", "receive", "render_fap", "render_utterance", "perform",
    "performances_of", "check_stream_face", "drawable", "EncodeResult", "Played", "write_sheets",
    "fit_face", "load_face", "draw_fit", "run_relay", "LANDMARK_NAMES",
    # requests and their parts
    "SayOptions", "Look", "Voice", "GestureOptions", "Targets", "Recording", "Expression",
    "Library", "library_of", "parse_expression", "check_request", "check_fps",
    "check_targets", "stage_of", "NEUTRAL", "DEFAULT_INTENSITY", "MAX_INTENSITY", "MAX_SEED",
    "OUTPUTS", "OUTPUT_KINDS", "EXPORT_ENDINGS", "limits", "as_ssml",
    # the catalogue
    "CHARACTER_PREFIX", "DEFAULT_LANGUAGE", "DEFAULT_PITCH", "DEFAULT_RATE_WPM", "GAZE_STYLES",
    "HEAD_STYLES", "PLACES", "RENDERERS", "Language", "aligned_words", "characters", "check_voice",
    "expression_names", "find_language", "language_table", "phoneme_rows", "voice_listing",
    "voice_sample",
    "character_file", "files_of", "is_character",
    # a live session, a link
    "Live", "Utterance", "label", "link_utterances", "stream_utterances", "Screen",
    "Performance", "write_wav_to", "parse_address", "subscribe", "accept_stream",
    "END_OF_STREAM", "Received",
    # what the commands are made of
    "Face", "Stage", "play", "parts", "prepare", "transcribe", "frames", "take_of",
    "Outputs", "check_writable", "write_bytes",
]
