"""The environments: the PettingZoo ParallelEnv (``parallel``) and its AEC form (``aec``), the
Gymnasium single-agent env (``gym_env``), the native vector envs (``vector``), the versioned
entry module (``info_search_v0``) and argument resolution (``env_args``).

Layering: may import ``_core``, ``layout``, ``scenario``, ``render`` (frames and the window) and
``policies`` (scripted teammates); never ``train``.
"""
