"""Thin ctypes binding to the libespeak-ng that `espeakng-loader` ships (no system espeak).

Only what speech.py needs: synchronous synthesis into a callback that collects the samples
and the phoneme events (speak_lib.h).

libespeak-ng keeps synthesis state in function statics that no API resets (the flutter
phase `Flutter_ix` in wavegen.c, among others), so in one process the same phonemes give
slightly different samples and timings each time. Speech must be reproducible (same text,
same frames), so only the first synthesis of a process runs here, with the statics still
at their initial values; every later one runs in a fresh child process.
"""

from __future__ import annotations

import ctypes
import functools
import multiprocessing
import threading
from concurrent.futures import ProcessPoolExecutor

import espeakng_loader
import numpy as np

AUDIO_OUTPUT_SYNCHRONOUS = 2
INITIALIZE_PHONEME_EVENTS = 0x0001
CHARS_UTF8 = 1
PHONEMES = 0x100  # text inside [[ ]] is read as phoneme mnemonics
EVENT_LIST_TERMINATED, EVENT_WORD, EVENT_END, EVENT_PHONEME = 0, 1, 5, 7
PARAM_RATE, PARAM_PITCH = 1, 3


class _EventId(ctypes.Union):
    _fields_ = [("number", ctypes.c_int), ("name", ctypes.c_char_p),
                ("string", ctypes.c_char * 8)]


class _Event(ctypes.Structure):
    _fields_ = [("type", ctypes.c_int), ("unique_identifier", ctypes.c_uint),
                ("text_position", ctypes.c_int), ("length", ctypes.c_int),
                ("audio_position", ctypes.c_int), ("sample", ctypes.c_int),
                ("user_data", ctypes.c_void_p), ("id", _EventId)]


_Callback = ctypes.CFUNCTYPE(ctypes.c_int, ctypes.POINTER(ctypes.c_short), ctypes.c_int,
                             ctypes.POINTER(_Event))
_lock = threading.Lock()


@functools.cache
def _library() -> tuple[ctypes.CDLL, int]:
    lib = ctypes.CDLL(espeakng_loader.get_library_path())
    lib.espeak_Initialize.restype = ctypes.c_int
    rate = lib.espeak_Initialize(AUDIO_OUTPUT_SYNCHRONOUS, 0,
                                 espeakng_loader.get_data_path().encode(),
                                 INITIALIZE_PHONEME_EVENTS)
    if rate <= 0:
        raise RuntimeError("libespeak-ng failed to initialise")
    return lib, rate


_used_here = False


def synthesize(text: str, voice: str, rate_wpm: int, pitch: int
               ) -> tuple[np.ndarray, int, list[tuple[int, str, int]]]:
    """Speak `text` (flags: UTF-8, [[ ]] phonemes). Returns (int16 samples, sample rate,
    events as (type, phoneme name or "", sample index))."""
    global _used_here
    with _lock:
        first, _used_here = not _used_here, True
    if first:
        return _synthesize_here(text, voice, rate_wpm, pitch)
    return _fresh_process().submit(_synthesize_here, text, voice, rate_wpm, pitch).result()


def _nothing() -> None:
    return None


def warm_up() -> None:
    """Start the fresh-process pool now (a few hundred ms), so that no later synthesis
    waits for it; for interactive use, where the first utterance must start at once."""
    _fresh_process().submit(_nothing).result()


@functools.cache
def _fresh_process() -> ProcessPoolExecutor:
    """A pool whose every task runs in a new process forked from a clean server."""
    methods = multiprocessing.get_all_start_methods()
    if "forkserver" in methods:
        ctx = multiprocessing.get_context("forkserver")
        # The server imports this module (and numpy) once; each child is forked from it
        # with them loaded, so a synthesis does not wait for imports.
        ctx.set_forkserver_preload([__name__])
    else:
        ctx = multiprocessing.get_context("spawn")
    return ProcessPoolExecutor(max_workers=1, mp_context=ctx, max_tasks_per_child=1)


def _synthesize_here(text: str, voice: str, rate_wpm: int, pitch: int
                     ) -> tuple[np.ndarray, int, list[tuple[int, str, int]]]:
    lib, sample_rate = _library()
    chunks: list[np.ndarray] = []
    events: list[tuple[int, str, int]] = []

    def collect(wav, n, ev):  # called by espeak for every buffer
        if n > 0:
            chunks.append(np.ctypeslib.as_array(wav, (n,)).copy())
        i = 0
        while ev[i].type != EVENT_LIST_TERMINATED:
            e = ev[i]
            name = e.id.string.decode("utf-8", "replace") if e.type == EVENT_PHONEME else ""
            events.append((e.type, name, e.sample))
            i += 1
        return 0

    callback = _Callback(collect)
    data = text.encode("utf-8")
    with _lock:
        if lib.espeak_SetVoiceByName(voice.encode()) != 0:
            raise ValueError(f"espeak-ng has no voice {voice!r}")
        lib.espeak_SetParameter(PARAM_RATE, rate_wpm, 0)
        lib.espeak_SetParameter(PARAM_PITCH, pitch, 0)
        lib.espeak_SetSynthCallback(callback)
        status = lib.espeak_Synth(data, len(data) + 1, 0, 0, 0, CHARS_UTF8 | PHONEMES,
                                  None, None)
        lib.espeak_Synchronize()
    if status != 0:
        raise RuntimeError(f"espeak_Synth failed with status {status}")
    samples = np.concatenate(chunks) if chunks else np.zeros(0, np.int16)
    return samples.astype(np.int16), sample_rate, events


def text_to_phonemes(text: str, voice: str) -> str:
    """espeak-ng's own front end: the phoneme mnemonics of `text`, space-separated
    (espeak_TextToPhonemes); used to compare front ends, not for speech."""
    lib, _ = _library()
    lib.espeak_TextToPhonemes.restype = ctypes.c_char_p
    lib.espeak_TextToPhonemes.argtypes = [ctypes.POINTER(ctypes.c_char_p), ctypes.c_int,
                                          ctypes.c_int]
    out = []
    with _lock:
        if lib.espeak_SetVoiceByName(voice.encode()) != 0:
            raise ValueError(f"espeak-ng has no voice {voice!r}")
        buf = ctypes.c_char_p(text.encode("utf-8"))
        ptr = ctypes.pointer(buf)
        while ptr.contents.value:
            res = lib.espeak_TextToPhonemes(ptr, CHARS_UTF8, ord(" ") << 8)
            if res:
                out.append(res.decode("utf-8", "replace"))
    return " ".join(out)
