"""The ``selftouch`` command line: ``run``, ``study`` (and ``plot``, ``report``, ``skin``, ...).

Other subpackages add their subcommands through a hook ``add_commands(subparsers)`` in
``selftouch.cli.plots`` and ``selftouch.cli.body``; each subcommand sets ``func`` (a callable
``(args) -> int``) with ``parser.set_defaults(func=...)``. Building the parser imports nothing heavy:
what it needs from the config, the registries and the body comes from ``cli/table.json``
(:mod:`selftouch.cli.spec`); the command functions import what they use.
"""

from __future__ import annotations

import argparse
import dataclasses
import os
import re
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import Any, NoReturn

from selftouch.cli.spec import ALIASES, load_table, option_name

__all__ = ["main", "build_parser"]

#: Fields a study override may not set (they name the experiments of the study).
_NOT_FOR_STUDIES = ("label", "body", "hand", "part", "resolution", "strategy", "projection")


def _option_fields() -> dict[str, str]:
    """CLI option -> ExperimentConfig field, for every field of the config."""
    from selftouch.experiments.config import ExperimentConfig
    from selftouch.validation import flat_fields

    return {option_name(f.name): f.name for f in flat_fields(ExperimentConfig)}


def _parse_cells(text: str) -> tuple[int, ...]:
    """``"32x32"`` -> ``(32, 32)``."""
    try:
        if "_" in text:
            raise ValueError(text)
        return tuple(int(part) for part in text.lower().split("x"))
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"expected cells per axis like 32x32; got {text!r}"
        ) from None


def _parse_bool(text: str) -> bool:
    """``true``/``false`` (also yes/no, 1/0)."""
    value = text.strip().lower()
    if value in ("true", "yes", "1"):
        return True
    if value in ("false", "no", "0"):
        return False
    raise argparse.ArgumentTypeError(f"expected true or false; got {text!r}")


def _add_experiment_options(parser: argparse.ArgumentParser, *, study: bool) -> None:
    """Options that set ExperimentConfig fields (for ``study`` they override every experiment)."""
    titles = {
        "task": "task",
        "body": "body (defaults follow the paper's protocol; 'fast' is a labelled stand-in)",
        "strategy": "strategy (each parameter defaults to the strategy preset's value)",
        "budget": "trials and evaluation",
    }
    from selftouch.cli.execution import strict_float, strict_int

    types = {"int": strict_int, "float": strict_float, "bool": _parse_bool, "cells": _parse_cells}
    groups: dict[str, argparse._ArgumentGroup] = {}
    for option in load_table()["experiment_options"]:
        if study and option["field"] in _NOT_FOR_STUDIES:
            continue
        if option["group"] not in groups:
            title = titles[option["group"]]
            if study:
                title = f"{title}: overrides applied to every experiment of the study"
            groups[option["group"]] = parser.add_argument_group(title)
        kwargs = dict(option["kwargs"])
        if "type" in kwargs:
            kwargs["type"] = types[kwargs["type"]]
        groups[option["group"]].add_argument(*option["flags"], dest=option["field"], **kwargs)


def _add_execution_options(parser: argparse.ArgumentParser) -> None:
    """Options of how and where trials run and where results go (``cli.execution``)."""
    from selftouch.cli.execution import add_execution_options

    add_execution_options(parser)


def _add_results_options(parser: argparse.ArgumentParser) -> None:
    """Options about an existing results directory."""
    group = parser.add_argument_group("results directory")
    group.add_argument(
        "--force-new",
        action="store_true",
        help="replace an unreadable or different study/experiment already in --out (its trials "
        "are deleted) instead of refusing",
    )
    group.add_argument(
        "--allow-version-mix",
        action="store_true",
        help="resume results written by another selftouch or MuJoCo version (refused by "
        "default; meta.json keeps each trial's versions and the report lists them)",
    )


def _cmd_check(args: argparse.Namespace) -> int:
    """``selftouch check``."""
    from selftouch.experiments.check import check_results, exit_code, format_check

    try:
        report = check_results(args.results)
    except Exception as error:  # noqa: BLE001 - a one-line message for any unreadable tree
        from selftouch.experiments.results import ResultsError

        if not isinstance(error, ResultsError | OSError):
            raise
        print(f"selftouch check: error: {error}", file=sys.stderr)
        return 2
    print(format_check(report))
    return exit_code(report)


