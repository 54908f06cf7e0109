"""Deep-RL baselines on the self-touch env (Stable-Baselines3): presets and their training loop.

``pip install "selftouch[rl]"`` (Stable-Baselines3 and torch; install a CPU build of torch first
where the default is a CUDA one). An experiment whose ``strategy`` is a preset name
(:func:`method_names`: ``sac-her``, ``ppo``, ...) trains it and is evaluated like goal babbling
(``selftouch.experiments.rl_trial``); ``selftouch study rl`` compares them with goal babbling.
"""

from selftouch.rl.methods import METHODS, RLMethod, get_method, method_names
from selftouch.rl.training import Policy, RLMissingError, require_stable_baselines3, train

__all__ = [
    "METHODS",
    "Policy",
    "RLMethod",
    "RLMissingError",
    "get_method",
    "method_names",
    "require_stable_baselines3",
    "train",
]
