"""Training scripts (PPO, imitation, the communication sweep, the APF aims, learning curves), run
from a checkout as ``python -m baselines.<script>``; they rank their policies with
``uav_info_env.benchmark``."""
