"""Named experiments and studies: the paper's, beyond it, and the ablations that test its verdicts.

Every preset is plain data over :class:`~selftouch.experiments.config.ExperimentConfig` fields.
Study presets:

- ``paper``: right hand -> torso / head x low / high x the paper's six strategies (DO on low-res
  only: the paper ran none on high-res skin), 10 trials of 1000; ``paper-do-high`` adds DO there.
- ``beyond``: the left hand, and each hand touching the other wrist; ``all``: both.
- ``quick``: the paper's grid at 2 trials of 300 iterations (a look, not evidence: too few trials).
- ``noise``: RGB vs DGB 15x15 / 32x32 at EQUAL inverse-model noise (both 0.05 rad, both 0.1 x joint
  range), the four paper settings: separates the strategy from its exploration noise.
- ``motor-noise``: the paper's strategies under execution noise 0, 0.005, 0.01, 0.02 rad, torso and
  head low-res: how the verdicts depend on the body's repeatability.
- ``whole-body``: both hands discover every part, AMB vs random vs fixed module choice.
- ``collisions``: the paper's strategies with the original's collision rule (only the hands collide)
  vs every arm link colliding, torso and head low-res.
- ``do-noise``: DGB 32x32, DGB + DO and DGB 32x32 exploring with CMA-ES's initial step (0.2 rad),
  torso and head low-res: whether DO's gain at equal movements is its optimisation or its search
  width.
- ``sensitivity``: RGB, DGB 15x15 / 32x32 over a grid of inverse-model noises on the paper's four
  settings, each strategy's noise chosen on tuning seeds, then confirmed with RGB + DO and DGB + DO
  on fresh seeds (a two-stage study: :mod:`selftouch.experiments.sensitivity`).
- ``icub``: the paper's strategies without DO on the iCub's chest and left forearm
  (``selftouch[icub]``), each at the noise the sensitivity study chose on the Nao's low-res torso
  (:data:`ICUB_NOISE`), 10 trials of 1000 iterations.
- ``rl``: deep RL (SAC + HER, PPO; ``selftouch[rl]``) against goal babbling (DGB 32x32, RGB) at
  the same movement budget (``--budget``, default :data:`RL_BUDGET`), torso and head low-res, 5
  trials each, evaluated the same way.
"""

from __future__ import annotations

from typing import Any

from selftouch.experiments import sensitivity
from selftouch.experiments.config import (
    PAPER_STRATEGIES,
    RESOLUTIONS,
    ExperimentConfig,
)
from selftouch.experiments.study import StudyConfig
from selftouch.exploration.optimization import DirectOptimizationConfig
from selftouch.simulation.spec import ICUB_PARTS
from selftouch.validation import ParameterError, _suggest

__all__ = [
    "default_experiment",
    "experiment_preset",
    "experiment_preset_names",
    "study_preset",
    "study_preset_names",
    "MOTOR_NOISE_LEVELS",
    "NOISE_LEVELS",
    "WHOLE_BODY_STRATEGIES",
    "RL_STRATEGIES",
    "RL_BUDGET",
    "ICUB_NOISE",
    "ICUB_STRATEGIES",
]


def default_experiment(**changes: Any) -> ExperimentConfig:
    """The ``selftouch run`` default: DGB 32x32, right hand -> low-res torso, 10 trials, physical."""
    return ExperimentConfig(**changes)


def _paper_tasks() -> list[tuple[str, str, str]]:
    """(hand, part, resolution) of the paper: right hand -> torso / head, low / high resolution."""
    return [("right", part, res) for part in ("torso", "head") for res in RESOLUTIONS]


def _beyond_tasks() -> list[tuple[str, str, str]]:
    """Beyond the paper: the left hand on torso / head, and each hand on the other wrist."""
    tasks = [("left", part, res) for part in ("torso", "head") for res in RESOLUTIONS]
    tasks += [("right", "l_wrist", res) for res in RESOLUTIONS]
    tasks += [("left", "r_wrist", res) for res in RESOLUTIONS]
    return tasks


def _preset_table() -> dict[str, dict[str, Any]]:
    """Experiment presets as plain data: every (task x strategy) of the paper and beyond."""
    table: dict[str, dict[str, Any]] = {}
    for hand, part, res in _paper_tasks() + _beyond_tasks():
        for strategy in PAPER_STRATEGIES:
            fields = {"hand": hand, "part": part, "resolution": res, "strategy": strategy}
            table[f"{hand}-{part}-{res}__{strategy}"] = fields
    return table


_PRESETS = _preset_table()


