"""Batch rendering throughput on Dask: 24 varied jobs (texts, languages, expressions, frame
rates, sizes) rendered by a LocalCluster of 1 and of 2 worker processes, against a plain
sequential loop of `say` calls in one process, all in the same run; and the engine's own
cost per job (a no-op task through the same client).

    python bench/batch_bench.py [--jobs 24]

Throughput is seconds of video rendered per second of wall time. Floors on 2 cores: 2
workers at least 1.6x one worker; the engine's overhead per job under 50 ms.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import tempfile
import time
from dataclasses import replace
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from snhc_gl import pipeline  # noqa: E402
from snhc_gl.app import batch
from snhc_gl.app.jobs import Job, read_jobs  # noqa: E402

TEXTS = [
    ("Good morning, everyone, and welcome to the evening news.", "en-us"),
    ("[joy] The weather will be sunny all weekend across the country.", "en-us"),
    ("[sadness 8] The old bridge over the river closed today after ninety years.", "en-us"),
    ("Guten Abend, meine Damen und Herren, hier sind die Nachrichten.", "de"),
    ("Bonsoir à tous, voici les informations de la soirée.", "fr"),
    ("Buenas noches, estas son las noticias de hoy.", "es"),
    ("[surprise] Nobody expected the result of the final match.", "en-us"),
    ("Добрый вечер, в эфире вечерние новости.", "ru"),
]


def job_rows(n: int) -> list[dict]:
    rows = []
    for k in range(n):
        text, lang = TEXTS[k % len(TEXTS)]
        rows.append({"id": f"job{k:02d}", "text": text, "lang": lang, "seed": k,
                     "size": ("256x300", "320x376", "192x226")[k % 3],
                     "fps": (30, 25)[k % 2], "trace": k % 4 == 0})
    return rows


def sequential(jobs: list[Job], out: Path) -> tuple[float, float]:
    """(wall seconds, video seconds): each job's say call, one after another, here."""
    t, video = time.perf_counter(), 0.0
    for job in jobs:
        targets = replace(job.request.targets, **{k: out / n for k, n in job.outputs.items()})
        video += pipeline.say(job.text, replace(job.request, targets=targets)).audio_seconds
    return time.perf_counter() - t, video


def overhead_ms(workers: int, tasks: int = 200) -> float:
    """The engine's cost per job: a no-op task submitted and gathered the way batch does."""
    from dask.distributed import Client, LocalCluster, as_completed
    with LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                      dashboard_address=None) as cluster, Client(cluster) as client:
        client.submit(len, [], pure=False).result()  # the workers up
        t = time.perf_counter()
        futures = [client.submit(len, [k], pure=False, retries=1) for k in range(tasks)]
        for f in as_completed(futures):
            f.result()
        return (time.perf_counter() - t) / tasks * 1000


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--jobs", type=int, default=24)
    n = ap.parse_args().jobs
    with tempfile.TemporaryDirectory() as d:
        d = Path(d)
        jobs_file = d / "jobs.jsonl"
        jobs_file.write_text("".join(json.dumps(r, ensure_ascii=False) + "\n"
                                     for r in job_rows(n)), encoding="utf-8")
        jobs = read_jobs(jobs_file)
        (d / "seq").mkdir()
        seq_s, video = sequential(jobs, d / "seq")
        runs, starts = {}, {}
        for workers in (1, 2):
            t = time.perf_counter()
            s = batch.run(jobs, d / f"w{workers}", workers=workers, announce=lambda m: None)
            runs[workers] = time.perf_counter() - t
            starts[workers] = s.startup
            assert s.done == n, s
    cost = overhead_ms(2)
    print(f"{n} jobs, {video:.1f} s of video ({os.cpu_count()} cores)")
    print(f"sequential say loop, one process: {seq_s:6.1f} s  {video / seq_s:5.2f} s of video/s")
    for workers, wall in runs.items():
        print(f"batch, {workers} worker(s): {wall:6.1f} s ({starts[workers]:.1f} s of it starting "
              f"the cluster)  {video / wall:5.2f} s of video/s  ({seq_s / wall:.2f}x the loop)")
    ratio = (runs[1] - starts[1]) / (runs[2] - starts[2])
    print(f"2 workers vs 1, rendering (the cluster up): {ratio:.2f}x (floor 1.6x: "
          f"{'met' if ratio >= 1.6 else 'not met'}); with the start {runs[1] / runs[2]:.2f}x")
    print(f"engine overhead per job: {cost:.1f} ms (floor < 50 ms: "
          f"{'met' if cost < 50 else 'not met'})")
    per_core_hour = video / (runs[1] - starts[1]) * 3600 / 60
    print(f"per core: {per_core_hour:.0f} minutes of video an hour; N machines of C cores: "
          f"about N x C x that")


if __name__ == "__main__":
    main()
