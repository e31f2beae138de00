"""Robot descriptions: loading, the checks on bad ones, upstream models (Talos, G1) in Drake, and
the controller on each built-in robot (slow scenario tests marked)."""

import math
import shutil

import numpy as np
import pytest
from pydrake.geometry import Role
from pydrake.systems.framework import DiagramBuilder

from conftest import ScenarioRuns, needs_robot_data

from dcm_drake.robot import build_robot_plant, robot_info
from dcm_drake.robots import ROBOT_DIR, builtin_robots, load_robot_description
from dcm_drake.scenarios import load_scenario
from dcm_drake.simulation import simulate

UPSTREAM = [pytest.param(name, marks=needs_robot_data()) for name in ("talos", "g1")]


def test_builtin_robots_are_listed():
    assert {"humanoid", "talos", "g1"} <= set(builtin_robots())


def test_humanoid_description_reproduces_the_model():
    info = robot_info("humanoid")
    assert info.mass == pytest.approx(75.6)
    # Computed from the standing pose, not typed: 0.922 m as the model's docs state.
    assert info.com_height == pytest.approx(0.922, abs=1e-3)
    assert info.stance_width == pytest.approx(0.2)
    assert len(info.actuated_joint_names) == 19


def _description_copy(tmp_path, name="humanoid"):
    """A built-in description copied outside the package, its model path made absolute."""
    description = load_robot_description(name)
    model = description.resolve_path(description.model)
    text = (ROBOT_DIR / f"{name}.yaml").read_text()
    text = text.replace(description.model, str(model))
    path = tmp_path / f"my_{name}.yaml"
    path.write_text(text)
    return path


def test_description_outside_the_package_loads_and_simulates(tmp_path):
    path = _description_copy(tmp_path)
    scenario = load_scenario("stand", robot=str(path))
    result = simulate(scenario, duration_s=0.5)
    assert not result.fell
    assert result.robot.name == "humanoid"
    # named in a scenario file, relative to it
    (tmp_path / "mine.yaml").write_text(f"name: mine\nrobot: {path.name}\nduration_s: 0.5\n")
    assert load_scenario(tmp_path / "mine.yaml").robot == str(path)


@pytest.mark.parametrize(
    "edit, message",
    [
        (lambda d: setattr(d.feet["left"], "body", "l_fot"), "unknown body 'l_fot'.*closest.*l_foot"),
        (lambda d: d.feet["right"].leg_joints.__setitem__(3, "r_kne"), "unknown joint 'r_kne'.*r_knee"),
        (lambda d: setattr(d, "upper_body_frames", ["torsoo"]), "upper_body_frames: unknown frame 'torsoo'.*torso"),
        (lambda d: setattr(d, "base_body", "pelvs"), "base_body: unknown body 'pelvs'.*pelvis"),
        (lambda d: d.feet["left"].leg_joints.reverse(), "leg_joints .* are not the joints from pelvis"),
        (lambda d: d.standing.joint_angles.update(l_ankle_pitch=0.3), "left sole is tilted"),
        (lambda d: setattr(d.feet["left"], "contact_points", [[0.1, 0.0], [0.0, 0.1], [0.0, 0.0], [0.02, 0.02]]),
         "not in convex position"),
        (lambda d: setattr(d.feet["left"], "sole_xyz", [0.0, 0.0, -0.09]), "frame l_sole is not at"),
    ],
)
def test_bad_descriptions_are_named(edit, message):
    description = load_robot_description("humanoid")
    edit(description)
    with pytest.raises(ValueError, match=message):
        build_robot_plant(DiagramBuilder(), description)


@pytest.mark.parametrize(
    "points, message",
    [([[0.1, 0.0], [0.0, 0.1]], "at least 3"), ([[0.1, 0.0], [0.0, math.nan], [0.0, 0.0]], "finite")],
)
def test_too_few_or_non_finite_contact_points(points, message):
    description = load_robot_description("humanoid")
    description.feet["left"].contact_points = points
    with pytest.raises(ValueError, match=message):
        description.validate()


