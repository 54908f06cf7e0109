"""One whole-body trial: a modular agent explores every (hand, part) module; evaluation per module.

:func:`run_whole_body_trial` is a pure function of ``(config, trial)``: trial ``i`` uses
``SeedSequence(config.seed).spawn(config.n_trials)[i]``, spawned in this fixed order into the
agent's generator, the body's execution-noise generator during exploration and the body's
execution-noise generator during evaluation. Evaluating therefore never changes the learning
trajectory. It writes nothing: it returns a :class:`WholeBodyResult`.

At every checkpoint, every module is evaluated like a single-goal-space experiment
(:func:`selftouch.experiments.evaluation.evaluate` on a
:class:`~selftouch.exploration.modular.ModuleEnvironment` view): each of the module's test taxels
is reached ``eval_repeats`` times with the module's exploit inverse model (nearest neighbour in the
shared memory of the hand and part, no exploration noise). No goal grid (``grid_*`` columns NaN /
-1). Per module, ``touches`` / ``cumulative_touches`` count the movements of the module's hand that
touched the module's part (since the last checkpoint / in all), whichever module chose them;
``movements`` counts every movement of the agent (one per iteration). The iterations spent on a
module are in the choices table (one row per iteration). Module names are ``<hand>-<part>``.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import Any

import numpy as np
import pandas as pd

from selftouch.experiments import strategies
from selftouch.experiments.config import ExperimentConfig
from selftouch.experiments.evaluation import evaluate
from selftouch.experiments.recording import (
    CountingEnvironment,
    ProgressBatch,
    ProgressFn,
    tests_frame,
    trial_facts,
)
from selftouch.experiments.results import (
    METRICS_COLUMNS,
    MODULE_TESTS_COLUMNS,
    MODULES_COLUMNS,
    TESTS_COLUMNS,
    csv_bytes,
    npz_bytes,
)
from selftouch.experiments.results import MODULE_TAXELS_COLUMNS as MODULE_TAXELS_FILE_COLUMNS
from selftouch.exploration.modular import ModularAgent, ModuleEnvironment
from selftouch.simulation.factory import make_task
from selftouch.simulation.spec import WHOLE_BODY, Body, Collisions, Mode, Resolution, TaskSpec
from selftouch.validation import (
    Forward,
    Interval,
    Options,
    ParameterError,
    flat,
    flat_init,
    param,
    validate_fields,
)

__all__ = [
    "WholeBodyConfig",
    "WholeBodyResult",
    "MODULE_METRICS_COLUMNS",
    "MODULE_TAXELS_COLUMNS",
    "whole_body_seed",
    "make_modular_environment",
    "run_whole_body_trial",
    "WholeBodyTrialResult",
    "run_whole_body_experiment",
    "whole_body_totals",
]


#: Columns of the per-module metrics (``modules.csv``): ``module``, then ``METRICS_COLUMNS``.
MODULE_METRICS_COLUMNS: tuple[str, ...] = MODULES_COLUMNS
#: Columns of the modules' taxel tables (one row per module and taxel).
MODULE_TAXELS_COLUMNS: tuple[str, ...] = MODULE_TAXELS_FILE_COLUMNS


def _strategies() -> tuple[str, ...]:
    return strategies.names("modular")


@dataclass(frozen=True, kw_only=True, init=False)
class WholeBodyConfig:
    """A whole-body experiment: both hands x every part they can touch, one modular strategy.

    Field names are those of :class:`~selftouch.experiments.config.ExperimentConfig` where they
    mean the same thing.
    """

    task: TaskSpec = flat(
        TaskSpec,
        factory=lambda: TaskSpec(part=WHOLE_BODY),
        doc="The body task (part 'whole-body'; flat: body, resolution, mode, ...).",
    )
    """The body task, part ``"whole-body"``: ``body`` is ``"nao"`` (both arms and the head in
    MuJoCo) or ``"toy"`` (two planar toy arms, two bands each: for fast tests; it ignores
    ``mode``, ``collisions``, ``start_jitter`` and ``neck``); ``neck``: whether a hand's command
    includes the two neck joints (else the head holds still). ``hand`` and ``projection`` are
    unused, and so (as before) are ``metric`` and ``goal_padding``."""
    strategy: str = param("amb-dgb", constraint=Options(_strategies()), doc="Modular strategy.")
    """Registered modular strategy (``selftouch.exploration.modular_strategy_names()``)."""
    n_trials: int = param(10, constraint=Interval(int, 1, 10_000), doc="Number of trials.")
    """Number of independent trials."""
    n_iterations: int = param(
        6000, constraint=Interval(int, 1, 10_000_000), doc="Iterations per trial (all modules)."
    )
    """Exploration iterations per trial, over all modules (bootstraps included): the default is
    1000 per module on average, the paper's single-part budget."""
    eval_every: int = param(
        500, constraint=Interval(int, 1, 10_000_000), doc="Evaluate every this many iterations."
    )
    """Evaluate every module every this many iterations (and always after the last one)."""
    eval_repeats: int = param(
        2, constraint=Interval(int, 1, 20), doc="Tries per test taxel at each evaluation."
    )
    """Tries per test taxel at each evaluation, each with the body's execution noise."""
    seed: int = param(0, constraint=Interval(int, 0, None), doc="Root seed of the trials.")
    """Root seed (entropy of ``numpy.random.SeedSequence``) of the trials."""

    body = Forward[Body]("task")
    resolution = Forward[Resolution]("task")
    mode = Forward[Mode]("task")
    collisions = Forward[Collisions]("task")
    motor_noise = Forward[float]("task")
    start_jitter = Forward[float]("task")
    neck = Forward[bool]("task")

    def __init__(self, **values: Any) -> None:
        """Build from field values; the task's fields may be given flat (``body="toy"``)."""
        flat_init(self, values)
        self.__post_init__()

    def __post_init__(self) -> None:
        validate_fields(self)
        if not self.task.whole_body:
            raise ParameterError(
                f"The 'part' parameter of WholeBodyConfig must be {WHOLE_BODY!r}. "
                f"Got {self.task.part!r} instead."
            )
        if self.eval_every > self.n_iterations:
            raise ParameterError(
                f"The 'eval_every' parameter of WholeBodyConfig must be at most n_iterations "
                f"({self.n_iterations}). Got {self.eval_every!r} instead."
            )

    @classmethod
    def of(cls, experiment: ExperimentConfig) -> WholeBodyConfig:
        """The whole-body config of a whole-body experiment (its task, strategy, budget, seed)."""
        names = ("strategy", "n_trials", "n_iterations", "eval_every", "eval_repeats", "seed")
        return cls(task=experiment.task, **{name: getattr(experiment, name) for name in names})

    @property
    def checkpoints(self) -> tuple[int, ...]:
        """Iterations after which the agent is evaluated: every ``eval_every``, and the last one."""
        points = list(range(self.eval_every, self.n_iterations + 1, self.eval_every))
        if not points or points[-1] != self.n_iterations:
            points.append(self.n_iterations)
        return tuple(points)


