"""Settings: every stage's tunables in SolveConfig, read from TOML, threaded to where they are used."""

from __future__ import annotations

import dataclasses
import json
from pathlib import Path

import numpy as np
import pytest
import tomllib

from tamp_wipe import DOMAINS_DIR
from tamp_wipe.cli import main
from tamp_wipe.control.gains import ControllerGains
from tamp_wipe.core.errors import InvalidArgument
from tamp_wipe.loop.config import CameraConfig, MotionConfig, SolveConfig
from tamp_wipe.loop.settings import DERIVED, load_settings, settings_from_mapping, settings_toml
from tamp_wipe.motion.ik import IKConfig
from tamp_wipe.motion.planner import PlannerConfig
from tamp_wipe.perception.config import DetectorConfig
from tamp_wipe.task.planner import TaskPlannerConfig

PROBLEMS = DOMAINS_DIR / "wipe" / "problems"


def _leaves(obj: object, prefix: str = "") -> dict[str, object]:
    out: dict[str, object] = {}
    for f in dataclasses.fields(obj):  # type: ignore[arg-type]
        v = getattr(obj, f.name)
        if dataclasses.is_dataclass(v):
            out |= _leaves(v, f"{prefix}{f.name}.")
        else:
            out[prefix + f.name] = v
    return out


def _write(tmp_path: Path, text: str) -> Path:
    p = tmp_path / "cfg.toml"
    p.write_text(text, encoding="utf-8")
    return p


def test_config_show_prints_every_setting_and_reads_back(capsys, tmp_path):
    """`config --show` names every leaf of the tree (but the derived seed) and reads back to the defaults."""
    assert main(["config", "--show"]) == 0
    text = capsys.readouterr().out
    data = tomllib.loads(text)
    for key, value in _leaves(SolveConfig()).items():
        if key in DERIVED:
            continue
        node: object = data
        for part in key.split("."):
            node = node.get(part) if isinstance(node, dict) else None  # type: ignore[assignment]
        assert node is not None or value is None, key
    assert load_settings(_write(tmp_path, text)).config == SolveConfig()


def test_config_show_with_a_file_prints_its_values(capsys, tmp_path):
    """--config FILE --show shows the file's values over the defaults."""
    text = "rounds = 2\n[control]\nforce_proportional = 0.5\n[camera.placement]\nmargin_m = 0.05\n"
    cfg = _write(tmp_path, text)
    assert main(["config", "--show", "--config", str(cfg)]) == 0
    data = tomllib.loads(capsys.readouterr().out)
    assert data["rounds"] == 2 and data["control"]["force_proportional"] == 0.5
    assert data["camera"]["placement"]["margin_m"] == 0.05 and data["ik"]["pos_tol_m"] == 1e-3


def test_any_config_round_trips_through_toml(tmp_path):
    """A config with changed values in every stage reads back from its TOML unchanged."""
    config = SolveConfig(
        observer="oracle", rounds=2, seed=9,
        control=ControllerGains(force_integral_per_s=5.0, torque_limits_nm=(300.0,) * 7),
        ik=IKConfig(max_iter=80),
        motion=MotionConfig(planner=PlannerConfig(planner="PRM", check_step_rad=0.02)),
        task_planner=TaskPlannerConfig(optimal=False), perception=DetectorConfig(min_contrast=9.5),
        camera=CameraConfig(width_px=320, height_px=240),
    )
    settings = load_settings(_write(tmp_path, settings_toml(config)))
    assert settings.config == config
    assert "control.force_integral_per_s" in settings.keys


@pytest.mark.parametrize(
    ("text", "names"),
    [
        ("[control]\nforce_integral_pers = 30.0\n",
         "control.force_integral_pers; did you mean control.force_integral_per_s"),
        ("roundz = 3\n", "unknown setting roundz"),
        ("[controller]\nkp = 1.0\n", "unknown setting controller"),
        ("[motion.planer]\ntimeout_s = 1.0\n", "unknown setting motion.planer"),
        ('[control]\nforce_integral_per_s = "high"\n', "control.force_integral_per_s must be a number"),
        ("rounds = 2.5\n", "rounds must be an integer"),
        ("rounds = true\n", "rounds must be an integer"),
        ("[control]\ndecouple_orientation_in_contact = 1\n", "must be true or false"),
        ("[perception]\nplate_radius_m = [0.1]\n", "perception.plate_radius_m must be a list of 2"),
        ("control = 3\n", "control is a table"),
        ("[ik.pos_tol_m]\nx = 1\n", "ik.pos_tol_m is a value, not a table"),
        ("[control]\nforce_integral_per_s = -3.0\n", "force_integral_per_s must be finite and >= 0"),
        ("[motion.planner]\nseed = 4\n", "motion.planner.seed cannot be set"),
        ("observer = \"eyes\"\n", "observer"),
        ("rounds = \n", "invalid TOML"),
    ],
)
def test_a_bad_settings_file_exits_2_with_one_line_naming_the_key(tmp_path, capsys, text, names):
    """An unknown key, a wrong type, a refused value: exit 2, one line on stderr naming it, no traceback."""
    cfg = _write(tmp_path, text)
    assert main(["config", "--show", "--config", str(cfg)]) == 2
    captured = capsys.readouterr()
    lines = captured.err.strip().splitlines()
    assert len(lines) == 1 and names in lines[0] and str(cfg) in lines[0], captured.err
    assert captured.out == ""


