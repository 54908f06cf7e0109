"""``selftouch replay``: a video of what a trial learned, rebuilt from its saved results only.

The replay reads a trial through ``selftouch.experiments.results`` (a damaged or unfinished trial
is refused): the task from ``experiment.json``, the test targets and their saved final outcome from
``tests.csv``, the sensorimotor database at the final checkpoint from ``dataset.npz`` (its first
``database_size`` entries, by ``metrics.csv``). The command for each test taxel is the learner's
exploit rule: the stored command whose observation is nearest the target
(``Database.nearest_x``, the first entry on ties). The commands are executed anew with a seeded
noise generator (``--seed``): with execution noise the replay may touch other taxels than the saved
evaluation did, and the video says so. An iCub experiment's task is built from its config through
``TaskSpec(body="icub")`` and ``make_task`` (the ``icub`` extra; without it the one-line
``IcubModelsMissing`` message, exit 2) and drawn by ``simulation.icub_render.IcubView``.
Whole-body and toy-body experiments are refused.

This module reads results (``experiments``) and the saved database (``exploration.Database``, for
the nearest-observation rule) and hands plain commands to ``viewer.video``; its options are
``cli.replay``'s.
"""

from __future__ import annotations

import argparse
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:  # NumPy is imported where it is used: the parser imports this module
    import numpy as np

from selftouch import palette

__all__ = ["ReplayPlan", "replay_plan", "ReplayRefused", "replay_command"]

#: The saved final test's status of a test taxel -> its role in :mod:`selftouch.palette`.
_STATUS_ROLE = {"exact": "touched", "error": "activated", "unreached": "unreached"}
_STATUS_RGBA = {status: palette.RGBA[role] for status, role in _STATUS_ROLE.items()}
_OTHER_RGBA = palette.RGBA["idle"]
#: The legend under every frame.
_LEGEND = palette.legend_items(
    ("touched", "activated", "unreached", "idle", "goal"),
    {
        "touched": "saved: exact",
        "activated": "saved: another taxel",
        "unreached": "saved: unreached",
        "idle": "not a test taxel",
        "goal": "ring: the target",
    },
)


class ReplayRefused(Exception):
    """A trial cannot be replayed (the message is one line, naming the file or option)."""


@dataclass(frozen=True)
class ReplayPlan:
    """What to replay of one trial, read from its saved results.

    Args:
        experiment_dir: the experiment directory.
        trial: the trial index.
        config: the experiment config (``experiment.json``).
        iteration: the final checkpoint's iteration.
        repeats: tries per target in the saved evaluation.
        targets: ``(n,)`` test taxels.
        commands: ``(n, motor_dim)`` the exploit command (rad) for each target.
        saved: ``(n,)`` each target's saved final outcome: ``exact``, ``error`` or ``unreached``.
        saved_reached: ``(n,)`` the taxel the saved best try reached, -1 for none.
        saved_error_m: ``(n,)`` the saved best try's error (m), NaN where unreached.
        database_q: ``(size, motor_dim)`` the database's commands at the final checkpoint.
        database_taxel: ``(size,)`` the taxel each of them touched while learning.
    """

    experiment_dir: Path
    trial: int
    config: dict[str, Any]
    iteration: int
    repeats: int
    targets: np.ndarray
    commands: np.ndarray
    saved: np.ndarray
    saved_reached: np.ndarray
    saved_error_m: np.ndarray
    database_q: np.ndarray
    database_taxel: np.ndarray

    @property
    def name(self) -> str:
        """The experiment's name."""
        return self.experiment_dir.name


def _experiment_dir(results: Path, experiment: str | None) -> Path:
    """The experiment directory named by RESULTS and --experiment."""
    from selftouch.experiments import results as rf

    if not results.is_dir():
        raise ReplayRefused(f"RESULTS {str(results)!r} is not a directory.")
    if (results / rf.EXPERIMENT_FILE).exists() and experiment in (None, results.name):
        return results
    names = sorted(p.name for p in results.iterdir() if (p / rf.EXPERIMENT_FILE).exists())
    if not names:
        raise ReplayRefused(f"{results} holds no experiment (no */experiment.json).")
    if experiment is None:
        if len(names) > 1:
            raise ReplayRefused(
                f"{results} holds {len(names)} experiments; choose one with --experiment: "
                f"{', '.join(names)}."
            )
        return results / names[0]
    if experiment not in names:
        raise ReplayRefused(
            f"--experiment {experiment!r} is not in {results}; available: {', '.join(names)}."
        )
    return results / experiment


