"""Make tests/fixtures/streams/: one .snhc stream written by each older layout's last
commit (models.LAYOUTS, docs/stream.md section 8), with what that commit's own `decode`
drew from it (its phonemes, and a digest of its trace's frames), so that
tests/test_stream_formats.py checks every stream snhc-gl ever wrote still decodes as it
did. Needs the repository's history (git worktrees of those commits) and this checkout's
environment:

    python scripts/make_stream_fixtures.py
"""

from __future__ import annotations

import json
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests"))
from test_stream_formats import frames_digest  # noqa: E402  the digest the test checks
OUT = ROOT / "tests" / "fixtures" / "streams"
TEXT = "[joy 12] Bob put my map on the car, so who knew the old blue boat?"
SIZE = "128x150"
#: name -> (the last commit that wrote it, what its header holds)
WRITERS = {
    "format1": "86af1b8^",  # layout 1: no head or eye motion, linear tweens
    "format2a": "c8c529d^",  # 2a: the head and eyes
    "format2b": "b057129^",  # 2b: the tween and the vowels' loudness
    "format2c": "911a094^",  # 2c: loudness measured by the receiver
    "format3a": "3feee37^",  # 3a: SSML's prosody, timed pauses and marks; no voice named
    "format3a-voice": "8f12a82^",  # 3a, its header naming the voice
    "format3b-voice": "367c3dc^",  # 3b: 16 expressions, its header naming the voice
    "format3b": "885e49e",  # 3b with the expressions in its header; before format 4
}


def main() -> None:
    OUT.mkdir(parents=True, exist_ok=True)
    expected = {}
    with tempfile.TemporaryDirectory() as scratch:
        for name, commit in WRITERS.items():
            tree = Path(scratch) / name
            subprocess.run(["git", "worktree", "add", "-f", "--detach", str(tree), commit],
                           cwd=ROOT, check=True, capture_output=True)
            try:
                env = {"PYTHONPATH": str(tree), "PATH": "/usr/bin:/bin"}
                run = [sys.executable, "-m", "snhc_gl.app.cli"]
                stream, trace = OUT / f"{name}.snhc", Path(scratch) / f"{name}.json"
                subprocess.run(run + ["encode", TEXT, "--seed", "7", "-o", str(stream)],
                               cwd=tree, env=env, check=True, capture_output=True)
                subprocess.run(run + ["decode", str(stream), "--trace", str(trace), "--size",
                                      SIZE], cwd=tree, env=env, check=True,
                               capture_output=True)
                drawn = json.loads(trace.read_text())
                keys = sorted(drawn["frames"][0])
                commit_id = subprocess.run(["git", "rev-parse", commit], cwd=ROOT, check=True,
                                           capture_output=True, text=True).stdout.strip()
                expected[name] = {
                    "commit": commit_id, "text": TEXT, "size": SIZE,
                    "phonemes": [[p["symbol"], p["start"], p["end"]]
                                 for p in drawn["phonemes"]],
                    "frames": len(drawn["frames"]), "frame_keys": keys,
                    # [without the points, with them, without what is measured on the
                    # drawn mesh: the points and the lids' gap]
                    "frames_sha256": [frames_digest(drawn, [k for k in keys if k != "points"]),
                                      frames_digest(drawn, keys),
                                      frames_digest(drawn, [k for k in keys if k not in
                                                            ("points", "eyelid_gap")])]}
            finally:
                subprocess.run(["git", "worktree", "remove", "--force", str(tree)], cwd=ROOT,
                               capture_output=True)
    (OUT / "expected.json").write_text("{\n" + ",\n".join(
        f" {json.dumps(k)}: {json.dumps(v)}" for k, v in expected.items()) + "\n}\n")
    print(f"wrote {len(expected)} streams to {OUT}")


if __name__ == "__main__":
    main()