@dataclass(frozen=True, eq=False)
class WholeBodyResult:
    """Everything one whole-body trial produced, in memory.

    Args:
        config: the experiment config.
        trial: the trial index.
        metrics: one row per checkpoint and module, columns :data:`MODULE_METRICS_COLUMNS`.
        tests: one row per checkpoint, module, test target and try, ``results.MODULE_TESTS_COLUMNS``.
        choices: one row per iteration: ``iteration``, ``module``, ``phase``, ``goal_u``,
            ``goal_v`` (NaN for bootstrap moves), ``progress`` (AMB progress of the goal, NaN if
            none), ``touch_<part>`` (the taxel the movement touched on each part, -1 for none),
            ``interest_<module>`` (each module's AMB interest after the iteration).
        datasets: per module name, the shared memory of its hand and part: ``q (n, motor_dim)``,
            ``x (n, 2)``, ``taxel (n,)`` (modules of one hand and part hold the same data).
        interest: per module name with a grid interest model: ``iterations``, ``maps``, ``low``,
            ``high`` (as ``interest.npz``).
        taxels: the modules' taxel tables, columns :data:`MODULE_TAXELS_COLUMNS`.
        info: trial facts (timings, movements, versions).
    """

    config: WholeBodyConfig
    trial: int
    metrics: pd.DataFrame
    tests: pd.DataFrame
    choices: pd.DataFrame
    datasets: dict[str, dict[str, np.ndarray]]
    interest: dict[str, dict[str, np.ndarray]]
    taxels: pd.DataFrame
    info: dict[str, Any]

    @property
    def tables(self) -> dict[str, pd.DataFrame]:
        """The trial's CSV tables by ``results.TRIAL_FILES`` role (``TrialResult.tables``)."""
        return {"modules": self.metrics, "module_tests": self.tests, "choices": self.choices}