def _final_outcomes(tests: Any, iteration: int) -> tuple[np.ndarray, ...]:
    """Per target of the final checkpoint: taxel, reached and error of the best try, tries."""
    import numpy as np

    rows = tests[tests["iteration"] == iteration]
    targets, reached, errors, repeats = [], [], [], 0
    for target, group in rows.groupby("target", sort=False):
        error = group["error_m"].to_numpy(dtype=float)
        best = int(np.argmin(np.where(np.isnan(error), np.inf, error)))  # first on ties
        targets.append(int(target))
        reached.append(int(group["reached"].to_numpy()[best]))
        errors.append(float(error[best]))
        repeats = max(repeats, len(group))
    return np.array(targets), np.array(reached), np.array(errors), np.array(repeats)


def _replayable_config(directory: Path) -> dict[str, Any]:
    """The experiment's config; :class:`ReplayRefused` unless a one-part Nao or iCub experiment."""
    from selftouch.experiments import results as rf

    try:
        record = rf.read_experiment(directory)
    except rf.ResultsError as error:
        raise ReplayRefused(str(error)) from None
    config = dict(record["config"])
    if config.get("part") == "whole-body":
        raise ReplayRefused(
            f"{directory.name} is a whole-body experiment; replay handles one-part experiments "
            f"only (for now)."
        )
    if config.get("body", "nao") not in ("nao", "icub"):
        raise ReplayRefused(
            f"{directory.name} ran on the {config.get('body')!r} body, which has no 3-D model to "
            f"render; replay handles Nao and iCub experiments."
        )
    return config


def _complete_trial(directory: Path, trial: int) -> tuple[Path, Any, Any, Any]:
    """The trial's directory, metrics, tests and dataset; :class:`ReplayRefused` unless complete."""
    from selftouch.experiments import results as rf

    trial_path = rf.trial_dir(directory, trial)
    if not trial_path.is_dir():
        have = [str(rf.trial_index(p)) for p in rf.trial_dirs(directory)]
        raise ReplayRefused(
            f"--trial {trial}: {trial_path} does not exist (trials here: {', '.join(have) or 'none'})."
        )
    check = rf.verify_trial(trial_path)
    if not check.complete:
        raise ReplayRefused(
            f"cannot replay {check.describe()}; re-run the command that made it to redo it."
        )
    try:
        metrics = rf.read_metrics(trial_path)
        tests = rf.read_tests(trial_path)
        dataset = rf.read_dataset(trial_path)
    except rf.ResultsError as error:
        raise ReplayRefused(str(error)) from None
    if len(metrics) == 0:
        raise ReplayRefused(f"{trial_path} has no evaluation checkpoint in metrics.csv.")
    return trial_path, metrics, tests, dataset


def replay_plan(
    results: str | Path, *, experiment: str | None = None, trial: int = 0
) -> ReplayPlan:
    """Read what to replay of trial ``trial``; :class:`ReplayRefused` (one line) if it cannot be."""
    import numpy as np

    from selftouch.exploration import Database

    directory = _experiment_dir(Path(results), experiment)
    config = _replayable_config(directory)
    trial_path, metrics, tests, dataset = _complete_trial(directory, trial)
    final = metrics.iloc[-1]
    iteration, size = int(final["iteration"]), int(final["database_size"])
    q = np.asarray(dataset["q"], dtype=np.float64)
    x = np.asarray(dataset["x"], dtype=np.float64)
    taxel = np.asarray(dataset["taxel"], dtype=np.int64)
    if size == 0:
        raise ReplayRefused(
            f"{trial_path}: the database is empty at the final checkpoint (iteration "
            f"{iteration}): no touch was learned, nothing to replay."
        )
    if size > len(q) or not len(q) == len(x) == len(taxel):
        raise ReplayRefused(
            f"{trial_path}: dataset.npz holds {len(q)} entries, metrics.csv says {size}."
        )
    targets, reached, errors, repeats = _final_outcomes(tests, iteration)
    if len(targets) == 0:
        raise ReplayRefused(f"{trial_path}: tests.csv has no test at iteration {iteration}.")
    goals = (
        tests[(tests["iteration"] == iteration) & (tests["try"] == 0)]
        .set_index("target")
        .loc[targets, ["target_u", "target_v"]]
        .to_numpy(dtype=np.float64)
    )
    database = Database.from_arrays(q[:size], x[:size], taxel[:size])
    commands = database.q[database.nearest_x_batch(goals)].copy()
    saved = np.where(reached == targets, "exact", np.where(reached < 0, "unreached", "error"))
    return ReplayPlan(
        experiment_dir=directory,
        trial=trial,
        config=config,
        iteration=iteration,
        repeats=int(repeats),
        targets=targets,
        commands=commands,
        saved=saved,
        saved_reached=reached,
        saved_error_m=errors,
        database_q=q[:size].copy(),
        database_taxel=taxel[:size].copy(),
    )


