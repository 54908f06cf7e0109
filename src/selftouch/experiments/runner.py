"""Running a study: the trials still to do, on local processes or Dask, with progress.

:func:`run_study` takes the results directory's lock, prepares it (``storage.prepare_study_dir``),
checks every trial against its checksums, redoes the damaged and unfinished ones (one line each
says which and why) and writes each result as it arrives, so a run killed at any moment loses at
most the trials in progress and re-running the same command resumes it.

Progress: in a terminal, one bar for the study (iterations of the trials still to run); when the
output is not a terminal (a log file, a cluster job), a plain line every ``log_every`` seconds and
one per finished trial.
"""

from __future__ import annotations

import sys
import time
from pathlib import Path
from typing import IO

from selftouch.experiments import sensitivity
from selftouch.experiments.config import ExperimentConfig
from selftouch.experiments.lock import results_lock
from selftouch.experiments.parallel import DaskScheduler, connect, iter_trials
from selftouch.experiments.recording import TrialRecord
from selftouch.experiments.results import trial_dir
from selftouch.experiments.storage import default_results_dir, prepare_study_dir, study_trials
from selftouch.experiments.storage import write_trial as _write_trial
from selftouch.experiments.study import StudyConfig
from selftouch.rl import require_stable_baselines3

__all__ = ["run_study", "run_experiment", "Progress"]


class Progress:
    """Study progress: a tqdm bar on a terminal, plain periodic lines elsewhere.

    Args:
        trials_total: trials in the study; trials_done: already complete.
        iterations_total: iterations of the trials still to run.
        stream: where to write (default stderr); enabled: False for silence.
        log_every: seconds between plain lines when ``stream`` is not a terminal.
    """

    def __init__(
        self,
        *,
        trials_total: int,
        trials_done: int,
        iterations_total: int,
        stream: IO[str] | None = None,
        enabled: bool = True,
        log_every: float = 30.0,
    ) -> None:
        self.stream = stream if stream is not None else sys.stderr
        self.enabled = enabled
        self.trials_total = trials_total
        self.trials_done = trials_done
        self.iterations_total = max(iterations_total, 1)
        self.iterations_done = 0
        self.log_every = log_every
        self._start = time.monotonic()
        self._last_line = self._start
        self._bar = None
        if enabled and _is_tty(self.stream):
            from tqdm.auto import tqdm

            self._bar = tqdm(
                total=iterations_total,
                desc=f"trials {trials_done}/{trials_total}",
                unit="it",
                file=self.stream,
                dynamic_ncols=True,
            )

    def note(self, text: str) -> None:
        """Print one line (above the bar on a terminal)."""
        if not self.enabled:
            return
        if self._bar is not None:
            self._bar.write(text, file=self.stream)
        else:
            print(text, file=self.stream, flush=True)

    def iterations(self, n: int) -> None:
        """``n`` more iterations done."""
        self.iterations_done += n
        if self._bar is not None:
            self._bar.update(n)
        elif self.enabled and time.monotonic() - self._last_line >= self.log_every:
            self._line()

    def trial_done(self, result: TrialRecord) -> None:
        """One more trial finished and written."""
        self.trials_done += 1
        if self._bar is not None:
            self._bar.set_description_str(
                f"trials {self.trials_done}/{self.trials_total}", refresh=True
            )
        elif self.enabled:
            self._line(f"finished {result.config.name} trial {result.trial}")

    def _line(self, what: str = "") -> None:
        elapsed = time.monotonic() - self._start
        share = min(self.iterations_done / self.iterations_total, 1.0)
        text = (
            f"[{elapsed:7.0f} s] trials {self.trials_done}/{self.trials_total}, "
            f"iterations {100 * share:5.1f} %"
        )
        print(text + (f": {what}" if what else ""), file=self.stream, flush=True)
        self._last_line = time.monotonic()

    def close(self) -> None:
        """Close the bar."""
        if self._bar is not None:
            self._bar.close()


def _is_tty(stream: IO[str]) -> bool:
    try:
        return bool(stream.isatty())
    except (AttributeError, ValueError):
        return False


