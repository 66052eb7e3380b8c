"""Assemble the MuJoCo model of a Layout: arm, table, floor, lights, cameras, objects.

World frame = robot base frame: x forward (towards the user), y left, z up, the table top
at z = 0 and the FR3's base at the origin. Rendering is set up for speed on a CPU
(DESIGN.md §4): no anti-aliasing, no shadows; reflections are switched off per renderer.
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco

from leracs.scene.layout import Layout
from leracs.sim.appearance import AppearanceConfig, apply_appearance
from leracs.sim.arm import ARM_JOINTS, HOME_KEY, load_fr3_spec
from leracs.sim.cameras import CAMERA_SPECS
from leracs.sim.errors import SimError
from leracs.sim.objects import BuiltObject, build_object

#: Physics step (s).
TIMESTEP_S = 0.002
#: Table: top at z = 0, from behind the robot to the user's side (m).
TABLE_X_M = (-0.30, 1.00)
TABLE_Y_M = (-0.80, 0.80)
TABLE_THICKNESS_M = 0.04
TABLE_HEIGHT_M = 0.75
TABLE_RGBA = (0.62, 0.56, 0.48, 1.0)
FLOOR_RGBA = (0.30, 0.32, 0.35, 1.0)
TABLE_BODY = "asset_table"
FLOOR_GEOM = "asset_floor"
#: Largest image the offscreen buffer takes (pixels).
MAX_IMAGE_SIZE = (1280, 960)


@dataclass(frozen=True)
class BuiltScene:
    spec: mujoco.MjSpec
    objects: tuple[BuiltObject, ...]


def build_scene(layout: Layout, appearance: AppearanceConfig | None = None) -> BuiltScene:
    """The MjSpec of *layout* and what was built for each of its objects (not compiled);
    *appearance* changes its lights and paint (see :mod:`leracs.sim.appearance`)."""
    spec = load_fr3_spec()
    spec.modelname = f"leracs_{layout.setting}_{layout.seed}"
    _options(spec)
    _visual(spec)
    _table_and_floor(spec)
    _lights(spec)
    _cameras(spec)
    objects = tuple(build_object(spec, obj) for obj in layout.objects)
    if appearance is not None:
        apply_appearance(spec, appearance)
    return BuiltScene(spec, objects)


def compile_scene(scene: BuiltScene) -> mujoco.MjModel:
    """Compile the spec and fill the ``home`` keyframe with the layout's poses."""
    try:
        model = scene.spec.compile()
    except ValueError as exc:
        raise SimError(f"the tabletop model does not compile: {exc}") from None
    key = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_KEY, HOME_KEY)
    if key < 0:
        raise SimError(f"the FR3 model has no '{HOME_KEY}' keyframe")
    # The shipped key lists only the arm; the objects' entries are padded with qpos0
    # (their layout poses). Drawers start at their layout opening.
    arm_adr = [int(model.jnt_qposadr[model.joint(j).id]) for j in ARM_JOINTS]
    assert arm_adr == list(range(len(ARM_JOINTS))), "arm joints must come first in qpos"
    for built in scene.objects:
        if built.joint is not None and built.spec.open_m:
            adr = int(model.jnt_qposadr[model.joint(built.joint).id])
            model.key_qpos[key, adr] = built.spec.open_m
    return model


def _options(spec: mujoco.MjSpec) -> None:
    spec.option.timestep = TIMESTEP_S
    spec.option.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    # Elliptic friction cones with a high impratio keep grasped blocks from slipping.
    spec.option.cone = mujoco.mjtCone.mjCONE_ELLIPTIC
    spec.option.impratio = 3.0


def _visual(spec: mujoco.MjSpec) -> None:
    visual = spec.visual
    visual.global_.offwidth, visual.global_.offheight = MAX_IMAGE_SIZE
    visual.quality.offsamples = 0
    visual.quality.shadowsize = 0
    visual.headlight.ambient = [0.35, 0.35, 0.35]
    visual.headlight.diffuse = [0.25, 0.25, 0.25]
    visual.headlight.specular = [0.0, 0.0, 0.0]
    visual.map.znear = 0.005
    visual.map.zfar = 10.0


def _table_and_floor(spec: mujoco.MjSpec) -> None:
    x0, x1 = TABLE_X_M
    y0, y1 = TABLE_Y_M
    spec.add_material(name="mat_table", rgba=list(TABLE_RGBA), specular=0.05, shininess=0.05)
    spec.add_material(name="mat_floor", rgba=list(FLOOR_RGBA), specular=0.0, shininess=0.0)
    table = spec.worldbody.add_body(name=TABLE_BODY)
    half_t = TABLE_THICKNESS_M / 2
    table.add_geom(
        name=TABLE_BODY,
        type=mujoco.mjtGeom.mjGEOM_BOX,
        pos=[(x0 + x1) / 2, (y0 + y1) / 2, -half_t],
        size=[(x1 - x0) / 2, (y1 - y0) / 2, half_t],
        material="mat_table",
        friction=[0.8, 0.005, 0.0001],
    )
    leg_h = (TABLE_HEIGHT_M - TABLE_THICKNESS_M) / 2
    for i, (lx, ly) in enumerate(((x0, y0), (x0, y1), (x1, y0), (x1, y1))):
        sx = 0.04 if lx == x0 else -0.04
        sy = 0.04 if ly == y0 else -0.04
        table.add_geom(
            name=f"{TABLE_BODY}/leg{i}",
            type=mujoco.mjtGeom.mjGEOM_BOX,
            pos=[lx + sx, ly + sy, -TABLE_THICKNESS_M - leg_h],
            size=[0.025, 0.025, leg_h],
            material="mat_table",
            contype=0,
            conaffinity=0,
            group=2,
        )
    spec.worldbody.add_geom(
        name=FLOOR_GEOM,
        type=mujoco.mjtGeom.mjGEOM_PLANE,
        pos=[0.0, 0.0, -TABLE_HEIGHT_M],
        size=[4.0, 4.0, 0.1],
        material="mat_floor",
    )


def _lights(spec: mujoco.MjSpec) -> None:
    spec.add_texture(
        name="tex_sky",
        type=mujoco.mjtTexture.mjTEXTURE_SKYBOX,
        builtin=mujoco.mjtBuiltin.mjBUILTIN_GRADIENT,
        rgb1=[0.86, 0.88, 0.92],
        rgb2=[0.55, 0.60, 0.68],
        width=64,
        height=64,
    )
    for name, pos, direction, diffuse in (
        ("light_key", [0.9, 0.4, 2.0], [-0.3, -0.2, -1.0], 0.55),
        ("light_fill", [0.2, -0.6, 1.8], [0.15, 0.3, -1.0], 0.25),
    ):
        spec.worldbody.add_light(
            name=name,
            type=mujoco.mjtLightType.mjLIGHT_DIRECTIONAL,
            pos=pos,
            dir=direction,
            diffuse=[diffuse] * 3,
            specular=[0.0, 0.0, 0.0],
            ambient=[0.0, 0.0, 0.0],
            castshadow=False,
        )


def _cameras(spec: mujoco.MjSpec) -> None:
    for camera in CAMERA_SPECS.values():
        parent = spec.worldbody if camera.body is None else spec.body(camera.body)
        if parent is None:
            raise SimError(f"camera {camera.name} is mounted on {camera.body}, which the model lacks")
        parent.add_camera(
            name=camera.name,
            pos=list(camera.pos_m),
            quat=list(camera.quat_wxyz()),
            fovy=camera.fovy_deg,
        )