def experiment_preset_names() -> tuple[str, ...]:
    """Names of the experiment presets, e.g. ``right-torso-low__dgb-32x32``."""
    return tuple(_PRESETS)


def experiment_preset(name: str, **changes: Any) -> ExperimentConfig:
    """The experiment preset ``name`` (10 trials, 1000 iterations), with ``changes`` applied."""
    if name not in _PRESETS:
        raise ParameterError(
            f"Unknown experiment preset {name!r}.{_suggest(name, list(_PRESETS))} "
            f"Available: {list(_PRESETS)}."
        )
    return ExperimentConfig(**{**_PRESETS[name], **changes})


#: Inverse-model noise levels of the ``noise`` study: (sigma, unit), equal for every strategy.
NOISE_LEVELS: tuple[tuple[float, str], ...] = ((0.05, "rad"), (0.1, "range_ratio"))
#: Execution noise levels (rad) of the ``motor-noise`` study.
MOTOR_NOISE_LEVELS: tuple[float, ...] = (0.0, 0.005, 0.01, 0.02)
_LOW_RES_TASKS = [("right", part, "low") for part in ("torso", "head")]
#: The modular strategies the ``whole-body`` study compares.
WHOLE_BODY_STRATEGIES: tuple[str, ...] = ("amb-dgb", "random-dgb", "fixed-dgb")


#: CMA-ES's initial step (rad) in direct optimization: the ``do-noise`` study's wide DGB noise.
DO_SIGMA0: float = DirectOptimizationConfig().sigma0

#: The ``rl`` study: the deep-RL presets, then the goal-babbling strategies they are measured against.
RL_STRATEGIES: tuple[str, ...] = ("sac-her", "ppo", "dgb-32x32", "rgb")
#: Default movement budget per trial of the ``rl`` study (``--budget`` sets another).
RL_BUDGET = 5000

#: The ``icub`` study's strategies: the paper's without direct optimization.
ICUB_STRATEGIES: tuple[str, ...] = ("rmb", "rgb", "dgb-15x15", "dgb-32x32")
#: The ``icub`` study's inverse-model noise per strategy: the sensitivity study's choice on the
#: Nao's low-res torso (``selftouch study sensitivity``, 4 tuning trials per grid point; README,
#: "Each strategy at its best"), carried over to the iCub. RMB has no inverse model.
ICUB_NOISE: dict[str, tuple[float, str]] = {
    "rgb": (0.4, "rad"),
    "dgb-15x15": (0.1, "range_ratio"),
    "dgb-32x32": (0.2, "rad"),
}

#: Strategies the paper ran with direct optimization: on low-res skin only.
_DO_STRATEGIES = ("rgb-do", "dgb-do")


def _icub_noise(strategy: str) -> dict[str, Any]:
    if strategy not in ICUB_NOISE:
        return {}
    sigma, unit = ICUB_NOISE[strategy]
    return {"inverse_sigma": sigma, "inverse_sigma_unit": unit}


def _grid(
    tasks: list[tuple[str, str, str]],
    strategies: tuple[str, ...] = PAPER_STRATEGIES,
    variants: tuple[dict[str, Any], ...] = ({},),
    *,
    do_on_high_res: bool = False,
) -> list[dict[str, Any]]:
    """Experiment field tables: every task x strategy x variant, in that order.

    The paper ran no DO on high-res skin, so DO strategies are left out there unless asked for.
    """
    return [
        {"hand": hand, "part": part, "resolution": res, "strategy": strategy, **variant}
        for hand, part, res in tasks
        for strategy in strategies
        if do_on_high_res or res == "low" or strategy not in _DO_STRATEGIES
        for variant in variants
    ]


