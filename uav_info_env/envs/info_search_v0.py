"""Versioned PettingZoo entry points (the ``<name>_v<N>`` convention): ``info_search_v0.env()``,
``info_search_v0.parallel_env()`` and ``info_search_v0.raw_env``. The version is bumped whenever
dynamics, observations or rewards change in a way that makes results incomparable."""

from .aec import env
from .parallel import parallel_env, raw_env

__all__ = ["env", "parallel_env", "raw_env"]
