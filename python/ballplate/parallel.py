"""The threads of the core's parallel work (maps, batches of points): rayon's pool, sized by the
environment variable ``RAYON_NUM_THREADS`` (default: one per core) until set here."""

from __future__ import annotations

from . import _checks, _core

#: The most threads :func:`set_num_threads` starts: starting 700 took a second on the project's
#: 2-core machine (issue 19: every request answered fast), 256 about a third of one.
MAX_THREADS = 256


def set_num_threads(threads: int) -> None:
    """Run the core's parallel work on ``threads`` threads from now on.

    Parameters
    ----------
    threads : int
        From 1 to ``MAX_THREADS``. Results do not depend on it, to the bit.
    """
    _core.set_num_threads(_checks.count(threads, "threads", maximum=MAX_THREADS))


def get_num_threads() -> int:
    """The threads the core's parallel work runs on.

    Returns
    -------
    int
        The size of the pool: the last :func:`set_num_threads`, else ``RAYON_NUM_THREADS``, else one
        per core.
    """
    return _core.get_num_threads()
