"""Watching a study: ``selftouch replay`` (a video of a real trial's learned reaches) and ``view``."""

import json
import re
import shutil

import numpy as np
import pandas as pd
import pytest
from PIL import Image, ImageSequence

from selftouch.cli import main
from selftouch.experiments import results as rf
from selftouch.robot import icub as icub_robot
from selftouch.simulation import make_nao_task
from selftouch.viewer import replay as replay_module
from selftouch.viewer.replay import ReplayRefused, replay_plan
from selftouch.viewer.video import ReplayMovement, VideoConfig, replay_video

EXPERIMENT = "right-torso-low__dgb-32x32"


def run(capsys, *argv):
    code = main([str(a) for a in argv])
    out, err = capsys.readouterr()
    return code, out, err


@pytest.fixture(scope="module")
def study(tmp_path_factory):
    """A tiny real Nao experiment in physical mode: 1 trial, 60 iterations, 2 checkpoints."""
    out = tmp_path_factory.mktemp("replay") / "results"
    argv = ["run", "--trials", "1", "--iterations", "60", "--eval-every", "30"]
    argv += ["--mode", "physical", "--out", str(out), "--no-plots"]
    assert main(argv) == 0
    return out


@pytest.mark.slow
def test_replay_writes_a_gif_of_every_learned_reach(study, tmp_path, capsys):
    gif = tmp_path / "trial.gif"
    argv = ["replay", study, "--experiment", EXPERIMENT, "--trial", "0", "--out", gif]
    code, out, err = run(
        capsys, *argv, "--width", "320", "--height", "240", "--fps", "10", "--exploration", "2"
    )
    assert code == 0, err
    assert out.startswith(f"{gif}: 27 movements, ")  # 2 exploration touches + 25 test taxels
    image = Image.open(gif)
    assert image.n_frames >= 25 and image.size == (320, 240)  # the text and legend inside
    frames = [np.asarray(f.convert("RGB")) for f in ImageSequence.Iterator(image)]
    for frame in frames[:: max(1, len(frames) // 6)]:  # real pictures, not blank frames
        assert len(np.unique(frame.reshape(-1, 3), axis=0)) > 50
    assert len({frame.tobytes() for frame in frames}) >= 25  # the robot moves
    picture = np.concatenate([f[60:-60].reshape(-1, 3) for f in frames]).astype(int)
    r, g, b = picture.T
    # selftouch.palette's roles: green saved exact, orange another taxel, the blue target ring
    assert np.sum((g > r + 60) & (g > b + 20)) > 100
    assert np.sum((r > 180) & (g > 100) & (g < 190) & (b < 80) & (r > g + 40)) > 100
    assert np.sum((b > r + 100) & (b > g + 30)) > 20


@pytest.mark.slow
def test_the_replayed_commands_are_the_learners_exploit_rule(study):
    plan = replay_plan(study)  # the only experiment of the study
    trial = rf.trial_dir(study / EXPERIMENT, 0)
    metrics, tests, dataset = rf.read_metrics(trial), rf.read_tests(trial), rf.read_dataset(trial)
    final = metrics.iloc[-1]
    size = int(final["database_size"])
    assert plan.iteration == 60 and len(plan.database_q) == size and len(plan.targets) == 25
    goals = tests[(tests["iteration"] == 60) & (tests["try"] == 0)][["target_u", "target_v"]]
    distances = ((dataset["x"][:size][None] - goals.to_numpy()[:, None]) ** 2).sum(axis=2)
    nearest = np.argmin(distances, axis=1)  # brute force, first entry on ties
    np.testing.assert_array_equal(plan.commands, dataset["q"][nearest])
    for status, column in [("exact", "reached_exact"), ("error", "reached_error")]:
        assert np.sum(plan.saved == status) == int(final[column])
    assert np.sum(plan.saved == "unreached") == int(final["unreached"])


@pytest.mark.slow
def test_a_damaged_trial_is_refused_in_one_line(study, tmp_path, capsys):
    copy = tmp_path / "copy"
    shutil.copytree(study, copy)
    dataset = rf.trial_dir(copy / EXPERIMENT, 0) / "dataset.npz"
    data = bytearray(dataset.read_bytes())
    data[-100] ^= 0xFF
    dataset.write_bytes(bytes(data))
    code, out, err = run(capsys, "replay", copy, "--out", tmp_path / "x.gif")
    assert code == 2 and out == "" and not (tmp_path / "x.gif").exists()
    assert err.count("\n") == 1
    assert err.startswith("selftouch replay: error: cannot replay ")
    assert "damaged (dataset.npz does not match its sha256 in meta.json)" in err


@pytest.mark.slow
def test_bad_requests_are_refused_with_the_reason(study, tmp_path, capsys):
    code, _, err = run(capsys, "replay", study, "--out", tmp_path / "x.png")
    assert code == 2 and "--out must be a .gif or .mp4 file" in err
    code, _, err = run(capsys, "replay", study, "--experiment", "nope", "--out", tmp_path / "x.gif")
    assert code == 2 and f"available: {EXPERIMENT}." in err
    code, _, err = run(capsys, "replay", study, "--trial", "3", "--out", tmp_path / "x.gif")
    assert code == 2 and "--trial 3:" in err and "(trials here: 0)" in err
    copy = tmp_path / "whole"
    shutil.copytree(study / EXPERIMENT, copy / EXPERIMENT)
    record = json.loads((copy / EXPERIMENT / "experiment.json").read_text())
    record["config"]["part"] = "whole-body"
    (copy / EXPERIMENT / "experiment.json").write_text(json.dumps(record))
    with pytest.raises(ReplayRefused, match=re.escape("is a whole-body experiment; replay")):
        replay_plan(copy)
    record["config"].update(part="torso", body="toy")
    (copy / EXPERIMENT / "experiment.json").write_text(json.dumps(record))
    with pytest.raises(ReplayRefused, match=re.escape("ran on the 'toy' body, which has no 3-D")):
        replay_plan(copy / EXPERIMENT)  # an experiment directory works as RESULTS too


def test_replay_video_writes_an_mp4_with_every_frame(tmp_path):
    import imageio_ffmpeg

    task = make_nao_task(part="torso", mode="fast", motor_noise=0.0)
    movements = [
        ReplayMovement(command=task.action_space.home, title="home", target=None),
        ReplayMovement(command=task.action_space.home + 0.05, title="beside", target=3, speed=2),
    ]
    config = VideoConfig(width=160, height=120, fps=10, hold=0.5, caption="a test")
    path = tmp_path / "home.mp4"
    done = replay_video(task, movements, path, rng=np.random.default_rng(0), config=config)
    assert [m.touched is not None for m in done] == [True, True]
    reader = imageio_ffmpeg.read_frames(str(path))
    meta = next(reader)
    assert meta["fps"] == 10 and tuple(meta["size"]) == (160, 120)
    assert sum(1 for _ in reader) == sum(m.frames for m in done) >= 10
    with pytest.raises(ValueError, match=re.escape("must end in one of ['.gif', '.mp4']")):
        replay_video(task, movements, tmp_path / "x.avi", rng=np.random.default_rng(0))


@pytest.mark.parametrize("mode", ["physical", "fast"])
def test_recording_a_trajectory_changes_nothing(mode):
    task = make_nao_task(part="torso", mode=mode, motor_noise=0.01)
    body, start = task.body, task.body_posture(np.zeros(5))
    q = task.body_posture(task.action_space.home + 0.03)
    plain = body.reach(q, mode=mode, start=start, rng=np.random.default_rng(4))
    trajectory = []
    recorded = body.reach(
        q, mode=mode, start=start, rng=np.random.default_rng(4), trajectory=trajectory
    )
    assert recorded.to_dict() == plain.to_dict()
    np.testing.assert_array_equal(trajectory[0], body.validate_target(start)[0])  # in the limits
    np.testing.assert_array_equal(trajectory[-1], plain.final_q)
    if mode == "physical":  # the start, then one posture per physics step
        assert len(trajectory) == plain.steps + 1
    else:
        assert len(trajectory) >= 2


def test_view_without_a_display_is_a_one_line_error(monkeypatch, capsys):
    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    code, out, err = run(capsys, "view", "--part", "head")
    assert code == 2 and out == "" and err.count("\n") == 1
    assert err.startswith(
        "selftouch view: error: no display (DISPLAY and WAYLAND_DISPLAY are unset)"
    )
    monkeypatch.setenv("DISPLAY", ":987")  # no X server there: GLFW cannot connect
    code, out, err = run(capsys, "view")
    assert code == 2 and err.count("\n") == 1
    assert "the MuJoCo viewer cannot open a window: GLFW cannot connect to display ':987'" in err


def test_tests_csv_saved_outcome_uses_the_best_try():
    from selftouch.viewer.replay import _final_outcomes

    tests = pd.DataFrame(
        {
            "iteration": [10, 10, 10, 10, 10, 10],
            "target": [4, 4, 7, 7, 9, 9],
            "try": [0, 1, 0, 1, 0, 1],
            "reached": [3, 4, -1, 6, -1, -1],
            "error_m": [0.01, 0.0, np.nan, 0.02, np.nan, np.nan],
        }
    )
    targets, reached, errors, repeats = _final_outcomes(tests, 10)
    assert targets.tolist() == [4, 7, 9] and reached.tolist() == [4, 6, -1] and repeats == 2
    np.testing.assert_array_equal(errors, [0.0, 0.02, np.nan])


@pytest.fixture(scope="module")
def icub_study(tmp_path_factory):
    """A tiny real iCub experiment in physical mode: the right hand on the left forearm, 10
    movements, one try per test taxel."""
    out = tmp_path_factory.mktemp("replay-icub") / "results"
    argv = ["run", "--robot", "icub", "--part", "forearm", "--strategy", "rgb", "--trials", "1"]
    argv += ["--iterations", "10", "--eval-every", "10", "--eval-repeats", "1", "--workers", "1"]
    assert main([*argv, "--quiet", "--no-plots", "--out", str(out)]) == 0
    return out


def test_replay_draws_an_icub_trial(icub_study, tmp_path, capsys):
    gif = tmp_path / "icub.gif"
    argv = ["replay", icub_study, "--out", gif, "--width", "320", "--height", "240", "--fps", "1"]
    code, out, err = run(capsys, *argv)
    assert code == 0, err
    summary = re.fullmatch(
        rf"{re.escape(str(gif))}: 24 movements, (\d+) frames at 1 fps; replay (\d+) exact / "
        r"(\d+) with error / (\d+) unreached \(saved final test: (\d+) / (\d+) / (\d+)\)\n",
        out,
    )
    assert summary is not None, out  # one learned reach per test taxel of the forearm
    frames, *counts = (int(g) for g in summary.groups())
    final = rf.read_metrics(rf.trial_dir(icub_study / "icub-forearm__rgb", 0)).iloc[-1]
    assert counts[3:] == [final["reached_exact"], final["reached_error"], final["unreached"]]
    plan = replay_plan(icub_study)  # the replay is the task's own movement, noise seeded 0
    task = replay_module._task(plan, np.random.default_rng(0))
    touched = [task.execute(q) for q in plan.commands]
    now = [sum(t is not None and t.taxel == g for t, g in zip(touched, plan.targets, strict=True))]
    now += [sum(t is not None for t in touched) - now[0], sum(t is None for t in touched)]
    assert counts[:3] == now
    image = Image.open(gif)
    assert image.size == (320, 240)
    durations = [f.info["duration"] for f in ImageSequence.Iterator(image)]
    assert sum(durations) == 1000 * frames >= 1000 * 2 * 24  # a move and a hold per reach
    pictures = [np.asarray(f.convert("RGB"))[60:-60] for f in ImageSequence.Iterator(image)]
    assert all(len(np.unique(p.reshape(-1, 3), axis=0)) > 50 for p in pictures[::8])
    r, g, b = np.concatenate([p.reshape(-1, 3) for p in pictures]).astype(int).T
    assert np.sum((r > 180) & (g > 100) & (g < 190) & (b < 80) & (r > g + 40)) > 100  # orange
    assert np.sum((b > r + 100) & (b > g + 30)) > 20  # the target's blue ring


def test_replay_without_the_icub_extra_exits_2_in_one_line(
    icub_study, tmp_path, capsys, no_icub_models
):
    icub_robot.load_icub.cache_clear()
    code, out, err = run(capsys, "replay", icub_study, "--out", tmp_path / "x.gif")
    icub_robot.load_icub.cache_clear()
    assert code == 2 and out == "" and err.count("\n") == 1
    assert err.startswith("selftouch replay: error: icub-models is not installed")
    assert 'pip install "selftouch[icub]"' in err and not (tmp_path / "x.gif").exists()