def whole_body_seed(config: WholeBodyConfig, trial: int) -> np.random.SeedSequence:
    """The seed of trial ``trial``: ``SeedSequence(config.seed).spawn(config.n_trials)[trial]``."""
    if not 0 <= trial < config.n_trials:
        raise IndexError(f"Trial index {trial} out of range [0, {config.n_trials}).")
    return np.random.SeedSequence(config.seed).spawn(config.n_trials)[trial]


def make_modular_environment(config: WholeBodyConfig, *, rng: np.random.Generator) -> Any:
    """The modular body of ``config`` (whole-body Nao, or two toy arms with two bands each)."""
    return make_task(config.task, rng)


def run_whole_body_trial(
    config: WholeBodyConfig, trial: int, *, progress: ProgressFn | None = None
) -> WholeBodyResult:
    """Run trial ``trial`` of ``config`` in memory: a pure function of (config, trial)."""
    start = time.perf_counter()
    agent_seed, env_seed, eval_seed = whole_body_seed(config, trial).spawn(3)
    env = make_modular_environment(config, rng=np.random.default_rng(env_seed))
    strategy = strategies.modular(config.strategy)
    agent = ModularAgent(
        env, strategy, rng=np.random.default_rng(agent_seed), n_iterations=config.n_iterations
    )
    eval_rng = np.random.default_rng(eval_seed)
    eval_body = env.with_rng(eval_rng)
    log = _Log(agent, config.n_iterations)
    views = [CountingEnvironment(ModuleEnvironment(eval_body, m)) for m in log.modules]
    checkpoints = set(config.checkpoints)
    batch = ProgressBatch(progress, config.n_iterations)
    for i in range(config.n_iterations):
        log.step(i, agent.step())
        if i + 1 in checkpoints:
            log.checkpoint(i + 1, views, eval_rng, config.eval_repeats)
        batch.step(i + 1)
    modules = log.modules
    info = {
        **trial_facts(
            start=start,
            eval_seconds=log.eval_seconds,
            movements=int(agent.movements),
            eval_movements=int(sum(v.movements for v in views)),
            env=env,
        ),
        "touches": {m.name: int(c) for m, c in zip(modules, log.cumulative, strict=True)},
        "chosen": {m.name: int(c) for m, c in zip(modules, log.counts, strict=True)},
        "modules": [m.name for m in modules],
        "strategy": strategy.name,
    }
    return WholeBodyResult(
        config=config,
        trial=trial,
        metrics=pd.DataFrame(log.rows, columns=list(MODULE_METRICS_COLUMNS)),
        tests=pd.concat(log.tests, ignore_index=True)
        if log.tests
        else pd.DataFrame(columns=list(MODULE_TESTS_COLUMNS)),
        choices=log.choices(),
        datasets=log.datasets(),
        interest=log.interest(env),
        taxels=module_taxels(env, modules),
        info=info,
    )


