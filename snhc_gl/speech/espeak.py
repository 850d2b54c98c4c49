"""Thin ctypes binding to the libespeak-ng that `espeakng-loader` ships (no system espeak).

Only what synth.py and espeak_reads.py need: synchronous synthesis into a callback that
collects the samples and the phoneme and word events (speak_lib.h), phonemes as espeak's
mnemonics or, with `ipa`, as IPA; and the list of its voices (one per language).

libespeak-ng keeps synthesis state in function statics that no API resets (the flutter
phase `Flutter_ix` in wavegen.c, among others), so in one process the same phonemes give
slightly different samples and timings each time. Speech must be reproducible (same text,
same frames), so only the first synthesis of a process runs here, with the statics still
at their initial values (and only if no phonemes were read here before it); every later one
runs in a child forked for it from a clean server process.
"""

from __future__ import annotations

import ctypes
import functools
import itertools
import os
import pickle
import re
import signal
import struct
import subprocess
import sys
import threading
from pathlib import Path

import espeakng_loader
import numpy as np

AUDIO_OUTPUT_SYNCHRONOUS = 2
INITIALIZE_PHONEME_EVENTS, INITIALIZE_PHONEME_IPA = 0x0001, 0x0002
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


class _Voice(ctypes.Structure):
    _fields_ = [("name", ctypes.c_char_p), ("languages", ctypes.c_void_p),
                ("identifier", ctypes.c_char_p), ("gender", ctypes.c_ubyte),
                ("age", ctypes.c_ubyte), ("variant", ctypes.c_ubyte), ("xx1", ctypes.c_ubyte),
                ("score", ctypes.c_int), ("spare", ctypes.c_void_p)]


_Callback = ctypes.CFUNCTYPE(ctypes.c_int, ctypes.POINTER(ctypes.c_short), ctypes.c_int,
                             ctypes.POINTER(_Event))
_lock = threading.Lock()


@functools.cache
def _library(ipa: bool = False) -> tuple[ctypes.CDLL, int]:
    """The library, initialised once in a process: phoneme events as mnemonics, or as IPA
    (only ever in a child forked for one synthesis: one process never asks for both)."""
    lib = ctypes.CDLL(espeakng_loader.get_library_path())
    lib.espeak_Initialize.restype = ctypes.c_int
    rate = lib.espeak_Initialize(AUDIO_OUTPUT_SYNCHRONOUS, 0,
                                 espeakng_loader.get_data_path().encode(),
                                 INITIALIZE_PHONEME_EVENTS
                                 | (INITIALIZE_PHONEME_IPA if ipa else 0))
    if rate <= 0:
        raise RuntimeError("libespeak-ng failed to initialise")
    return lib, rate


_used_here = False


def synthesize(text: str, voice: str, rate_wpm: int, pitch: int, ipa: bool = False
               ) -> tuple[np.ndarray, int, list[tuple[int, str, int, int]]]:
    """Speak `text` (flags: UTF-8, [[ ]] phonemes). Returns (int16 samples, sample rate,
    events as (type, phoneme name or "", sample index, text position: 1-based character)).
    With `ipa` the phoneme names are IPA (and the synthesis always runs in a child)."""
    global _used_here
    with _lock:
        first, _used_here = not _used_here and not ipa, _used_here or not ipa
    if first:
        return _synthesize_here(text, voice, rate_wpm, pitch)
    request = (text, voice, rate_wpm, pitch, ipa)
    try:
        return _zygote().call(request)
    except _ServerGone:  # killed from outside: once more, with a new server
        _zygote.cache_clear()
        return _zygote().call(request)


def warm_up() -> None:
    """Start the forking server now (a few hundred ms), so that no later synthesis waits
    for it; for interactive use, where the first utterance must start at once."""
    _zygote()


class _Zygote:
    """A clean process (this module and numpy imported, no threads, espeak not initialised)
    that forks one child per synthesis. multiprocessing's pools would re-import the caller's
    main module in every child (the CLI's, about 0.4 s); a fork of this process costs a few
    milliseconds. Requests and results are length-prefixed pickles on its stdin and stdout."""

    def __init__(self) -> None:
        env = {**os.environ, "PYTHONPATH": os.pathsep.join(p for p in sys.path if p)}
        self.proc = subprocess.Popen([sys.executable, "-c", f"import {__name__} as m; m._serve()"],
                                     stdin=subprocess.PIPE, stdout=subprocess.PIPE, env=env)
        self.lock = threading.Lock()
        if _receive(self.proc.stdout) is None:  # it says it is ready once its imports are done
            raise RuntimeError("the espeak-ng server process did not start")

    def call(self, request: tuple):
        with self.lock:
            try:
                _send(self.proc.stdin, request)
                reply = _receive(self.proc.stdout)
            except BrokenPipeError:
                reply = None
        if reply is None:
            raise _ServerGone("the espeak-ng server process ended")
        ok, value = reply
        if not ok:
            raise value
        return value


class _ServerGone(RuntimeError):
    pass


@functools.cache
def _zygote() -> _Zygote:
    return _Zygote()


