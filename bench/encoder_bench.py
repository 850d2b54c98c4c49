"""x264's settings by measurement (issue 40): the frames of one `say` (the bundled face,
10 s of speech) rendered once, kept as raw RGBA, then encoded by each candidate setting at
512x600 and 1920x1080: its time, its file's size and its quality against a lossless encode
of the same frames (PSNR over Y, ffmpeg's psnr filter). What `--quality draft|normal|best`
chooses comes from this table (outputs/video.QUALITY).

    python bench/encoder_bench.py
"""

from __future__ import annotations

import re
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import imageio_ffmpeg

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from snhc_gl import pipeline  # noqa: E402
from snhc_gl.engine import SayOptions  # noqa: E402
from snhc_gl.engine.request import Look, Targets  # noqa: E402

TEXT = " ".join((ROOT / "tests" / "fixtures" / "lighthouse.txt").read_text().split()[:30])
FFMPEG = imageio_ffmpeg.get_ffmpeg_exe()
#: name -> x264 arguments (the rest as outputs/video.py writes them)
CANDIDATES = {
    "ultrafast crf 23": ["-preset", "ultrafast", "-crf", "23"],
    "superfast crf 20": ["-preset", "superfast", "-crf", "20"],
    "veryfast crf 18": ["-preset", "veryfast", "-crf", "18"],
    "veryfast crf 20 keyint 300": ["-preset", "veryfast", "-crf", "20", "-g", "300"],
    "veryfast crf 18 stillimage": ["-preset", "veryfast", "-crf", "18", "-tune",
                                   "stillimage"],
    "faster crf 18": ["-preset", "faster", "-crf", "18"],
    "medium crf 18": ["-preset", "medium", "-crf", "18"],
    "slow crf 16": ["-preset", "slow", "-crf", "16"],
}


def raw_frames(size: tuple[int, int], folder: Path) -> tuple[Path, int]:
    """The frames of the text at `size`, as one raw RGBA file."""
    frames = folder / f"f{size[0]}"
    pipeline.say(TEXT, SayOptions(look=Look(size=size), targets=Targets(frames=frames)))
    raw = folder / f"{size[0]}.rgba"
    subprocess.run([FFMPEG, "-v", "error", "-i", str(frames / "frame_%05d.png"), "-f",
                    "rawvideo", "-pix_fmt", "rgba", str(raw)], check=True)
    return raw, len(list(frames.glob("*.png")))


def encode(raw: Path, size, args: list[str], out: Path) -> float:
    w, h = size
    t = time.perf_counter()
    subprocess.run([FFMPEG, "-v", "error", "-y", "-f", "rawvideo", "-pix_fmt", "rgba", "-s",
                    f"{w}x{h}", "-r", "30", "-i", str(raw), "-c:v", "libx264", *args,
                    "-pix_fmt", "yuv420p", str(out)], check=True)
    return time.perf_counter() - t


def psnr(a: Path, b: Path) -> float:
    r = subprocess.run([FFMPEG, "-i", str(a), "-i", str(b), "-lavfi", "psnr", "-f", "null",
                        "-"], capture_output=True, text=True)
    return float(re.search(r"y:([\d.]+|inf)", r.stderr).group(1).replace("inf", "99"))


def main() -> None:
    with tempfile.TemporaryDirectory() as d:
        d = Path(d)
        for size in ((512, 600), (1920, 1080)):
            raw, n = raw_frames(size, d)
            lossless = d / "lossless.mkv"
            encode(raw, size, ["-preset", "ultrafast", "-qp", "0"], lossless)
            print(f"\n{size[0]}x{size[1]}, {n} frames ({n / 30:.1f} s)")
            print(f"{'setting':30s} {'seconds':>8s} {'x real time':>11s} {'kB':>7s} "
                  f"{'PSNR-Y dB':>9s}")
            for name, args in CANDIDATES.items():
                out = d / "out.mp4"
                seconds = min(encode(raw, size, args, out) for _ in range(2))
                print(f"{name:30s} {seconds:8.2f} {n / 30 / seconds:10.1f}x "
                      f"{out.stat().st_size / 1024:7.0f} {psnr(out, lossless):9.2f}")


if __name__ == "__main__":
    main()