class _Log:
    """What a whole-body trial records as it goes: every iteration's choice, every evaluation."""

    def __init__(self, agent: Any, n: int) -> None:
        self.agent = agent
        modules = self.modules = agent.modules
        self.parts = sorted({m.part for m in modules}, key=[m.part for m in modules].index)
        self.chosen = np.zeros(n, dtype=np.int64)
        self.phase = np.zeros(n, dtype=bool)
        self.goals = np.full((n, 2), np.nan)
        self.progresses = np.full(n, np.nan)
        self.touched = np.full((n, len(self.parts)), -1, dtype=np.int64)
        self.interests = np.zeros((n, len(modules)))
        self.counts = np.zeros(len(modules), dtype=np.int64)
        self.interval = np.zeros(len(modules), dtype=np.int64)
        self.cumulative = np.zeros(len(modules), dtype=np.int64)
        self.own = [[k for k, o in enumerate(modules) if o.hand == m.hand] for m in modules]
        self.part_index = {p: j for j, p in enumerate(self.parts)}
        self.rows: list[dict[str, Any]] = []
        self.tests: list[pd.DataFrame] = []
        self.maps: dict[str, tuple[list[int], list[np.ndarray]]] = {}
        self.eval_seconds = 0.0

    def step(self, i: int, record: Any) -> None:
        """Iteration ``i`` (0-based) done: its module, phase, goal, progress and touches."""
        k = record.module
        self.chosen[i] = k
        self.counts[k] += 1
        self.phase[i] = record.phase == "explore"
        if record.goal is not None:
            self.goals[i] = record.goal[:2]
        if record.progress is not None:
            self.progresses[i] = record.progress
        for part, touch in record.touches.items():
            self.touched[i, self.part_index[part]] = touch.taxel
            for j in self.own[k]:
                if self.modules[j].part == part:
                    self.interval[j] += 1
                    self.cumulative[j] += 1
        self.interests[i] = self.agent.interests()

    def checkpoint(
        self, iteration: int, views: list[Any], rng: np.random.Generator, repeats: int
    ) -> None:
        """Evaluate every module after ``iteration`` iterations; keep its interest map."""
        agent = self.agent
        t0 = time.perf_counter()
        for j, module in enumerate(self.modules):
            view = views[j]
            checkpoint = evaluate(
                agent.learner(j),
                view,
                iteration=iteration,
                movements=int(agent.movements),
                touches=int(self.interval[j]),
                cumulative_touches=int(self.cumulative[j]),
                grid_size=0,
                grid_tries=1,
                grid_retry_sigma=0.0,
                rng=rng,
                repeats=repeats,
            )
            self.rows.append({"module": module.name, **checkpoint.row()})
            frame = tests_frame(iteration, checkpoint.test, view.observation_space.taxels)
            self.tests.append(frame.assign(module=module.name)[list(MODULE_TESTS_COLUMNS)])
            imap = agent.interest_model(j).interest_map()
            if imap is not None:
                its, ms = self.maps.setdefault(module.name, ([], []))
                its.append(iteration)
                ms.append(np.asarray(imap, dtype=np.float64))
        self.interval[:] = 0
        self.eval_seconds += time.perf_counter() - t0

    def choices(self) -> pd.DataFrame:
        """The choices table: one row per iteration."""
        names = [m.name for m in self.modules]
        return pd.DataFrame(
            {
                "iteration": np.arange(1, len(self.chosen) + 1, dtype=np.int64),
                "module": np.array(names, dtype=object)[self.chosen],
                "phase": np.where(self.phase, "explore", "bootstrap"),
                "goal_u": self.goals[:, 0],
                "goal_v": self.goals[:, 1],
                "progress": self.progresses,
                **{f"touch_{p}": self.touched[:, j] for j, p in enumerate(self.parts)},
                **{f"interest_{name}": self.interests[:, j] for j, name in enumerate(names)},
            }
        )

    def datasets(self) -> dict[str, dict[str, np.ndarray]]:
        """Per module, the shared memory of its hand and part."""
        datasets = {}
        for j, module in enumerate(self.modules):
            database = self.agent.database(j)
            arrays = database.to_arrays()
            datasets[module.name] = {
                "q": arrays["q"].reshape(-1, database.motor_dim),
                "x": arrays["x"].reshape(-1, database.obs_dim),
                "taxel": arrays["taxel"].reshape(-1),
            }
        return datasets

    def interest(self, env: Any) -> dict[str, dict[str, np.ndarray]]:
        """Per module with a grid interest model, its maps at every checkpoint."""
        names = [m.name for m in self.modules]
        return {
            name: {
                "iterations": np.asarray(its, dtype=np.int64),
                "maps": np.stack(ms),
                "low": np.asarray(env.observation_space(self.modules[names.index(name)]).low),
                "high": np.asarray(env.observation_space(self.modules[names.index(name)]).high),
            }
            for name, (its, ms) in self.maps.items()
        }


def module_taxels(env: Any, modules: Any) -> pd.DataFrame:
    """The taxel table of every module: position ``(u, v)`` in its goal space (m), test flag."""
    frames = []
    for module in modules:
        space = env.observation_space(module)
        test = np.zeros(space.n_taxels, dtype=bool)
        test[list(space.test_taxels)] = True
        frames.append(
            pd.DataFrame(
                {
                    "module": module.name,
                    "taxel": np.arange(space.n_taxels, dtype=np.int64),
                    "u": space.taxels[:, 0],
                    "v": space.taxels[:, 1],
                    "is_test": test,
                }
            )
        )
    return pd.concat(frames, ignore_index=True)[list(MODULE_TAXELS_COLUMNS)]


