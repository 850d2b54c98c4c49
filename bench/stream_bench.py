"""Bitrate of the SNHC parameter stream against the paper's budget and against the video.

    python bench/stream_bench.py [--no-video]

For each passage: the stream's bits per second of speech, split into phonemes (symbols,
stress, durations), text (the words, for the trace and captions), animation (expressions,
blinks, brow raises) and framing (packet headers, CRCs, the stream header repeated every
10 s); beside the paper's 2 + 2 kbit/s and the H.264 MP4 of the same speech; and how many
talking heads a 56 kbit/s modem carries. Goal: at most 500 bit/s, no loss.

Recorded speech (the LibriVox reader of tests/fixtures, with transcripts; needs the
`audio` extra): the events coded as for text, the recording's own audio beside them as
Opus; the split between the two, in bit/s of speech, packets included.
"""

from __future__ import annotations

import argparse
import subprocess
import sys
import tempfile
from dataclasses import replace
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from snhc_gl import pipeline  # noqa: E402
from snhc_gl.engine import request  # noqa: E402
from snhc_gl.core.errors import SnhcError  # noqa: E402
from snhc_gl.engine import SayOptions  # noqa: E402
from snhc_gl.engine.request import Targets
from snhc_gl.face.sources import load_face  # noqa: E402
from snhc_gl.stream.session import StreamWriter, read_all  # noqa: E402

PAPER_BPS = 4000  # the paper: 2 kbit/s of FAPs + 2 kbit/s of phonemic parameters
MODEM_BPS = 56000
GOAL_BPS = 500

PASSAGES = {
    "meeting": [
        "Good morning, everyone. Thank you for joining the meeting today.",
        "We have three items on the agenda: the budget for next year, the new office in "
        "Boston, and the schedule for the product launch.",
        "Let's start with the budget. Sales grew by twelve percent last quarter, which is "
        "better than we expected, so we can afford two more engineers.",
    ],
    "news": [
        "[neutral] In Geneva today, scientists at CERN announced the results of a ten-year "
        "experiment.",
        "The team measured the mass of the W boson to a precision of 0.01%, a result that "
        "may change how physicists think about the Standard Model.",
        "[surprise 8] The measurement disagrees with the theory by seven standard deviations.",
    ],
    "story": [
        "[joy 10] Once upon a time, in a small village by the sea, there lived an old "
        "fisherman and his wife.",
        "Every morning he rowed out past the rocks, and every evening he came home with "
        "his nets full of silver fish.",
        "[sadness 9] But one winter the fish stopped coming, and the village grew quiet.",
        "[neutral] Then, on the first day of spring, something strange appeared on the "
        "horizon.",
    ],
}


def measure(lines: list[str], video: bool) -> dict:
    opts = SayOptions()
    face = load_face(None)
    writer = StreamWriter(request.stream_header(face, opts))
    data, seconds, utterances = b"", 0.0, []
    for i, line in enumerate(lines):
        u = pipeline.perform(line, replace(opts, seed=i))
        utterances.append(u)
        data += writer.utterance(u)
        seconds += u.duration
    data += writer.end()
    got, _ = read_all(data)  # lossless: every utterance decodes to what was sent (the vowels'
    # loudness left to the receiver to measure from the speech it makes again)
    assert [(u.timeline, replace(u.gestures, loudness=None)) for _, u in got] == \
        [(u.timeline, replace(u.gestures, loudness=None)) for u in utterances]
    assert all(g.gestures.loudness is None for _, g in got)
    coded = sum(writer.cost.values())
    payload_bytes = sum(len(p) for p in _payloads(data))
    parts = {k: 8 * payload_bytes * v / coded / seconds for k, v in writer.cost.items()}
    parts["framing"] = (8 * (len(data) - payload_bytes)) / seconds
    out = {"seconds": seconds, "bps": 8 * len(data) / seconds, "parts": parts}
    if video:
        out["video_bps"] = _video_bps(" ".join(lines))
    return out


RECORDINGS = sorted((Path(__file__).resolve().parents[1] / "tests" / "fixtures").glob(
    "sense_and_sensibility_*.wav"))