def _task(plan: ReplayPlan, rng: np.random.Generator) -> Any:
    """The plan's self-touch task, built from its config, drawing noise from ``rng``."""
    from selftouch.simulation.task import make_nao_task

    c = plan.config
    if c.get("body") == "icub":
        return _icub_task(c, rng)
    return make_nao_task(
        hand=c["hand"],
        part=c["part"],
        resolution=c["resolution"],
        mode=c["mode"],
        projection=c.get("projection"),
        metric=c.get("metric", "euclidean"),
        goal_padding=float(c.get("goal_padding", 1.0)),
        collisions=c.get("collisions", "hand"),
        motor_noise=float(c["motor_noise"]),
        start_jitter=float(c.get("start_jitter", 0.0)),
        rng=rng,
    )


def _icub_task(config: dict[str, Any], rng: np.random.Generator) -> Any:
    """The iCub task of an experiment config (``IcubModelsMissing`` without the extra)."""
    import dataclasses

    from selftouch.simulation.factory import make_task
    from selftouch.simulation.spec import TaskSpec

    names = {f.name for f in dataclasses.fields(TaskSpec)}
    spec = TaskSpec.build("selftouch replay", **{k: v for k, v in config.items() if k in names})
    return make_task(spec, rng)


def _saved_text(plan: ReplayPlan, i: int) -> str:
    status = plan.saved[i]
    if status == "exact":
        return "exact"
    if status == "unreached":
        return "unreached"
    return f"taxel {plan.saved_reached[i]}, {100 * plan.saved_error_m[i]:.1f} cm off"


def _movements(plan: ReplayPlan, exploration: int) -> list[Any]:
    """The exploration touches (sped up), then one learned reach per test taxel."""
    import numpy as np

    from selftouch.viewer.video import ReplayMovement

    moves = []
    size = len(plan.database_q)
    if exploration > 0:
        picked = np.unique(np.linspace(0, size - 1, min(exploration, size)).round().astype(int))
        for i in picked:
            moves.append(
                ReplayMovement(
                    command=plan.database_q[i],
                    title=f"exploration x4: stored touch {i + 1}/{size} "
                    f"(taxel {plan.database_taxel[i]} while learning, ringed)",
                    target=int(plan.database_taxel[i]),
                    speed=4.0,
                    hold=0.2,
                )
            )
    for k, target in enumerate(plan.targets):
        moves.append(
            ReplayMovement(
                command=plan.commands[k],
                title=f"learned reach {k + 1}/{len(plan.targets)}: test taxel {target} "
                f"(ringed); saved final test: {_saved_text(plan, k)}",
                target=int(target),
            )
        )
    return moves


def _caption(plan: ReplayPlan, seed: int) -> str:
    noise = float(plan.config["motor_noise"])
    if noise > 0:
        new = (
            f"Replay: a new execution of the learned commands with new motor noise "
            f"({noise:g} rad, seed {seed}); it may differ from the saved outcome."
        )
    else:
        new = "Replay: a new execution of the learned commands (no motor noise: it should repeat "
        new += "the saved outcome)."
    return (
        f"{new} Test taxels by the saved final test (iteration {plan.iteration}, best of "
        f"{plan.repeats} tries). Rings: blue the target; the taxel touched now green if it is the "
        f"target, orange if another."
    )