@dataclass(frozen=True, eq=False)
class WholeBodyTrialResult:
    """A whole-body trial of an experiment: its modules (:class:`WholeBodyResult`) and its files.

    Its files are the modules' tables (``modules.csv``, ``module_tests.csv``, ``choices.csv``) and,
    for the readers of single-part files, ``metrics.csv`` with every module's targets together
    (:func:`whole_body_totals`), an empty ``tests.csv`` and ``dataset.npz`` with every module's
    memory one after the other (``module``: its index).

    Args:
        config: the experiment config; trial: the trial index; modules: the modules' result.
    """

    config: ExperimentConfig
    trial: int
    modules: WholeBodyResult

    @property
    def info(self) -> dict[str, Any]:
        """Trial facts for ``meta.json``: touches and memory summed over the modules."""
        info = dict(self.modules.info)
        info["touches"] = int(sum(info["touches"].values()))
        info["database_size"] = sum(len(d["taxel"]) for d in self.modules.datasets.values())
        return info

    def dataset(self) -> dict[str, np.ndarray]:
        """``dataset.npz``: every module's memory in turn, the goal and touches of every step."""
        datasets, choices = self.modules.datasets, self.modules.choices
        names = list(datasets)
        return {
            "q": np.concatenate([datasets[m]["q"] for m in names]),
            "x": np.concatenate([datasets[m]["x"] for m in names]),
            "taxel": np.concatenate([datasets[m]["taxel"] for m in names]).astype(np.int64),
            "module": np.concatenate(
                [np.full(len(datasets[m]["taxel"]), i, dtype=np.int64) for i, m in enumerate(names)]
            ),
            "goals": choices[["goal_u", "goal_v"]].to_numpy(dtype=np.float64),
            "step_touches": (choices.filter(like="touch_") >= 0).sum(axis=1).to_numpy(np.int64),
            "step_movements": np.ones(len(choices), dtype=np.int64),
        }

    def files(self) -> dict[str, bytes]:
        """The trial's data files by ``results.TRIAL_FILES`` role (all but config and meta)."""
        return {
            "metrics": csv_bytes(whole_body_totals(self.modules.metrics)),
            "tests": csv_bytes(pd.DataFrame(columns=list(TESTS_COLUMNS))),
            "dataset": npz_bytes(self.dataset()),
            **{role: csv_bytes(table) for role, table in self.modules.tables.items()},
        }


def run_whole_body_experiment(
    config: ExperimentConfig, trial: int, *, progress: ProgressFn | None = None
) -> WholeBodyTrialResult:
    """Run trial ``trial`` of a whole-body experiment (:func:`run_whole_body_trial` on its config)."""
    result = run_whole_body_trial(WholeBodyConfig.of(config), trial, progress=progress)
    return WholeBodyTrialResult(config=config, trial=trial, modules=result)


def whole_body_totals(modules: pd.DataFrame) -> pd.DataFrame:
    """``metrics.csv`` of a whole-body trial: per checkpoint, every module's targets together.

    Counts are summed; rates and errors are averaged over what they are rates of (MRE over the
    reached targets, the error of all tries over the touching tries, rates over all tries).
    """
    rows = []
    for iteration, group in modules.groupby("iteration", sort=True):
        reached = group["n_targets"] - group["unreached"]
        tries = group["n_targets"] * group["eval_repeats"]
        touching = group["touch_rate"] * tries

        def weighted(column: str, weights: pd.Series, group: pd.DataFrame = group) -> float:
            values = group[column].to_numpy(dtype=np.float64)
            w = weights.to_numpy(dtype=np.float64)
            keep = np.isfinite(values) & (w > 0)
            return float(np.average(values[keep], weights=w[keep])) if keep.any() else np.nan

        rows.append(
            {
                "iteration": int(iteration),
                "movements": int(group["movements"].max()),
                "touches": int(group["touches"].sum()),
                "cumulative_touches": int(group["cumulative_touches"].sum()),
                "mre_cm": weighted("mre_cm", reached),
                "mre_all_cm": weighted("mre_all_cm", touching),
                "reached_exact": int(group["reached_exact"].sum()),
                "reached_error": int(group["reached_error"].sum()),
                "unreached": int(group["unreached"].sum()),
                "n_targets": int(group["n_targets"].sum()),
                "eval_repeats": int(group["eval_repeats"].max()),
                "exact_rate": weighted("exact_rate", tries),
                "touch_rate": weighted("touch_rate", tries),
                "coverage_error_cm": weighted("coverage_error_cm", group["n_targets"]),
                "grid_mre_cm": np.nan,
                "grid_unreached": -1,
                "database_size": int(group["database_size"].sum()),
            }
        )
    return pd.DataFrame(rows, columns=list(METRICS_COLUMNS))