def measure_recorded() -> dict:
    """Bit/s of speech of the recordings' streams: events (and header, end), Opus audio."""
    from snhc_gl.engine.performances import Recording
    from snhc_gl.stream.packets import AUDIO, PacketReader
    sizes, seconds = {"events": 0, "audio": 0}, 0.0
    for wav in RECORDINGS:
        data, result = pipeline.encode(Recording(wav, wav.with_suffix(".txt").read_text()),
                                       SayOptions(), None)
        seconds += result.audio_seconds
        for p in PacketReader().feed(data):
            sizes["audio" if p.type == AUDIO else "events"] += len(p.pack())
    return {k: 8 * v / seconds for k, v in sizes.items()} | {"seconds": seconds}


def _payloads(data: bytes) -> list[bytes]:
    from snhc_gl.stream.packets import PacketReader
    reader = PacketReader()
    return [p.payload for p in reader.feed(data) + reader.finish() if p.type == b"U"]


def _video_bps(text: str) -> float:
    import imageio_ffmpeg
    with tempfile.TemporaryDirectory() as tmp:
        mp4 = Path(tmp) / "talk.mp4"
        pipeline.say(text, SayOptions(targets=Targets(output=mp4)))
        probe = subprocess.run([imageio_ffmpeg.get_ffmpeg_exe(), "-i", str(mp4)],
                               capture_output=True, text=True).stderr
        seconds = _duration(probe)
        return 8 * mp4.stat().st_size / seconds


def _duration(ffmpeg_log: str) -> float:
    import re
    h, m, s = re.search(r"Duration: (\d+):(\d+):([\d.]+)", ffmpeg_log).groups()
    return int(h) * 3600 + int(m) * 60 + float(s)


def main(argv: list[str] | None = None) -> dict:
    ap = argparse.ArgumentParser()
    ap.add_argument("--no-video", action="store_true", help="skip rendering the MP4s")
    a = ap.parse_args(argv)
    results = {name: measure(lines, not a.no_video) for name, lines in PASSAGES.items()}
    print(f"{'passage':9s} {'speech':>7s} {'stream':>8s} {'phonemes':>9s} {'text':>6s} "
          f"{'anim':>5s} {'framing':>8s} {'vs paper':>9s} {'video':>9s} {'vs video':>9s} "
          f"{'56k link':>9s}")
    for name, r in results.items():
        p = r["parts"]
        video = r.get("video_bps")
        print(f"{name:9s} {r['seconds']:6.1f}s {r['bps']:6.0f}/s {p['phonemes']:8.0f} "
              f"{p['text']:6.0f} {p['animation']:5.0f} {p['framing']:8.0f} "
              f"{PAPER_BPS / r['bps']:8.1f}x "
              + (f"{video / 1000:6.0f}k/s {video / r['bps']:8.0f}x " if video else
                 f"{'-':>9s} {'-':>9s} ")
              + f"{int(MODEM_BPS // r['bps']):8d}")
    worst = max(r["bps"] for r in results.values())
    print(f"bit/s per part, of speech. Worst passage {worst:.0f} bit/s: "
          f"{PAPER_BPS / worst:.1f}x below the paper's {PAPER_BPS} bit/s; goal <= {GOAL_BPS} "
          f"({'met' if worst <= GOAL_BPS else 'not met'}); a 56 kbit/s link carries "
          f"{int(MODEM_BPS // worst)} talking heads (the paper: {MODEM_BPS // PAPER_BPS}).")
    try:
        r = measure_recorded()
    except SnhcError as exc:  # no pocketsphinx
        print(f"recorded speech: skipped ({exc})")
        return results
    print(f"recorded speech ({len(RECORDINGS)} LibriVox clips, {r['seconds']:.1f} s): "
          f"{r['events'] + r['audio']:.0f} bit/s = events {r['events']:.0f} + Opus audio "
          f"{r['audio']:.0f} ({r['audio'] / (r['events'] + r['audio']):.1%} of it)")
    return results


if __name__ == "__main__":
    main()
