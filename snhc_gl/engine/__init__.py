"""The engine: the library API every front end drives (the command line, batch jobs, the
preview, the studio). A front end builds a typed request (`SayOptions`: voice, gestures,
look, targets, seed, fps) and calls the engine; none builds another's argv.

    from snhc_gl.engine import SayOptions, Targets, prepare
    perf = prepare("Welcome to here.")   # pipeline.say(text, SayOptions(...)) renders it

prepare makes a performance from a text, a recording or a received utterance; take plays
several performances as one take (audio, frames, cues); play is the one frame loop into the
sinks; request holds the request types and their checks.

May import: core, ttp, recorded, speech, face, animation, render, outputs, stream.
"""

from ..outputs.sinks import Targets
from .frame_loop import Played, Stage, play
from .performances import GestureOptions, MAX_SEED, Recording, Voice, parts, prepare, transcribe
from .request import Look, SayOptions, check_fps, check_targets, stage_of
from .take import frames, take_of

__all__ = ["GestureOptions", "Look", "MAX_SEED", "Played", "Recording", "SayOptions", "Stage",
           "Targets", "Voice", "check_fps", "check_targets", "frames", "parts", "play",
           "prepare", "stage_of", "take_of", "transcribe"]
