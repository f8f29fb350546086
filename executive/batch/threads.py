"""The threads a campaign's mission may start: the cores divided among the missions that run at once.

A campaign runs its missions side by side, one per worker process. The libraries a mission uses parallelise within
it as well, each with a thread per CPU by default: OpenBLAS's matrix products (the view planner's visibility tests;
numpy's and the one OpenCV bundles), Mesa's llvmpipe rasteriser (the cameras). Beside other workers those threads
compete for the same cores, and OpenBLAS's spin while they wait for work: two missions at once on the 2-core
machine spent a quarter more CPU so (docs/performance.md). A worker's libraries therefore get its share of the cores.
OpenCV's own thread pool is left as it is: resizing it in a forked worker whose driver had started it hangs (the
driver's pool's condition variables are destroyed in the child, where its threads are gone).
"""
from __future__ import annotations

import os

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
