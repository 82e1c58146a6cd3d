"""MuJoCo side-by-side of glissade's `physics_step` bench (benches/physics_step.rs).

Measures the wall time of one 1 ms physics step of the same scene in MuJoCo: the project's
own Aliengo (assets/aliengo.urdf) standing on a 20 degree lunar ramp under a joint PD
(tau = 300 (q_target - q) - 8 qdot, computed in Python every step, as glissade's bench
computes its PD in every iteration). The point is a reference figure for glissade's
rapier-based step on the same machine, not a MuJoCo benchmark in its own right.

Scene (MuJoCo's world frame is glissade's ramp frame): the plane z = 0 is the ramp surface,
x points downhill along it, y to the left, z along the surface normal; gravity is
1.625 (sin 20deg, 0, -cos 20deg) m/s^2, so downhill is +x. The trunk starts at identity
orientation (facing downhill, like glissade's StartState::on_ramp) 0.342 m above the plane.

MuJoCo's soft contacts let a loaded foot creep: with the defaults the standing robot slides
downhill at about 10 mm/s (friction 1.0 against tan 20deg = 0.36), which the sanity line
reports as foot drift. --noslip N adds MuJoCo's noslip post-solver (N iterations), which
stops the creep at extra cost; the default 0 is MuJoCo's own default.

--actuator-pd computes the same PD inside MuJoCo instead (each joint's actuator with gain kp
and affine bias -kp q - kd qdot, the control being the target angle) and times
`mj_step(m, d, nstep)`, so that no Python runs between steps: MuJoCo's engine alone. The
default (PD in Python every step) is the comparison issue #14 defined.

Usage: step.py [--steps N] [--noslip N] [--actuator-pd] [--check]
Prints `mujoco_step_us=<us>` on a line of its own, then the MuJoCo version and a sanity line.
"""

import argparse
import math
import time
import xml.etree.ElementTree as ET
from pathlib import Path

import mujoco
import numpy as np

REPO = Path(__file__).resolve().parents[2]
URDF = REPO / "assets" / "aliengo.urdf"

SLOPE = math.radians(20.0)
G = 1.625
DT = 1e-3
KP, KD = 300.0, 8.0
TARGET = {"HAA": 0.0, "HFE": 0.9, "KFE": -1.8}  # rad, by the joint name's suffix
START_HEIGHT = 0.342  # m, trunk origin above the plane (as glissade's bench)
SETTLE_STEPS = 2000
LEGS = ("LF", "RF", "LH", "RH")


def urdf_dynamics(path):
    """{joint name: (damping, friction, armature)} from the URDF's <dynamics> tags."""
    out = {}
    for j in ET.parse(path).getroot().iter("joint"):
        d = j.find("dynamics")
        if d is not None:
            out[j.get("name")] = tuple(float(d.get(k, 0.0)) for k in ("damping", "friction", "armature"))
    return out


