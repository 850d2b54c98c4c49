"""The front ends: the command line (cli, its parser in arguments, what it is given in
inputs), batch jobs on Dask (jobs: a jobs file read as data; batch), the studio's web page
and its server (studio, studio_jobs: renders as batch jobs; the page in page/), the real-time
preview (preview, preview_window, preview_clock), contact sheets (sheet) and the terminal
progress line (progress).

    from snhc_gl.app.cli import main
    main(["say", "Welcome to here.", "-o", "welcome.mp4"])   # 0, or 2 with one line

May import: core, ttp, recorded, speech, face, animation, render, outputs, stream, engine,
pipeline (only the app and the pipeline know the whole chain).
"""
