"""Training stacks: SB3's VecEnvs over the batch engine (``sb3``, ``sb3_mixture``), RLlib's
multi-agent env and runner (``rllib``) and the networks they share (``nets``: the entity encoder,
the centralised critic; ``normalize``: their observation normaliser). TorchRL needs no adapter
(its PettingZoo wrapper takes the env).

Layering: the top layer; may import everything else in the package, and nothing imports it
(import a module here explicitly: it pulls in torch, SB3 or ray).
"""
