"""Golden outputs: for fixed texts and seeds, every file each command writes (trace, WAV, PNG
frames, .fap, cues, speech marks, viseme weights, the stream) is byte-identical to what the
code made when these hashes were recorded (tests/golden.json). Restructuring the code must
not change what it makes; a deliberate change of behaviour re-records them:

    SNHC_GOLDEN_RECORD=1 pytest tests/test_golden.py
"""

import hashlib
import json
import os
from pathlib import Path

import pytest

from snhc_gl.app.cli import main
from conftest import SENTENCE

GOLDEN = Path(__file__).parent / "golden.json"
FIXTURES = Path(__file__).parent / "fixtures"
RECORD = os.environ.get("SNHC_GOLDEN_RECORD") == "1"

#: name -> the command's arguments ({d} is the output folder).
CASES = {
    "say": ["say", SENTENCE, "--seed", "7",
            "--trace", "{d}/t.json", "--wav", "{d}/s.wav", "--frames", "{d}/f",
            "--fap", "{d}/a.fap", "--cues", "{d}/c.tsv", "--speech-marks", "{d}/m.jsonl",
            "--visemes", "{d}/v.csv"],
    "say-options": ["say", "[joy 12] Good morning! [surprise] The news today is big.",
                    "--seed", "3", "--fps", "25", "--rate", "220", "--pitch", "70",
                    "--expression", "sadness:6", "--trace", "{d}/t.json", "--wav",
                    "{d}/s.wav", "--fap", "{d}/a.fap", "--fap-fps", "30", "--cues",
                    "{d}/c.json", "--size", "256x300"],
    "say-cpu": ["say", "Maybe.", "--renderer", "cpu", "--frames", "{d}/f", "--no-blinks",
                "--no-brows", "--cues", "{d}/c.dat"],
    "encode": ["encode", "[anger 9] Please stop the boat by the pier.", "--seed", "5",
               "-o", "{d}/talk.snhc"],
    "say-de": ["say", "Grüß Gott, wie geht es dir heute?", "--lang", "de", "--seed", "2",
               "--trace", "{d}/t.json", "--wav", "{d}/s.wav", "--cues", "{d}/c.tsv"],
    "say-ru": ["say", "Привет, как дела?", "--lang", "ru", "--seed", "4",
               "--trace", "{d}/t.json", "--fap", "{d}/a.fap"],
    "say-cmn": ["say", "你好，今天天气很好。", "--lang", "cmn", "--trace", "{d}/t.json"],
    "encode-ar": ["encode", "مرحبا بكم", "--lang", "ar", "-o", "{d}/talk.snhc"],
    "say-recording": ["say", "--audio", str(FIXTURES / "sense_and_sensibility_0880.wav"),
                      "-f", str(FIXTURES / "sense_and_sensibility_0880.txt"), "--seed", "1",
                      "--trace", "{d}/t.json", "--cues", "{d}/c.tsv", "--fap", "{d}/a.fap"],
    "render-fap": ["render", str(FIXTURES / "xface_style.fap"), "--trace", "{d}/t.json",
                   "--frames", "{d}/f"],
}
#: Decoding a stream encoded by the case named: the same files as say would write.
DECODE = {"decode": ("encode", ["decode", "{d}/../encode/talk.snhc", "--trace", "{d}/t.json",
                                "--wav", "{d}/s.wav", "--frames", "{d}/f"])}


def digests(folder: Path) -> dict[str, str]:
    return {str(p.relative_to(folder)): hashlib.sha256(p.read_bytes()).hexdigest()
            for p in sorted(folder.rglob("*")) if p.is_file()}


def run(name: str, args: list[str], root: Path) -> dict[str, str]:
    """Run in the output folder with relative names: some files name their neighbours
    (a Rhubarb JSON its sound file)."""
    folder = root / name
    folder.mkdir(exist_ok=True)
    cwd = os.getcwd()
    os.chdir(folder)
    try:
        assert main([a.replace("{d}", ".") for a in args]) == 0
    finally:
        os.chdir(cwd)
    return digests(folder)


@pytest.fixture(scope="module")
def made(tmp_path_factory):
    root = tmp_path_factory.mktemp("golden")
    out = {name: run(name, args, root) for name, args in CASES.items()}
    out.update({name: run(name, args, root) for name, (_, args) in DECODE.items()})
    if RECORD:
        GOLDEN.write_text(json.dumps(out, indent=1, sort_keys=True) + "\n")
    return out


@pytest.mark.parametrize("name", list(CASES) + list(DECODE))
@pytest.mark.long
def test_outputs_are_byte_identical_to_the_recorded_ones(made, name):
    want = json.loads(GOLDEN.read_text())[name]
    got = made[name]
    assert sorted(got) == sorted(want)
    changed = [f for f in want if got[f] != want[f]]
    assert not changed, f"{name}: {len(changed)} of {len(want)} files differ: {changed[:5]}"