@pytest.mark.parametrize("command", [["solve"], ["plan"], ["paths", "-f", "ordered"], ["detect"]])
def test_every_stage_command_takes_config_and_refuses_a_misspelt_key(tmp_path, capsys, command):
    """solve, plan, paths, detect read --config; a misspelt key stops them before any work (exit 2)."""
    cfg = _write(tmp_path, "[control]\nforce_integral_pers = 30.0\n")
    argv = [command[0], str(PROBLEMS / "one_dirt.pddl"), *command[1:], "--config", str(cfg)]
    assert main(argv) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "control.force_integral_pers" in err[0]


def test_missing_settings_file_is_one_line(tmp_path, capsys):
    """A --config that does not exist is exit 2 naming it."""
    assert main(["config", "--config", str(tmp_path / "nope.toml")]) == 2
    assert "no such settings file" in capsys.readouterr().err


def test_command_line_options_win_over_the_file(tmp_path):
    """--rounds and --seed override the file; --oracle keeps the file's rounds; the rest is the file's."""
    from tamp_wipe.cli import build_parser
    from tamp_wipe.commands.solve import solve_config

    cfg = _write(tmp_path, "rounds = 3\nseed = 5\n[force_guard]\nlimit_factor = 4.0\n")
    parse = build_parser().parse_args
    c = solve_config(parse(["solve", "p.pddl", "--config", str(cfg), "--oracle"]))
    assert (c.rounds, c.seed, c.observer, c.force_guard.limit_factor) == (3, 5, "oracle", 4.0)
    c = solve_config(parse(["solve", "p.pddl", "--config", str(cfg), "--seed", "8", "--force-limit", "2.5"]))
    assert (c.rounds, c.seed, c.force_guard.limit_factor) == (3, 8, 2.5)
    oracle_file = _write(tmp_path, 'observer = "oracle"\n')
    c = solve_config(parse(["solve", "p.pddl", "--config", str(oracle_file)]))
    assert (c.observer, c.rounds) == ("oracle", 1)


def test_refine_uses_the_planning_ik_and_motion_settings():
    """refine() plans with the task-planner settings, the IK config and the OMPL planner config given."""
    from tamp_wipe.loop.solve import refine
    from tamp_wipe.robots import default_robot

    PARK_Q = default_robot().park_q
    from tamp_wipe.task import load_problem

    problem = load_problem(PROBLEMS / "fig3_five_dirt.pddl")
    config = SolveConfig(
        ik=IKConfig(pos_tol_m=2e-3, random_restarts=1),
        motion=MotionConfig(planner=PlannerConfig(planner="PRM", timeout_s=2.0)),
        task_planner=TaskPlannerConfig(optimal_max_dirt=2),  # 5 dirt, 1 surface
    )
    rp = refine(problem, problem.goal_scene, np.asarray(PARK_Q), config)
    assert rp.task_plan is not None and rp.task_plan.planner == "fast-downward-opt over surfaces"
    assert rp.context is not None and rp.context.ik.config == config.ik
    assert rp.context.motion is not None and rp.context.motion.config.planner == "PRM"
    lama = refine(problem, problem.goal_scene, np.asarray(PARK_Q),
                  SolveConfig(plan_motion=False, task_planner=TaskPlannerConfig(optimal=False)))
    assert lama.task_plan is not None and lama.task_plan.planner == "fast-downward lama-first"


def test_the_loop_builds_its_controller_world_and_observer_from_the_settings(monkeypatch):
    """run_solve hands config.control and config.robot to the controller, the camera placement to the
    World, and the camera observer renders at config.camera's size and detects with config.perception."""
    import tamp_wipe.loop.run as run_mod
    from tamp_wipe.sim.world import World

    seen: dict[str, object] = {}

    class Recording(run_mod.HybridController):
        def __init__(self, gains=None, q_nominal=None, robot=None):
            seen["gains"], seen["robot"] = gains, robot
            super().__init__(gains, q_nominal, robot)

    def factory(scene):
        world = World(scene, camera=config.camera.placement)
        seen["placement"] = world.camera
        render = world.render_top

        def render_top(width=640, height=480):
            seen["size"] = (width, height)
            return render(width, height)

        world.render_top = render_top  # type: ignore[method-assign]
        return world

    monkeypatch.setattr(run_mod, "HybridController", Recording)
    from tamp_wipe.sim.camera import TopCamera
    from tamp_wipe.task import load_problem

    config = SolveConfig(
        rounds=1, control=ControllerGains(force_integral_per_s=7.0),
        camera=CameraConfig(width_px=320, height_px=240, placement=TopCamera(margin_m=0.05)),
        perception=DetectorConfig(min_blob_area_m2=1.0),  # nothing is this large: nothing seen
    )
    report = run_mod.run_solve(load_problem(PROBLEMS / "one_dirt.pddl"), config, world_factory=factory)
    assert seen == {"gains": config.control, "robot": config.robot.description,
                    "placement": config.camera.placement, "size": (320, 240)}
    assert report["observations"][0]["blobs"] == 0 and report["plan"] == []