def test_missing_files_are_named(tmp_path):
    with pytest.raises(FileNotFoundError, match="robot description file not found"):
        load_robot_description(tmp_path / "nope.yaml")
    with pytest.raises(ValueError, match="unknown robot 'robby'.*humanoid"):
        load_robot_description("robby")
    description = load_robot_description("humanoid")
    description.model = str(tmp_path / "gone.urdf")
    with pytest.raises(FileNotFoundError, match="model file not found.*gone.urdf"):
        build_robot_plant(DiagramBuilder(), description)
    description = load_robot_description("humanoid")
    description.package_map = {"dcm_drake_models": "dist:no-such-distribution/x"}
    with pytest.raises(FileNotFoundError, match="pip install"):
        build_robot_plant(DiagramBuilder(), description)


def test_yaml_typo_in_a_description_names_the_file(tmp_path):
    path = tmp_path / "typo.yaml"
    path.write_text((ROBOT_DIR / "humanoid.yaml").read_text().replace("base_body:", "base_bdy:"))
    with pytest.raises(ValueError, match="typo.yaml.*base_bdy"):
        load_robot_description(path)


@pytest.mark.parametrize("name", UPSTREAM)
def test_upstream_model_loads_fixed_in_memory(name, tmp_path, monkeypatch):
    """Talos and G1 from example-robot-data: every joint actuated, visual .stl converted to .obj in
    the cache (so Meshcat shows them), only the described contact spheres collide, and no two
    geometries of the robot are checked against each other."""
    monkeypatch.setenv("DCM_DRAKE_CACHE_DIR", str(tmp_path))
    made = build_robot_plant(DiagramBuilder(), name)
    plant, scene_graph, info = made.plant, made.scene_graph, made.info
    movable = [plant.get_joint(i) for i in plant.GetJointIndices(made.instance)
               if plant.get_joint(i).num_velocities() == 1]
    assert plant.num_actuators() == len(movable) == len(info.actuated_joint_names)
    inspector = scene_graph.model_inspector()
    meshes = [inspector.GetShape(g) for g in inspector.GetAllGeometryIds(Role.kIllustration)
              if type(inspector.GetShape(g)).__name__ == "Mesh"]
    assert meshes and all(m.extension() == ".obj" for m in meshes)
    assert list(tmp_path.glob("meshes/*.obj"))
    collision = inspector.GetAllGeometryIds(Role.kProximity)
    robot_geometries = [g for g in collision if inspector.GetName(g).endswith(tuple(f"_contact_{k}" for k in range(16)))]
    assert len(robot_geometries) == sum(len(f.contact_points) for f in info.feet.values())
    pairs = inspector.GetCollisionCandidates()
    robot_set = set(robot_geometries)
    assert not any(a in robot_set and b in robot_set for a, b in pairs)
    # Standing: the soles on the ground and the CoM over the middle of the feet.
    context = plant.CreateDefaultContext()
    com = plant.CalcCenterOfMassPositionInWorld(context)
    assert np.linalg.norm(com[:2]) < 2e-3
    assert com[2] == pytest.approx(info.com_height)


@pytest.mark.parametrize("name", UPSTREAM)
def test_scenarios_scale_to_the_robot(name):
    """A built-in scenario (written for our humanoid) resolved for another robot: lengths scale
    with the standing CoM height, forces with the mass."""
    base, info = robot_info("humanoid"), robot_info(name)
    ours, theirs = load_scenario("walk_push_lateral"), load_scenario("walk_push_lateral", robot=name)
    ratio = info.com_height / base.com_height
    assert theirs.robot == name
    assert theirs.walking.step_length == pytest.approx(ratio * ours.walking.step_length)
    assert theirs.controller.dz_vrp == pytest.approx(info.com_height)
    assert theirs.pushes[0].force_N[1] == pytest.approx(ours.pushes[0].force_N[1] * info.mass / base.mass)


@pytest.fixture(scope="module")
def runs():
    return ScenarioRuns()


def _com_drift(result):
    com = result.logs["com"][:, :2]
    return float(np.linalg.norm(com - com[0], axis=1).max())


@pytest.mark.parametrize("name", UPSTREAM)
def test_stands_still(runs, name):
    result = simulate(load_scenario("stand", robot=name), duration_s=2.0)
    assert not result.fell
    assert _com_drift(result) < 0.005
    assert int(result.logs["qp_failures"][-1, 0]) == 0


@pytest.mark.slow
@pytest.mark.parametrize("name", UPSTREAM)
def test_stand_ten_seconds(runs, name):
    result = runs("stand", name)
    assert not result.fell
    assert _com_drift(result) < 0.005


