"""Training scripts (PPO, imitation, the communication sweep, the APF aims, learning curves), run
from a checkout as ``python -m baselines.<script>``, and the modules they share (``script_options``:
the option schema; ``ppo_options``, ``ppo_callbacks``: PPO's command line and training logs;
``checkpoints``: checkpoint files); they rank their policies with ``uav_info_env.benchmark``."""
