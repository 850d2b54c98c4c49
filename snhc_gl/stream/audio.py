"""Recorded speech on the wire: the utterance's own audio coded by Opus (RFC 6716, in an
Ogg container, RFC 7845) through the bundled ffmpeg's libopus, beside its events.

Opus at BITRATE in its speech ("voip") mode: about 70 times the events' few hundred bit/s,
and about a tenth of the MP4 the receiver would otherwise be sent. Ogg Opus keeps the
encoder's pre-skip and the final granule position, so the decoded audio has the recording's
length, sample for sample.
"""

from __future__ import annotations

import subprocess

import imageio_ffmpeg
import numpy as np

from ..recorded.pcm import DecodeFailed, decode as pcm_decode
from .arith import CodingError

BITRATE = 24_000  # bit/s: wideband speech, transparent for lip sync and easy listening


def encode(samples: np.ndarray, rate: int) -> bytes:
    """Mono int16 samples at `rate` as an Ogg Opus stream."""
    return _ffmpeg(["-f", "s16le", "-ar", str(rate), "-ac", "1", "-i", "-", "-c:a",
                    "libopus", "-b:a", str(BITRATE), "-application", "voip", "-f", "ogg",
                    "-"], np.ascontiguousarray(samples, "<i2").tobytes(), "code")


def decode(data: bytes, rate: int, samples: int) -> np.ndarray:
    """An Ogg Opus stream as `samples` mono int16 samples at `rate` (what is missing, from
    a stream cut short, is silence). ffmpeg is stopped at that count: however much the
    packets would expand to, no more is decoded."""
    try:
        pcm, _ = pcm_decode(["-f", "ogg", "-i", "-", "-f", "s16le", "-ac", "1", "-ar",
                             str(rate), "-"], samples, data)
    except DecodeFailed as exc:
        raise CodingError(f"cannot decode the Opus audio: {exc}") from None
    return np.concatenate([pcm, np.zeros(samples - len(pcm), np.int16)])


def _ffmpeg(args: list[str], data: bytes, what: str) -> bytes:
    r = subprocess.run([imageio_ffmpeg.get_ffmpeg_exe(), "-v", "error", *args], input=data,
                       capture_output=True)
    if r.returncode != 0:
        raise CodingError(f"cannot {what} the Opus audio: "
                          f"{r.stderr.decode(errors='replace').strip()[-200:]}")
    return r.stdout
