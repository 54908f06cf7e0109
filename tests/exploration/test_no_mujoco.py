"""The exploration library and the toy body run without MuJoCo."""

import subprocess
import sys

import pytest


@pytest.mark.slow
def test_exploration_and_toy_body_do_not_import_mujoco():
    code = (
        "import sys, numpy as np\n"
        "from selftouch.exploration import Agent, get_strategy\n"
        "from selftouch.simulation.toy import ToyArm\n"
        "Agent(ToyArm(), get_strategy('dgb-32x32'), rng=np.random.default_rng(0)).run(50)\n"
        "assert 'mujoco' not in sys.modules, sorted(m for m in sys.modules if 'mujoco' in m)\n"
    )
    subprocess.run([sys.executable, "-c", code], check=True)
