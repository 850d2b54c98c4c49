"""What a run writes: video, PNG frames and WAV by their ending (video), the sinks every frame
loop feeds and the output catalogue (sinks), cue formats (exporters), the .fap format
(fapfile), Moho switch data read back (moho) and FAP 1/2 semantics between frames and a FAP
stream (fapframes).

    from snhc_gl.outputs.video import write_wav_to
    write_wav_to("speech.wav", perf.audio, perf.sample_rate)

May import: core, face, animation, render (a sink places the head as a renderer does).
"""