def run_study(
    study: StudyConfig,
    out: str | Path | None = None,
    *,
    workers: int | str = 1,
    scheduler: str | DaskScheduler | None = None,
    progress: bool = True,
    force_new: bool = False,
    allow_version_mix: bool = False,
) -> Path:
    """Run every unfinished or damaged trial of ``study`` into ``out``; return the directory.

    ``workers``: local processes, or ``"auto"`` for one per available core
    (``parallel.resolve_workers``). A scheduler address is contacted first (``parallel.connect``),
    so that an unreachable one leaves nothing behind. A directory written by another selftouch or
    MuJoCo version is refused (:class:`ResultsConflictError`) unless ``allow_version_mix``. A
    staged study (:class:`~selftouch.experiments.sensitivity.SensitivityStudy`) runs its tuning
    stage, then the confirmation stage derived from it.
    """
    rl = sorted({e.strategy for e in study.experiments if e.rl})
    if rl:  # before anything is written
        require_stable_baselines3(f"The RL strategies {rl} of study {study.name!r}")
    if isinstance(scheduler, str):
        scheduler = connect(scheduler)
    out = Path(default_results_dir(study) if out is None else out)
    out.mkdir(parents=True, exist_ok=True)
    tuning = study if isinstance(study, sensitivity.SensitivityStudy) else None
    while True:
        with results_lock(out):
            if tuning is None:
                prepare_study_dir(
                    study, out, force_new=force_new, allow_version_mix=allow_version_mix
                )
            else:  # a staged study: tuning, then the confirmation derived from it on disk
                stage = sensitivity.stage_of(tuning, out)
                study = stage.study
                prepare_study_dir(
                    study,
                    out,
                    force_new=force_new,
                    allow_version_mix=allow_version_mix,
                    replaces=stage.replaces,
                    record={sensitivity.NAME: stage.record},
                )
            _run_trials(study, out, workers, scheduler, progress)
        if tuning is None or stage.final:
            return out
        force_new = False


def _run_trials(
    study: StudyConfig,
    out: Path,
    workers: int | str,
    scheduler: DaskScheduler | None,
    progress: bool,
) -> None:
    """Run the unfinished or damaged trials of a prepared study directory."""
    states = study_trials(study, out)
    tasks: list[tuple[ExperimentConfig, int]] = []
    redo: list[str] = []
    for state in states:
        if state.check.complete:
            continue
        tasks.append((state.config, state.trial))
        if state.check.status == "damaged":
            redo.append(
                f"redoing {state.config.name} trial {state.trial}: damaged "
                f"({'; '.join(state.check.problems)})"
            )
    # longest trials first, so that parallel workers finish together (results do not depend
    # on the order)
    tasks.sort(key=lambda task: -_expected_cost(task[0]))
    bar = Progress(
        enabled=progress,
        trials_total=len(states),
        trials_done=len(states) - len(tasks),
        iterations_total=sum(config.n_iterations for config, _ in tasks),
    )
    for line in redo:
        bar.note(line)
    try:
        for result in iter_trials(
            tasks, workers=workers, scheduler=scheduler, on_progress=bar.iterations
        ):
            _write_trial(result, trial_dir(out / result.config.name, result.trial))
            bar.trial_done(result)
    finally:
        bar.close()


def _expected_cost(config: ExperimentConfig) -> float:
    """A rough relative cost of one trial: iterations, times the movements per DO iteration (an
    RL step also makes a gradient update: about 4 movements' time)."""
    if config.rl:
        return 4.0 * config.n_iterations
    do = getattr(config.strategy_config, "direct_optimization", None)
    if do is None:
        return float(config.n_iterations)
    per_iteration = do.trials * (1.8 if do.budget == "scripts" else 1.0)
    return per_iteration * config.n_iterations


def run_experiment(
    config: ExperimentConfig,
    out: str | Path | None = None,
    *,
    workers: int | str = 1,
    scheduler: str | DaskScheduler | None = None,
    progress: bool = True,
    force_new: bool = False,
    allow_version_mix: bool = False,
) -> Path:
    """Run one experiment as a one-experiment study named after it; return the results directory."""
    study = StudyConfig(name=config.name, experiments=(config,))
    return run_study(
        study,
        out,
        workers=workers,
        scheduler=scheduler,
        progress=progress,
        force_new=force_new,
        allow_version_mix=allow_version_mix,
    )
