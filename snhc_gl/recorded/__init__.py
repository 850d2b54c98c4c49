"""Recorded speech: audio decoded to PCM through ffmpeg, bounded (pcm); its phonemes
force-aligned to a transcript or recognised by a phone loop with pocketsphinx (recognise),
span by span between pauses for a long recording (alignment, with sequences' banded edit
paths); and dynamic time warping of a synthetic rendering onto it (dtw).

    from snhc_gl.recorded.recognise import read_audio
    samples, rate, at_16k = read_audio(Path("voice.wav"))   # bounded, mono int16

May import: core.
"""