def _colours(plan: ReplayPlan, n_taxels: int) -> np.ndarray:
    import numpy as np

    rgba = np.tile(_OTHER_RGBA, (n_taxels, 1))
    for target, status in zip(plan.targets, plan.saved, strict=True):
        rgba[target] = _STATUS_RGBA[str(status)]
    return rgba


def _error(message: str) -> int:
    print(f"selftouch replay: error: {message}", file=sys.stderr)
    return 2


def _note_version(plan: ReplayPlan) -> None:
    """A note on stderr when the trial ran with another task version than this selftouch's."""
    from selftouch.experiments.results import read_experiment
    from selftouch.experiments.variants import task_version

    current = task_version(plan.config.get("body", "nao"), plan.config["part"])
    version = read_experiment(plan.experiment_dir).get("task_version")
    if version not in (None, current):
        print(
            f"selftouch replay: note: {plan.name} ran with task version {version}, this "
            f"selftouch has {current}: the replay may behave differently.",
            file=sys.stderr,
        )


def _summary_line(plan: ReplayPlan, done: list[Any], out: Path, fps: int) -> str:
    """What the replay touched against the saved final test, in one line."""
    import numpy as np

    learned = done[len(done) - len(plan.targets) :]
    now = {"exact": 0, "error": 0, "unreached": 0}
    for moved in learned:
        if moved.touched is None:
            now["unreached"] += 1
        else:
            now["exact" if moved.touched == moved.movement.target else "error"] += 1
    saved = {s: int(np.sum(plan.saved == s)) for s in now}
    frames = sum(m.frames for m in done)
    return (
        f"{out}: {len(done)} movements, {frames} frames at {fps} fps; replay "
        f"{now['exact']} exact / {now['error']} with error / {now['unreached']} unreached "
        f"(saved final test: {saved['exact']} / {saved['error']} / {saved['unreached']})"
    )


def replay_command(args: argparse.Namespace) -> int:
    """``selftouch replay``: write the video of ``args``; the exit code."""
    import numpy as np

    from selftouch.robot.icub import IcubModelsMissing
    from selftouch.validation import ParameterError
    from selftouch.viewer.video import VideoConfig, replay_video

    out: Path = args.out
    if out.suffix.lower() not in (".gif", ".mp4") or out.is_dir():
        return _error(f"--out must be a .gif or .mp4 file; got {str(out)!r}.")
    if out.parent.exists() and not out.parent.is_dir():
        return _error(f"--out: {str(out.parent)!r} is not a directory.")
    try:
        plan = replay_plan(args.results, experiment=args.experiment, trial=args.trial)
    except ReplayRefused as refused:
        return _error(str(refused))
    try:
        _note_version(plan)  # the iCub's version names the installed icub-models
    except IcubModelsMissing as missing:
        return _error(str(missing))
    rng = np.random.default_rng(args.seed)
    try:
        task = _task(plan, rng)
        config = VideoConfig(
            width=args.width,
            height=args.height,
            fps=args.fps,
            caption=_caption(plan, args.seed),
            legend=tuple(_LEGEND),
        )
    except ParameterError as bad:
        return _error(str(bad))
    strategy = plan.config.get("strategy", "?")
    title = (
        f"{plan.name}, trial {plan.trial} ({strategy}): database at iteration {plan.iteration}, "
        f"{len(plan.database_q)} touches"
    )
    n_taxels = task.body.skin[task.part].n_taxels
    out.parent.mkdir(parents=True, exist_ok=True)
    try:
        done = replay_video(
            task,
            _movements(plan, args.exploration),
            out,
            rng=rng,
            config=config,
            title=title,
            colours=_colours(plan, n_taxels),
            enlarge=plan.targets.tolist() if len(plan.targets) < n_taxels else [],
            progress=_progress if sys.stderr.isatty() else None,
        )
    except ImportError as missing:
        return _error(str(missing))
    except ParameterError as bad:  # e.g. a frame too small for its text, an odd-sized MP4
        return _error(str(bad))
    except OSError as failed:
        return _error(f"cannot write --out {str(out)!r}: {failed}")
    print(_summary_line(plan, done, out, args.fps))
    return 0


def _progress(done: int, total: int) -> None:
    """A one-line progress count on a terminal."""
    end = "\n" if done == total else ""
    print(f"\rselftouch replay: movement {done}/{total}", end=end, file=sys.stderr, flush=True)