SKILLS = ["descend", "wipe", "ascend", "move_to", "follow_joint_path"]


@pytest.mark.parametrize("name", SKILLS)
def test_skill_settings_default_to_the_skills_own_defaults(name):
    """Each skill's settings class has exactly the skill's keyword defaults (no second copy can drift)."""
    import inspect

    import tamp_wipe.skills as skills
    from tamp_wipe.loop.skill_settings import SkillsConfig

    settings = getattr(SkillsConfig(), name)
    params = inspect.signature(getattr(skills, name)).parameters
    for key, value in settings.kwargs().items():
        assert params[key].default == value, (name, key)


def test_the_operators_run_the_skills_with_the_settings(monkeypatch):
    """A changed descend speed and move_to tolerance reach the skills the operators call."""
    import tamp_wipe.operators.approach as approach_mod
    import tamp_wipe.operators.descend as descend_mod
    from tamp_wipe.loop.runtime import Runtime
    from tamp_wipe.loop.skill_settings import DescendSettings, MoveSettings, SkillsConfig

    calls: dict[str, dict] = {}

    def recorder(name):
        def skill(*args, **kwargs):
            calls[name] = kwargs
            raise RuntimeError("recorded")
        return skill

    monkeypatch.setattr(descend_mod, "descend", recorder("descend"))
    monkeypatch.setattr(approach_mod, "move_to", recorder("move_to"))
    skills = SkillsConfig(descend=DescendSettings(speed_mps=0.05),
                          move_to=MoveSettings(position_tol_m=1e-3))
    runtime = Runtime(world=None, controller=None, settings=SolveConfig(skills=skills))  # type: ignore[arg-type]
    from tamp_wipe.core.operators import Refinement

    g = descend_mod.DescendGrounding("table", 0.145, 10.0, np.eye(3))
    with pytest.raises(RuntimeError):
        descend_mod.Descend().execute(Refinement(("descend", "table"), g), runtime)
    assert calls["descend"]["speed_mps"] == 0.05 and calls["descend"]["touch_speed_mps"] == 0.0015
    ga = approach_mod.ApproachGrounding(np.zeros(3), np.eye(3), np.zeros(7), None)
    with pytest.raises(RuntimeError):
        approach_mod.Approach().execute(Refinement(("approach", "home", "table"), ga), runtime)
    assert calls["move_to"]["position_tol_m"] == 1e-3


@pytest.mark.parametrize("text", ["[skills.descend]\nspeed_mps = 0.0\n",
                                  "[skills.wipe]\naccel_mps2 = -1.0\n"])
def test_bad_skill_settings_are_refused(tmp_path, capsys, text):
    """A non-positive skill speed is exit 2 naming it."""
    assert main(["config", "--config", str(_write(tmp_path, text))]) == 2
    assert "must be finite and > 0" in capsys.readouterr().err


def test_settings_from_mapping_names_the_source():
    """Messages start with the name of where the settings came from."""
    with pytest.raises(InvalidArgument, match=r"^my.toml: unknown setting ik.tol"):
        settings_from_mapping({"ik": {"tol": 1}}, where="my.toml")


@pytest.mark.slow
def test_a_changed_controller_gain_changes_the_run(tmp_path, capsys):
    """Without the force loop's integral action (ki = 0) the pressed force settles below its setpoint:
    the 10 ms mean's RMS error grows several-fold (measured 0.09 -> 0.35 N), the plan is the same."""
    problem = str(PROBLEMS / "fig3_five_dirt.pddl")
    assert main(["solve", problem, "--oracle", "--json"]) == 0
    base = json.loads(capsys.readouterr().out)
    cfg = _write(tmp_path, "[control]\nforce_integral_per_s = 0.0\n")
    main(["solve", problem, "--oracle", "--json", "--config", str(cfg)])
    changed = json.loads(capsys.readouterr().out)

    def pressed_mean_n(r: dict) -> float:
        f = np.array(r["force_trace"]["force_n"])
        return float(f[f > 5.0].mean())

    assert changed["plan"] == base["plan"]
    table = [r["force"]["per_surface"]["table"]["rms_error_10ms_n"] for r in (base, changed)]
    assert table[1] > 2.0 * table[0]
    assert pressed_mean_n(changed) < pressed_mean_n(base) - 0.03 and abs(pressed_mean_n(base) - 10.0) < 0.03