def build_parser() -> argparse.ArgumentParser:
    """The ``selftouch`` parser with its subcommands (and the plots and simulation hooks' ones)."""
    parser = argparse.ArgumentParser(
        prog="selftouch",
        description="Self-touch exploration on a simulated Nao with artificial skin "
        "(Gama et al., ICDL-EpiRob 2020).",
    )
    parser.add_argument("--version", action="version", version=_version())
    subparsers = parser.add_subparsers(dest="command", metavar="COMMAND")

    run = subparsers.add_parser(
        "run",
        help="run one experiment (default: DGB 32x32, right hand -> low-res torso, 10 trials)",
        description="Run the trials of one experiment (one body task x one strategy) and draw "
        "its figures. With no options: DGB 32x32, right hand -> low-res torso, 10 trials of 1000 "
        "iterations, evaluated every 100, physical mode (the paper's protocol) with the default "
        "motor noise. Options override --config, which overrides "
        "the defaults. Re-running with the same options resumes: finished trials are skipped.",
    )
    run.add_argument(
        "--config",
        type=Path,
        metavar="FILE",
        help="experiment config file (.toml, .yaml, .yml or .json; a flat table of fields)",
    )
    run.add_argument(
        "--preset",
        metavar="NAME",
        help="start from an experiment preset, e.g. right-head-high__rgb (see docs/experiments.md)",
    )
    _add_experiment_options(run, study=False)
    _add_execution_options(run)
    _add_results_options(run)
    run.set_defaults(func=_cmd_run)

    presets = load_table()["study_presets"]
    study = subparsers.add_parser(
        "study",
        help="run a study (a grid of experiments); `selftouch study paper` = the paper's study",
        description="Run every experiment of a study into one results directory and draw the "
        "figures. STUDY is a preset name or a study file (.toml/.yaml/.json). Presets: "
        + "; ".join(f"{k}: {v}" for k, v in presets.items()),
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    study.add_argument("study", metavar="STUDY", help=f"preset ({', '.join(presets)}) or file")
    _add_experiment_options(study, study=True)
    _add_execution_options(study)
    _add_results_options(study)
    study.set_defaults(func=_cmd_study)

    check = subparsers.add_parser(
        "check",
        help="verify a results directory against its checksums",
        description="Verify every trial of a results directory (a study, an experiment or a trial) "
        "against the checksums in its meta.json; print complete / damaged / missing trials per "
        "experiment; a trial must also belong where it is (its experiment's config hash, its "
        "directory's index, its seed). Exit status: 0 every expected trial complete; 1 something "
        "damaged (changed, copied, forged or unreadable); 3 nothing damaged but a trial missing "
        "or unfinished (or no trial expected); 2 not a results directory.",
    )
    check.add_argument("results", type=Path, metavar="RESULTS", help="results directory")
    check.set_defaults(func=_cmd_check)

    from selftouch.cli.body import add_commands as add_body_commands
    from selftouch.cli.plots import add_commands as add_plot_commands

    add_plot_commands(subparsers)
    add_body_commands(subparsers)
    return parser


def _overrides(args: argparse.Namespace, *, study: bool) -> dict[str, Any]:
    """The ExperimentConfig fields set on the command line."""
    changes = {}
    for field in _option_fields().values():
        value = getattr(args, field, None)
        if value is not None:
            changes[field] = value
    return changes


def _passed_options(args: argparse.Namespace | None) -> list[str]:
    """The experiment options given on the command line, e.g. ``["--iterations"]``."""
    if args is None:
        return []
    return [o for o, f in _option_fields().items() if getattr(args, f, None) is not None]


def _option_of(message: str, passed: Sequence[str] | None = None) -> str | None:
    """The option to blame for a ParameterError message: the field's own option if the user
    passed it (or if ``passed`` is None), else a passed option whose field the message names."""
    fields = _option_fields()
    named = [o for o, f in fields.items() if f"'{f}' parameter" in message]
    if passed is None:
        return named[0] if named else None
    for option in named:
        if option in passed:
            return option
    for option in passed:
        if re.search(rf"\b{fields[option]}\b", message):
            return option
    return None


def _config_error(
    parser: argparse.ArgumentParser, error: Exception, args: argparse.Namespace | None = None
) -> NoReturn:
    """Report a config ParameterError as an argparse error naming the option the user passed."""
    message = str(error)
    passed = None if args is None else _passed_options(args)
    option = _option_of(message, passed)
    if (
        passed is not None
        and "'eval_every' parameter" in message
        and "--eval-every" not in passed
        and "--iterations" in passed
    ):  # the user shortened --iterations below the (default) eval_every
        got = re.search(r"Got (\d+) instead", message)
        value = int(got.group(1)) if got else None
        default = _field_default("eval_every")
        origin = f"default {value}" if value == default else f"{value} from the config"
        iterations = getattr(args, "n_iterations", None)
        parser.error(
            f"argument --iterations: eval_every ({origin if value is not None else 'default'}) "
            f"must be <= --iterations ({iterations}); add --eval-every N with N <= {iterations}."
        )
    if option:  # as argparse names an option with aliases: --body/--robot
        option = "/".join([option, *ALIASES.get(_option_fields()[option], ())])
    parser.error(f"argument {option}: {message}" if option else message)


def _field_default(field: str) -> Any:
    """The default of an ExperimentConfig field."""
    from selftouch.experiments.config import ExperimentConfig
    from selftouch.validation import flat_fields

    return {f.name: f.default for f in flat_fields(ExperimentConfig)}.get(field)


def _cmd_run(args: argparse.Namespace, parser: argparse.ArgumentParser) -> int:
    """``selftouch run``."""
    from selftouch.experiments import files as cfg
    from selftouch.experiments import presets
    from selftouch.validation import ParameterError

    try:
        if args.config is not None and args.preset is not None:
            raise ParameterError("Give either --config or --preset, not both.")
        if args.config is not None:
            try:
                base = cfg.load_experiment(args.config)
            except ParameterError as error:
                parser.error(f"argument --config: {error}")
        elif args.preset is not None:
            base = presets.experiment_preset(args.preset)
        else:
            base = presets.default_experiment()
        config = dataclasses.replace(base, **_overrides(args, study=False))
    except ParameterError as error:
        _config_error(parser, error, args)
    from selftouch.experiments.study import StudyConfig

    return _execute(args, parser, StudyConfig(name=config.name, experiments=(config,)))


def _cmd_study(args: argparse.Namespace, parser: argparse.ArgumentParser) -> int:
    """``selftouch study``."""
    from selftouch.experiments import files as cfg
    from selftouch.experiments import presets
    from selftouch.validation import ParameterError

    try:
        source = Path(args.study)
        changes = _overrides(args, study=True)
        if args.study in presets.study_preset_names():
            study = presets.study_preset(args.study, **changes)
            changes = {}
        elif source.suffix.lower() in (".toml", ".yaml", ".yml", ".json") or source.exists():
            try:
                study = cfg.load_study(source)
            except ParameterError as error:
                parser.error(f"argument STUDY: {error}")
        else:
            study = presets.study_preset(args.study)  # raises with the list of presets
        if changes:
            study = study.replace_all(**changes)
    except ParameterError as error:
        _config_error(parser, error, args)
    return _execute(args, parser, study)


def _execute(args: argparse.Namespace, parser: argparse.ArgumentParser, study: Any) -> int:
    """Run ``study`` as the execution options say (checks, failures, signals: ``cli.execution``)."""
    from selftouch.cli.execution import execute

    return execute(args, parser, study)


def _version() -> str:
    """``selftouch --version``: the package version."""
    import selftouch

    return f"selftouch {selftouch.__version__}"


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``selftouch`` command; returns the exit code."""
    from selftouch.cli.execution import Terminated, sigterm_as_interrupt

    parser = build_parser()
    args = None
    try:
        with sigterm_as_interrupt():  # SIGTERM stops a run like Ctrl-C, resumably
            args = parser.parse_args(argv)
            if getattr(args, "func", None) is None:
                parser.print_help()
                return 2
            sub = _subparser(parser, args.command)
            if _takes_parser(args.func):
                return int(args.func(args, sub))
            return int(args.func(args) or 0)
    except SystemExit as exit_:
        return int(exit_.code) if isinstance(exit_.code, int) else (0 if exit_.code is None else 2)
    except ImportError as error:  # an optional extra the command needs (the iCub's): one line
        from selftouch.robot.icub import IcubModelsMissing

        if not isinstance(error, IcubModelsMissing):
            raise
        command = getattr(args, "command", None)
        print(f"selftouch{' ' + command if command else ''}: error: {error}", file=sys.stderr)
        return 2
    except Terminated as signalled:  # SIGTERM / SIGHUP outside a run (e.g. drawing figures)
        print(f"\n{signalled.label}.", file=sys.stderr)
        return signalled.code
    except BrokenPipeError:  # output piped into e.g. `head`, which stopped reading
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        return 0


def _subparser(parser: argparse.ArgumentParser, command: str) -> argparse.ArgumentParser:
    """The subparser of ``command`` (for error messages prefixed ``selftouch <command>``)."""
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            return action.choices.get(command, parser)
    return parser


def _takes_parser(func: Any) -> bool:
    """Whether a subcommand function takes ``(args, parser)`` rather than ``(args)``."""
    return func in (_cmd_run, _cmd_study)


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
