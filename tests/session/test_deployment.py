"""``leracs.toml``: the deployment file read into the rig's and the planner's own configs,
with command-line flags overriding it."""

from __future__ import annotations

from pathlib import Path

import pytest

from leracs.errors import UsageError
from leracs.session.deployment import Deployment, load_deployment
from leracs.session.rig import FrankyRigConfig, SimRigConfig
from tests.cli.test_usage_errors import assert_one_line_usage_error, leracs

SIM = """
robot = "mujoco"
planner = "symbolic"
interpreter = "ground_truth"

[rig]
setting = "simple"
seed = 3
camera = "top"
width = 320
height = 240

[model]
model = "qwen"
base_url = "http://127.0.0.1:9/v1"
timeout_s = 30
"""

REAL = """
robot = "franky"
planner = "openai"

[rig]
address = "172.16.0.2"
camera = "1"
camera_mount = "mount.json"
"""


def write(tmp_path: Path, text: str) -> Path:
    path = tmp_path / "leracs.toml"
    path.write_text(text)
    return path


def test_the_file_fills_the_typed_configs(tmp_path: Path) -> None:
    deployment = load_deployment(write(tmp_path, SIM))
    assert deployment.interpreter == "ground_truth"
    assert deployment.rig_config() == SimRigConfig("simple", 3, "top", 320, 240)
    chat = deployment.planner_options().chat
    assert (chat.model, chat.base_url, chat.timeout_s, chat.max_retries) == ("qwen", "http://127.0.0.1:9/v1", 30.0, 2)
    real = load_deployment(write(tmp_path, REAL))
    assert real.rig_config() == FrankyRigConfig(address="172.16.0.2", camera="1", camera_mount="mount.json")


def test_flags_override_the_file_and_none_means_not_given(tmp_path: Path) -> None:
    deployment = load_deployment(write(tmp_path, SIM))
    assert deployment.rig_config(seed=7, camera=None) == SimRigConfig("simple", 7, "top", 320, 240)
    assert deployment.planner_options(max_repairs=0, model="other").chat.model == "other"
    assert deployment.planner_options(max_repairs=0).max_repairs == 0
    # The [rig] table belongs to the robot the file names; another robot starts from its defaults.
    assert deployment.rig_config("franky", address="10.0.0.1") == FrankyRigConfig(address="10.0.0.1")


def test_no_file_means_the_defaults(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.chdir(tmp_path)
    monkeypatch.delenv("LERACS_CONFIG", raising=False)
    assert load_deployment() == Deployment()
    assert Deployment().rig_config() == SimRigConfig()
    monkeypatch.setenv("LERACS_CONFIG", str(write(tmp_path, REAL)))
    assert load_deployment().robot == "franky"


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ('robot = "ur5"', "unknown robot 'ur5'; choose one of: mujoco, franky"),
        ('planner = "gpt"', "unknown planner 'gpt'; choose one of: symbolic, openai, llamacpp"),
        ('colour = "red"', "colour: Extra inputs are not permitted; the file takes: robot, planner"),
        ("[rig]\nspeed = 3", "[rig]: robot 'mujoco': unknown option 'speed'; allowed: setting, seed, camera"),
        ('[rig]\nseed = "three"', "[rig]: robot 'mujoco': seed:"),
        ("[model]\nmodel = 3", "[model]: chat model 'openai': model:"),
        ("robot = ", "is not valid TOML"),
    ],
)
def test_mistakes_are_one_line_usage_errors(tmp_path: Path, text: str, message: str) -> None:
    with pytest.raises(UsageError) as caught:
        load_deployment(write(tmp_path, text))
    assert message in str(caught.value) and "\n" not in str(caught.value)


def test_a_missing_file_is_a_usage_error(tmp_path: Path) -> None:
    with pytest.raises(UsageError, match="cannot read the deployment file"):
        load_deployment(tmp_path / "nope.toml")


def test_chat_reads_leracs_toml_and_a_flag_overrides_it(tmp_path: Path) -> None:
    path = write(tmp_path, SIM)
    result = leracs("--config", str(path), "chat", "--out", str(tmp_path / "out"), "--seed", "5")
    assert result.returncode == 0, result.stderr
    assert "simulated FR3, simple setting seed 5, top camera 320x240; planner symbolic" in result.stdout
    bad = write(tmp_path, 'robot = "ur5"')
    assert_one_line_usage_error(leracs("--config", str(bad), "chat"), "unknown robot 'ur5'")