def _send(stream, obj) -> None:
    data = pickle.dumps(obj)
    stream.write(struct.pack("<Q", len(data)) + data)
    stream.flush()


def _receive(stream):
    head = stream.read(8)
    if len(head) < 8:
        return None
    return pickle.loads(stream.read(struct.unpack("<Q", head)[0]))


def _serve() -> None:
    """The forking server's loop; it ends when its parent closes stdin."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # Ctrl+C is the parent's to handle
    requests, replies = sys.stdin.buffer, sys.stdout.buffer
    _send(replies, (True, None))
    while (request := _receive(requests)) is not None:
        r, w = os.pipe()
        pid = os.fork()
        if pid == 0:  # the child: one synthesis with espeak's statics fresh, then gone
            os.close(r)
            with os.fdopen(w, "wb") as out:
                try:
                    reply = (True, _synthesize_here(*request))
                except Exception as exc:  # noqa: BLE001 - carried to the caller, raised there
                    reply = (False, exc)
                _send(out, reply)
            os._exit(0)
        os.close(w)
        with os.fdopen(r, "rb") as result:
            reply = _receive(result)
        _, status = os.waitpid(pid, 0)
        if reply is None:
            reply = (False, RuntimeError(f"libespeak-ng crashed (wait status {status})"))
        _send(replies, reply)


def _synthesize_here(text: str, voice: str, rate_wpm: int, pitch: int, ipa: bool = False
                     ) -> tuple[np.ndarray, int, list[tuple[int, str, int, int]]]:
    lib, sample_rate = _library(ipa)
    chunks: list[np.ndarray] = []
    events: list[tuple[int, str, int, int]] = []

    def collect(wav, n, ev):  # called by espeak for every buffer
        if n > 0:
            chunks.append(np.ctypeslib.as_array(wav, (n,)).copy())
        i = 0
        while ev[i].type != EVENT_LIST_TERMINATED:
            e = ev[i]
            name = e.id.string.decode("utf-8", "replace") if e.type == EVENT_PHONEME else ""
            events.append((e.type, name, e.sample, e.text_position))
            i += 1
        return 0

    callback = _Callback(collect)
    data = text.encode("utf-8")
    with _lock:
        if lib.espeak_SetVoiceByName(voice.encode()) != 0:
            raise ValueError(f"espeak-ng has no voice {voice!r}")
        # espeak-ng's own random numbers (the breath noise of variants like f2, f3) are
        # seeded from the clock unless set: the same text must give the same samples
        lib.espeak_ng_SetRandSeed(ctypes.c_long(1))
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


def voices() -> list[tuple[str, tuple[str, ...], str]]:
    """espeak-ng's voices: (name, language codes, most preferred first; identifier)."""
    lib, _ = _library()
    lib.espeak_ListVoices.restype = ctypes.POINTER(ctypes.POINTER(_Voice))
    with _lock:
        listed = lib.espeak_ListVoices(None)
        out = []
        for i in itertools.count():
            if not listed[i]:
                break
            v = listed[i].contents
            codes, at = [], v.languages
            while ctypes.string_at(at, 1) != b"\0":  # priority byte, code, NUL; then NUL
                code = ctypes.string_at(at + 1)
                codes.append(code.decode("ascii", "replace"))
                at += len(code) + 2
            out.append((v.name.decode("utf-8", "replace").strip(), tuple(codes),
                        v.identifier.decode("ascii", "replace")))
    return out


def has_dictionary(identifier: str, code: str) -> bool:
    """Whether the data holds the dictionary a voice uses: the one its file names, else
    the one of its language code (before any `-`), as espeak-ng looks it up."""
    data = Path(espeakng_loader.get_data_path())
    voice = next((p for p in (data / "lang" / identifier, data / "voices" / identifier)
                  if p.is_file()), None)
    text = voice.read_text(encoding="latin-1") if voice else ""
    named = re.search(r"^dictionary\s+(\S+)", text, re.M)
    return (data / f"{named.group(1) if named else code.split('-')[0]}_dict").is_file()


def text_to_phonemes(text: str, voice: str) -> str:
    """espeak-ng's own front end: the phoneme mnemonics of `text`, space-separated
    (espeak_TextToPhonemes); used to compare front ends, not for speech. It moves the
    library's statics as a synthesis does: every later synthesis runs in a forked child."""
    global _used_here
    lib, _ = _library()
    lib.espeak_TextToPhonemes.restype = ctypes.c_char_p
    lib.espeak_TextToPhonemes.argtypes = [ctypes.POINTER(ctypes.c_char_p), ctypes.c_int,
                                          ctypes.c_int]
    out = []
    with _lock:
        _used_here = True
        if lib.espeak_SetVoiceByName(voice.encode()) != 0:
            raise ValueError(f"espeak-ng has no voice {voice!r}")
        buf = ctypes.c_char_p(text.encode("utf-8"))
        ptr = ctypes.pointer(buf)
        while ptr.contents.value:
            res = lib.espeak_TextToPhonemes(ptr, CHARS_UTF8, ord(" ") << 8)
            if res:
                out.append(res.decode("utf-8", "replace"))
    return " ".join(out)
