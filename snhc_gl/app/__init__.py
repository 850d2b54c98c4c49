"""The front ends: the command line (cli, its parser in arguments), batch jobs on Dask
(jobs: a jobs file read as data; batch), the real-time preview (preview, preview_window,
preview_clock), contact sheets (sheet) and the terminal progress line (progress).

May import: core, ttp, recorded, speech, face, animation, render, outputs, stream, engine,
pipeline (only the app and the pipeline know the whole chain).
"""
