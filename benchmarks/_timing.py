"""Tiny timing helpers shared by the benchmarks (medians over repeats; machines vary 20-40 %)."""

import statistics
import time


def median_seconds(fn, repeats: int, warmup: int = 3) -> float:
    """Median wall time of ``fn()`` over ``repeats`` calls, after ``warmup`` calls."""
    return interleaved_medians([fn], repeats, warmup)[0]


def interleaved_medians(fns, repeats: int, warmup: int = 3) -> list:
    """Median wall time of each of ``fns``, timed in turn (a, b, a, b, ...) so that a change of
    machine load during the run affects all of them alike."""
    for fn in fns:
        for _ in range(warmup):
            fn()
    samples = [[] for _ in fns]
    for _ in range(repeats):
        for fn, times in zip(fns, samples):
            start = time.perf_counter()
            fn()
            times.append(time.perf_counter() - start)
    return [statistics.median(times) for times in samples]
