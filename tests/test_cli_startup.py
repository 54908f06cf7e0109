"""The command line starts without importing the heavy libraries, from a table kept in step."""

import json
import subprocess
import sys

from selftouch import cli_spec

HEAVY = ("numpy", "scipy", "mujoco", "cma", "matplotlib", "pandas", "gymnasium", "torch")


def test_the_cli_table_matches_the_config_registries_and_body():
    written = cli_spec.TABLE_PATH.read_text(encoding="utf-8")
    assert written == cli_spec.render(cli_spec.compute()), (
        "src/selftouch/cli_table.json is out of date: run `python -m selftouch.cli_spec`"
    )


def test_building_the_parser_imports_nothing_heavy():
    code = (
        "import json, sys\n"
        "import selftouch.cli\n"
        "selftouch.cli.build_parser()\n"
        f"print(json.dumps(sorted(m for m in {HEAVY!r} if m in sys.modules)))\n"
    )
    done = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, timeout=120, check=True
    )
    assert json.loads(done.stdout) == []


def test_every_experiment_field_has_an_option_in_the_table():
    from selftouch.experiments import ExperimentConfig
    from selftouch.validation import flat_fields

    fields = [f.name for f in flat_fields(ExperimentConfig)]
    table = cli_spec.load_table()["experiment_options"]
    assert sorted(o["field"] for o in table) == sorted(fields)
    assert {o["flags"][0] for o in table} == {cli_spec.option_name(f) for f in fields}
