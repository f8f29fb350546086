"""The threads a campaign's mission may start: the cores divided among the missions that run at once.

A campaign runs its missions side by side, one per worker process. The libraries a mission uses parallelise within
it as well, each with a thread per CPU by default: OpenBLAS's matrix products (the view planner's visibility tests;
numpy's and the one OpenCV bundles), OpenCV's image operations (detection), Mesa's llvmpipe rasteriser (the cameras).
Beside other workers those threads compete for the same cores, and OpenBLAS's and OpenCV's spin while they wait for
work: two missions at once on the 2-core machine spent a quarter more CPU so (docs/performance.md). A worker's
libraries therefore get its share of the cores. OpenCV's pool is sized before the fork, in the driver: resized in a
forked worker whose driver had started it, it hangs (the driver's pool's condition variables are destroyed in the
child, where its threads are gone).
"""
from __future__ import annotations

import os
from contextlib import contextmanager
from typing import Iterator

import cv2
from threadpoolctl import threadpool_limits

LLVMPIPE_THREADS = "LP_NUM_THREADS"  # read by Mesa when the process makes its OpenGL context


def threads_per_mission(missions_at_once: int) -> int:
    """This machine's cores (those this process may run on) shared among `missions_at_once`, at least one each."""
    return max(1, len(os.sched_getaffinity(0)) // max(1, missions_at_once))


def limit_threads(threads: int) -> None:
    """Let this process's numerical and rendering libraries start at most `threads` threads each: in a worker, before
    its mission (its OpenGL context is made after the fork, so the rasteriser's setting holds)."""
    os.environ[LLVMPIPE_THREADS] = str(threads)
    threadpool_limits(limits=threads)


@contextmanager
def opencv_threads(threads: int) -> Iterator[None]:
    """OpenCV's pool at `threads` while the context lasts, then as it was: in the driver around its forks (the workers
    inherit it), or in a process of its own (a Ray worker)."""
    previous = cv2.getNumThreads()
    cv2.setNumThreads(threads)
    try:
        yield
    finally:
        cv2.setNumThreads(previous)
