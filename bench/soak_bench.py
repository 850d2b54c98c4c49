"""Soak: `say` (MP4 + trace) and `encode` of 1 and 30 minutes of speech, each in a fresh
process, as peak memory and time ratios (the 30-minute run against the 1-minute one).

    python bench/soak_bench.py [--minutes 30] [--size 512x600]

Targets: peak RSS at 30 minutes within 1.5x of 1 minute (memory flat: long texts are
spoken in parts, audio goes to a scratch WAV, frames are sampled and the trace written as
they are drawn), time within 1.3x of 30 times the 1-minute time (linear).
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SENTENCES = ("The quick brown fox jumps over the lazy dog. Bob put my map on the car, so who "
             "knew the old blue boat would float? Five wizards box quickly in the warm night. "
             "On 3 May the council met at seven and voted to build a new library by the river. ")
WORDS_PER_MINUTE = 150  # about espeak-ng's rate at the default 175 wpm with pauses

RUN = """
import json, re, sys, time
sys.path.insert(0, {root!r})
from snhc_gl.app.cli import main
t = time.perf_counter()
code = main({args!r})
print(json.dumps({{"code": code, "seconds": time.perf_counter() - t,
                  "peak_mb": int(re.search(r"VmHWM:\\s+(\\d+)",
                                           open("/proc/self/status").read())[1]) / 1024}}))
"""


def measure(args: list[str]) -> dict:
    out = subprocess.run([sys.executable, "-c", RUN.format(root=str(ROOT), args=args)],
                         capture_output=True, text=True, check=True)
    result = json.loads(out.stdout.strip().splitlines()[-1])
    assert result["code"] == 0, out.stderr
    return result


def text_of(minutes: float) -> str:
    words = SENTENCES.split()
    n = int(minutes * WORDS_PER_MINUTE)
    return " ".join(words[i % len(words)] for i in range(n)) + "."


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--minutes", type=float, default=30)
    ap.add_argument("--size", default="512x600")
    a = ap.parse_args()
    with tempfile.TemporaryDirectory() as d:
        d = Path(d)
        for minutes in (1, a.minutes):
            (d / f"{minutes:g}.txt").write_text(text_of(minutes))
        for command in ("say", "encode"):
            runs = {}
            for minutes in (1, a.minutes):
                src = ["-f", str(d / f"{minutes:g}.txt")]
                outs = (["-o", str(d / "o.mp4"), "--trace", str(d / "o.json"), "--size", a.size]
                        if command == "say" else ["-o", str(d / "o.snhc")])
                runs[minutes] = measure([command, *src, *outs])
            one, long = runs[1], runs[a.minutes]
            memory = long["peak_mb"] / one["peak_mb"]
            speed = long["seconds"] / (a.minutes * one["seconds"])
            print(f"{command}: 1 min {one['peak_mb']:.0f} MB {one['seconds']:.1f} s; "
                  f"{a.minutes:g} min {long['peak_mb']:.0f} MB {long['seconds']:.1f} s; "
                  f"memory {memory:.2f}x (target <= 1.5: {'met' if memory <= 1.5 else 'NOT met'}), "
                  f"time {speed:.2f}x of linear (target <= 1.3: "
                  f"{'met' if speed <= 1.3 else 'NOT met'})", flush=True)


if __name__ == "__main__":
    main()
