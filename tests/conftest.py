"""Test-wide setup: headless rendering must be chosen before MuJoCo is first imported; in CI
(``SELFTOUCH_NO_SKIPS=1``, set by ``.ci/run``) a skipped test fails the run."""

import importlib
import os
import sys

import pytest

if sys.platform.startswith("linux") and not os.environ.get("DISPLAY"):
    os.environ.setdefault("MUJOCO_GL", "egl")


def pytest_sessionfinish(session: pytest.Session, exitstatus: int) -> None:
    """With ``SELFTOUCH_NO_SKIPS=1``, a run that skipped a test exits 1 (CI installs everything)."""
    if os.environ.get("SELFTOUCH_NO_SKIPS") != "1":
        return
    reporter = session.config.pluginmanager.get_plugin("terminalreporter")
    skipped = reporter.stats.get("skipped", []) if reporter is not None else []
    if skipped and exitstatus == 0:
        print(f"\nSELFTOUCH_NO_SKIPS=1: {len(skipped)} test(s) skipped: {skipped[0].nodeid} ...")
        session.exitstatus = 1


@pytest.fixture
def no_icub_models(monkeypatch: pytest.MonkeyPatch) -> None:
    """``icub-models`` looks uninstalled to the iCub loader (importing it raises ImportError)."""
    from selftouch.robot import icub as icub_robot

    real = importlib.import_module

    def fake(name: str, *args: object) -> object:
        if name == "icub_models":
            raise ImportError("No module named 'icub_models'")
        return real(name, *args)

    monkeypatch.setattr(icub_robot.importlib, "import_module", fake)
