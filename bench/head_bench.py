"""The head and the eyes over a 30 s text, from say's own trace, for each head style: how
far the nose tip (9.3) moves (mean and largest distance from where it rests, in eye
distances ES0), the head's largest angles, saccades per minute, and the share of time the
eyes are on the viewer (gaze within 2 degrees), speaking and in pauses.

    python bench/head_bench.py
"""

from __future__ import annotations

import json
import sys
import tempfile
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from snhc_gl import pipeline  # noqa: E402
from snhc_gl.engine import GestureOptions, SayOptions, Targets  # noqa: E402

TEXT = ("Good evening. Tonight the council met in the old hall by the river, and after a long "
        "debate it voted to build a new library. The mayor said the plan would cost less than "
        "the bridge, and that work could start in the spring. Not everyone agreed; a small "
        "group asked for a second vote, but the motion failed. In other news, the harbour "
        "will close for two days next week while the old crane is taken down. Ships will "
        "wait outside the bay, and the ferry will run from the north pier. The weather stays "
        "mild, with rain by Thursday. That is all for tonight; thank you for watching.")


def stats(head: str) -> dict:
    with tempfile.TemporaryDirectory() as d:
        pipeline.say(TEXT, SayOptions(seed=0, gestures=GestureOptions(head=head),
                                      targets=Targets(trace=Path(d) / "t.json")))
        trace = json.loads((Path(d) / "t.json").read_text())
    frames = trace["frames"]
    es = trace["fapu"]["ES0"]
    nose = np.array([f["points"]["9.3"] for f in frames])
    moved = np.linalg.norm(nose - nose[0], axis=1) / es
    gaze = np.array([f["gaze"] for f in frames])
    angles = np.abs(np.array([f["head"] for f in frames])).max(0)
    on = np.hypot(gaze[:, 0], gaze[:, 1]) <= 2.0
    pauses = [(p["start"], p["end"]) for p in trace["phonemes"]
              if p["symbol"] == "_" and p["end"] - p["start"] >= 0.25]
    quiet = np.array([any(a <= f["time"] <= b for a, b in pauses) for f in frames])
    jumps = np.hypot(*np.diff(gaze, axis=0).T) > 0.5
    saccades = int((jumps & ~np.r_[False, jumps[:-1]]).sum())
    minutes = trace["audio_seconds"] / 60
    return {"seconds": trace["audio_seconds"], "nose_mean": moved.mean(), "nose_max": moved.max(),
            "angles": angles, "saccades_per_min": saccades / minutes,
            "viewer_speaking": on[~quiet].mean(), "viewer_pauses": on[quiet].mean() if quiet.any()
            else float("nan")}


def main() -> None:
    print(f"{'head':8s} {'s':>5s} {'nose mean':>10s} {'nose max':>9s} {'pitch/yaw/roll max':>19s} "
          f"{'saccades/min':>13s} {'viewer: speaking':>17s} {'pauses':>7s}")
    for head in ("none", "calm", "lively"):
        s = stats(head)
        print(f"{head:8s} {s['seconds']:5.1f} {s['nose_mean']:9.3f}E {s['nose_max']:8.3f}E "
              f"{'/'.join(f'{a:.1f}' for a in s['angles']):>19s} {s['saccades_per_min']:13.1f} "
              f"{s['viewer_speaking']:17.0%} {s['viewer_pauses']:7.0%}")


if __name__ == "__main__":
    main()