@pytest.mark.slow
@pytest.mark.parametrize("name", UPSTREAM)
def test_walks_forward(runs, name):
    result = runs("walk_forward", name)
    assert not result.fell
    planned = np.linalg.norm(result.plan.footsteps[-1].position[:2] - result.logs["com"][0, :2])
    walked = np.linalg.norm(result.logs["com"][-1, :2] - result.logs["com"][0, :2])
    assert walked >= max(0.8 * planned, 0.8), (walked, planned)
    assert result.stance_slip() < 0.01
    assert result.landing_errors().max() < 0.005
    assert result.dcm_error()[0] <= 0.01


@pytest.mark.slow
@pytest.mark.parametrize("scenario", ["walk_turn", "walk_sideways"])
@pytest.mark.parametrize("name", UPSTREAM)
def test_turns_and_side_steps(runs, name, scenario):
    assert not runs(scenario, name).fell


@pytest.mark.slow
@pytest.mark.parametrize("direction", [1.0, -1.0])
@pytest.mark.parametrize("name", UPSTREAM)
def test_lateral_push_in_mid_swing_survived_with_step_adjustment(name, direction):
    """0.25 N s/kg at the base, sideways, in the middle of a left swing (walk_push_lateral's
    timing), both ways: caught by moving the footsteps."""
    scenario = load_scenario("walk_push_lateral", robot=name)
    push = scenario.pushes[0]
    push.force_per_kg = [0.0, direction * 0.25 / push.duration_s, 0.0]
    result = simulate(scenario, duration_s=push.start_s + 3.0)
    assert not result.fell
    assert np.abs(result.logs["dv_adj"]).max() > 0.02  # the footsteps did move


@pytest.mark.slow
@pytest.mark.parametrize("name", UPSTREAM)
def test_sustained_push_survived_with_the_observer(runs, name):
    result = runs("stand_sustained_push", name)
    assert not result.fell
    weight = 9.81 * result.robot.mass
    assert result.scenario.pushes[0].force_N[0] == pytest.approx(0.15 * weight, rel=0.01)
    peak = np.argmax(result.logs["push_force"][:, 0])
    assert result.logs["perturbation_force"][peak, 0] == pytest.approx(0.15 * weight, rel=0.1)


@pytest.mark.parametrize("name", UPSTREAM)
def test_robot_gains_replace_those_tuned_for_another_robot(name):
    """The push scenarios set pelvis_weight 2 for our humanoid; resolved for a robot whose
    description states its own, the robot's wins; on the humanoid the scenario's stays."""
    from dcm_drake.robots import load_robot_description

    stated = load_robot_description(name).whole_body
    theirs = load_scenario("walk_push_lateral", robot=name).controller.whole_body
    ours = load_scenario("walk_push_lateral").controller.whole_body
    assert ours.pelvis_weight == 2.0
    for field, value in stated.items():
        assert getattr(theirs, field) == value
    if "pelvis_weight" not in stated:
        assert theirs.pelvis_weight == 2.0


@pytest.mark.parametrize("name", ["humanoid", *UPSTREAM])
def test_every_builtin_scenario_builds_for_every_robot(name):
    """Resolved for the robot, each built-in scenario's plan is within the robot's reach and its
    diagram builds (the simulations of the walking ones are the slow tests above)."""
    from dcm_drake.diagram import build_walking_diagram
    from dcm_drake.scenarios import builtin_scenarios

    for scenario_name in builtin_scenarios():
        build_walking_diagram(load_scenario(scenario_name, robot=name))


@pytest.mark.parametrize("name", UPSTREAM)
def test_a_sweep_over_robots_resolves_the_scenario_for_each(name):
    from dcm_drake.sweep import make_spec, setting_scenario

    spec = make_spec(load_scenario("walk_push_lateral"), {"robot": ["humanoid", name]})
    ours, theirs = (setting_scenario(spec, setting) for setting in spec.settings())
    assert (ours.robot, theirs.robot) == ("humanoid", name)
    assert theirs.walking.step_length == pytest.approx(load_scenario("walk_push_lateral", robot=name).walking.step_length)
    assert theirs.walking.step_length != pytest.approx(ours.walking.step_length)