def build(noslip_iterations=0, actuator_pd=False):
    """Compiles the scene; returns (model, importer's own (damping, frictionloss, armature))."""
    spec = mujoco.MjSpec.from_file(str(URDF))
    # The URDF writes the mesh as a bare file name beside it; point meshdir at assets/ so
    # that the mesh is found whatever the working directory.
    spec.compiler.meshdir = str(URDF.parent)

    dyn = urdf_dynamics(URDF)
    imported = {}
    for j in spec.joints:
        imported[j.name] = (float(j.damping[0]), float(j.frictionloss), float(j.armature))
        # Set all three explicitly (the importer drops armature, see the report in --check).
        damping, friction, armature = dyn[j.name]
        j.damping = [damping, 0.0, 0.0]
        j.frictionloss = friction
        j.armature = armature
        # Joint range and actfrcrange (+-effort) come from <limit>; glissade clamps its
        # torques to the same effort limits, so both are kept.
        actuator = spec.add_actuator(name=j.name, target=j.name, trntype=mujoco.mjtTrn.mjTRN_JOINT,
                                     gear=[1, 0, 0, 0, 0, 0],
                                     ctrllimited=mujoco.mjtLimited.mjLIMITED_FALSE)
        if actuator_pd:
            # force = kp ctrl - kp q - kd qdot: the PD, with the target angle as the control.
            actuator.gaintype = mujoco.mjtGain.mjGAIN_FIXED
            actuator.gainprm[0] = KP
            actuator.biastype = mujoco.mjtBias.mjBIAS_AFFINE
            actuator.biasprm[0:3] = [0.0, -KP, -KD]

    spec.body("trunk").add_freejoint(name="root")
    spec.body("trunk").pos = [0.0, 0.0, START_HEIGHT]

    # Robot geoms collide with the plane only: robot contype 1 / conaffinity 0, plane 0 / 1.
    for b in spec.bodies:
        for i, g in enumerate(b.geoms):
            g.name = f"{b.name}_{i}"
            g.contype, g.conaffinity = 1, 0
            g.friction = [1.0, 0.005, 0.0001]  # MuJoCo combines by max; 1.0 on both sides
    spec.worldbody.add_geom(name="ground", type=mujoco.mjtGeom.mjGEOM_PLANE, size=[0, 0, 1],
                            contype=0, conaffinity=1, friction=[1.0, 0.005, 0.0001])

    spec.option.timestep = DT
    spec.option.gravity = [G * math.sin(SLOPE), 0.0, -G * math.cos(SLOPE)]
    # Solver, cone, integrator, iterations: MuJoCo's defaults (Newton, pyramidal, Euler).
    spec.option.noslip_iterations = noslip_iterations
    return spec.compile(), imported


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--steps", type=int, default=20000, help="timed steps (default 20000)")
    ap.add_argument("--noslip", type=int, default=0, help="noslip iterations (default 0, MuJoCo's)")
    ap.add_argument("--actuator-pd", action="store_true",
                    help="the PD as MuJoCo actuators, steps timed in one mj_step(nstep) call")
    ap.add_argument("--check", action="store_true", help="print settled height and contact forces vs weight")
    args = ap.parse_args()

    m, imported = build(args.noslip, args.actuator_pd)
    d = mujoco.MjData(m)

    # Hinge joints in actuator order (actuator i drives joint i's DoF).
    jids = m.actuator_trnid[:, 0]
    qadr = m.jnt_qposadr[jids]
    vadr = m.jnt_dofadr[jids]
    names = [mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_JOINT, j) for j in jids]
    q_target = np.array([TARGET[n.split("_")[1]] for n in names])
    d.qpos[qadr] = q_target
    mujoco.mj_forward(m, d)
    feet = np.array([mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, f"{leg}_foot_0") for leg in LEGS])
    assert (feet >= 0).all(), "foot geoms not found"

    def python_pd_step():
        d.ctrl[:] = KP * (q_target - d.qpos[qadr]) - KD * d.qvel[vadr]
        mujoco.mj_step(m, d)

    def run(steps):
        if args.actuator_pd:
            d.ctrl[:] = q_target
            mujoco.mj_step(m, d, nstep=steps)
        else:
            for _ in range(steps):
                python_pd_step()

    run(SETTLE_STEPS)
    feet_before = d.geom_xpos[feet].copy()
    t0 = time.perf_counter()
    run(args.steps)
    elapsed = time.perf_counter() - t0
    drift = np.linalg.norm(d.geom_xpos[feet] - feet_before, axis=1).max()

    print(f"mujoco_step_us={elapsed / args.steps * 1e6:.2f}")
    print(f"mujoco_version={mujoco.__version__} solver={mujoco.mjtSolver(m.opt.solver).name} "
          f"cone={mujoco.mjtCone(m.opt.cone).name} integrator={mujoco.mjtIntegrator(m.opt.integrator).name} "
          f"noslip_iterations={m.opt.noslip_iterations} steps={args.steps} "
          f"pd={'mujoco-actuators' if args.actuator_pd else 'python'}")
    foot_contacts = sum(1 for c in d.contact[:d.ncon] if c.geom1 in feet or c.geom2 in feet)
    print(f"sanity: ncon={d.ncon} foot_contacts={foot_contacts} trunk_height_m={d.qpos[2]:.4f} "
          f"max_foot_drift_mm={drift * 1e3:.3f} ({drift / (args.steps * DT) * 1e3:.2f} mm/s) "
          f"slipped={'yes' if drift > 1e-3 else 'no'}")

    if args.check:
        mass = m.body_mass.sum()
        f = np.zeros(6)
        net = np.zeros(3)  # world-frame (= ramp-frame) sum of the foot contact forces on the robot
        for i, c in enumerate(d.contact[:d.ncon]):
            if c.geom1 in feet or c.geom2 in feet:
                mujoco.mj_contactForce(m, d, i, f)
                # f is in the contact frame (rows of c.frame; normal first, from geom1 to
                # geom2): the plane is geom1 here, so +f acts on the foot.
                sign = 1.0 if c.geom2 in feet else -1.0
                net += sign * c.frame.reshape(3, 3).T @ f[:3]
        w = mass * G
        print(f"check: mass_kg={mass:.3f} settled_trunk_height_m={d.qpos[2]:.4f} "
              f"trunk_quat={np.round(d.qpos[3:7], 4).tolist()}")
        print(f"check: foot normal force sum={net[2]:.3f} N vs m g cos20={w * math.cos(SLOPE):.3f} N "
              f"({(net[2] / (w * math.cos(SLOPE)) - 1) * 100:+.2f} %); along-slope sum={net[0]:.3f} N "
              f"vs -m g sin20={-w * math.sin(SLOPE):.3f} N; lateral={net[1]:.3f} N")
        print("check: URDF importer gave (damping, frictionloss, armature):",
              {k: v for k, v in imported.items() if k.startswith("LF_")}, "... (armature set explicitly)")


if __name__ == "__main__":
    main()