_STUDIES: dict[str, tuple[str, list[dict[str, Any]]]] = {
    "paper": (
        "The paper's full study: right hand -> torso / head x low / high x the paper's "
        "strategies (DO on low-res only, as the paper), 10 trials of 1000 iterations.",
        _grid(_paper_tasks()),
    ),
    "paper-do-high": (
        "DO on high-res skin, which the paper did not run: RGB+DO and DGB+DO, torso and head.",
        _grid([t for t in _paper_tasks() if t[2] == "high"], _DO_STRATEGIES, do_on_high_res=True),
    ),
    "beyond": (
        "Beyond the paper: the left hand, and each hand touching the other wrist.",
        _grid(_beyond_tasks()),
    ),
    "all": ("paper + beyond.", _grid(_paper_tasks() + _beyond_tasks())),
    "quick": (
        "A quick look at the paper's study: 2 trials of 300 iterations, eval every 100 "
        "(too few trials for verdicts).",
        [{**e, "n_trials": 2, "n_iterations": 300} for e in _grid(_paper_tasks())],
    ),
    "noise": (
        "Ablation: RGB vs DGB 15x15 / 32x32 at equal inverse-model noise (0.05 rad; 0.1 x joint "
        "range), the four paper settings.",
        _grid(
            _paper_tasks(),
            ("rgb", "dgb-15x15", "dgb-32x32"),
            tuple({"inverse_sigma": s, "inverse_sigma_unit": u} for s, u in NOISE_LEVELS),
        ),
    ),
    "motor-noise": (
        "Ablation: the paper's strategies under execution noise 0, 0.005, 0.01, 0.02 rad, "
        "torso and head low-res.",
        _grid(_LOW_RES_TASKS, variants=tuple({"motor_noise": m} for m in MOTOR_NOISE_LEVELS)),
    ),
    "whole-body": (
        "Beyond the paper: both hands and the neck discover every skin part; modular curiosity "
        "(AMB: learning-progress module choice) vs random module choice vs one module at a time, "
        "10 trials of 6000 iterations (1000 per module) on low-res skin.",
        [
            {"part": "whole-body", "strategy": s, "n_iterations": 6000, "eval_every": 500}
            for s in WHOLE_BODY_STRATEGIES
        ],
    ),
    "collisions": (
        "Ablation: the original's collision rule (only the hands collide) vs every arm link, "
        "torso and head low-res.",
        _grid(_LOW_RES_TASKS, variants=({"collisions": "hand"}, {"collisions": "all"})),
    ),
    "do-noise": (
        "Ablation: DGB + DO against DGB 32x32 at its own noise (0.05 rad) and at CMA-ES's initial "
        "step (0.2 rad), torso and head low-res, 10 trials: is DO's gain its optimisation or its "
        "wider search?",
        _grid(_LOW_RES_TASKS, ("dgb-32x32", "dgb-do"))
        + _grid(
            _LOW_RES_TASKS,
            ("dgb-32x32",),
            ({"inverse_sigma": DO_SIGMA0, "inverse_sigma_unit": "rad"},),
        ),
    ),
    "icub": (
        "A second humanoid: the paper's strategies (RMB, RGB, DGB 15x15 / 32x32) on the iCub's "
        "chest and left forearm (its right hand; needs selftouch[icub]) at the noise the "
        "sensitivity study chose on the Nao's low-res torso (RGB 0.4 rad, DGB 15x15 0.1 x joint "
        "range, DGB 32x32 0.2 rad), 10 trials of 1000 iterations, physical mode.",
        [
            {"body": "icub", "part": part, "strategy": strategy, **_icub_noise(strategy)}
            for part in ICUB_PARTS
            for strategy in ICUB_STRATEGIES
        ],
    ),
    sensitivity.NAME: (sensitivity.describe_grid(), sensitivity.tuning_entries()),
    "rl": (
        f"Beyond the paper: deep RL (SAC + HER, PPO; needs selftouch[rl]) against goal babbling "
        f"(DGB 32x32, RGB) at equal movements on the body, torso and head low-res, 5 trials of "
        f"{RL_BUDGET} movements (--budget N), evaluated every fifth of the budget.",
        [
            {**e, "n_trials": 5, "n_iterations": RL_BUDGET, "eval_every": RL_BUDGET // 5}
            for e in _grid(_LOW_RES_TASKS, RL_STRATEGIES)
        ],
    ),
}


#: Studies evaluated every 1/k of their budget: a new ``n_iterations`` moves ``eval_every`` with it.
_EVAL_FRACTIONS = {"rl": 5}


def study_preset_names() -> dict[str, str]:
    """Study preset names and their one-line descriptions."""
    return {name: spec[0] for name, spec in _STUDIES.items()}


def study_preset(name: str, **changes: Any) -> StudyConfig:
    """The study preset ``name`` (e.g. ``paper``) with ``changes`` applied to every experiment."""
    if name not in _STUDIES:
        raise ParameterError(
            f"Unknown study preset {name!r}.{_suggest(name, list(_STUDIES))} "
            f"Available: {list(_STUDIES)}."
        )
    if name == sensitivity.NAME:
        return sensitivity.tuning_study(**changes)
    _, entries = _STUDIES[name]
    fraction = _EVAL_FRACTIONS.get(name)
    if fraction and "n_iterations" in changes and "eval_every" not in changes:
        changes = {**changes, "eval_every": max(1, int(changes["n_iterations"]) // fraction)}
    experiments = tuple(ExperimentConfig(**{**entry, **changes}) for entry in entries)
    return StudyConfig(name=name, experiments=experiments)
