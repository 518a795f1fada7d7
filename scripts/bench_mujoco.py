"""MuJoCo playing the project's exported kick on the project's own HOAP-1 URDF: the cross-check
and the yardstick of scripts/bench_mujoco.sh (which installs MuJoCo into a virtual environment,
exports the trajectory and runs this).

    python bench_mujoco.py URDF EXPORT_DIR RUNS

The scene is the project's (evaluator/sim): the robot's root free, placed at the trajectory's
first waist pose and lowered until its lowest sole point touches the floor; position servos on
every joint with the `hoap1` gains (1000 N·m/rad, 20 N·m·s/rad, 9 N·m; the kick plans under the
5 rad/s top speed, so the speed limit does not act); the toy ball (radius 35 mm, 50 g, friction
0.8, rolling resistance as an angular damping of 2.1 /s) 5 mm ahead of the right toe; a 2 ms
step. It plays the joint trajectory, holds the last frame 0.5 s, then rolls the ball to rest with
the robot still simulated, and prints one JSON line: the CPU seconds of the robot's steps (the
median of RUNS), the steps, whether the robot stood, and the ball's distance r.
"""

import json
import statistics
import sys
import time

import mujoco
import numpy as np

DT = 0.002
HOLD_S = 0.5
KP, KV, TORQUE = 1000.0, 20.0, 9.0
BALL_R, BALL_M, BALL_FRICTION, BALL_DAMPING, TOE_GAP = 0.035, 0.05, 0.8, 2.1, 0.005
LINK_FRICTION = 1.0


def read_csv(path):
    with open(path) as f:
        header = f.readline().strip().split(",")
        rows = np.array([[float(x) for x in line.split(",")] for line in f if line.strip()])
    return header, rows


def build(urdf, joint_names):
    spec = mujoco.MjSpec.from_file(urdf)
    spec.option.timestep = DT
    spec.option.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    spec.compiler.discardvisual = False
    root = spec.worldbody.first_body()
    root.add_freejoint()
    for geom in spec.geoms:
        geom.friction = [LINK_FRICTION, 0.005, 0.0001]
    floor = spec.worldbody.add_geom()
    floor.type = mujoco.mjtGeom.mjGEOM_PLANE
    floor.size = [5, 5, 0.1]
    floor.friction = [LINK_FRICTION, 0.005, 0.0001]
    ball = spec.worldbody.add_body()
    ball.name = "ball"
    ball.add_freejoint()
    g = ball.add_geom()
    g.type = mujoco.mjtGeom.mjGEOM_SPHERE
    g.size = [BALL_R, 0, 0]
    g.mass = BALL_M
    g.friction = [BALL_FRICTION, 0.005, 0.0001]
    for name in joint_names:
        a = spec.add_actuator()
        a.name = name
        a.target = name
        a.trntype = mujoco.mjtTrn.mjTRN_JOINT
        a.set_to_position(kp=KP, kv=KV)
        a.forcelimited = True
        a.forcerange = [-TORQUE, TORQUE]
    return spec.compile()


def place(model, data, waist, q0, joint_names):
    mujoco.mj_resetData(model, data)
    data.qpos[0:3] = waist[:3]
    data.qpos[3:7] = waist[3:7]
    for name, q in zip(joint_names, q0):
        data.qpos[model.joint(name).qposadr[0]] = q
    mujoco.mj_kinematics(model, data)
    ball_body = model.body("ball").id
    robot_geoms = [i for i in range(model.ngeom) if model.geom_bodyid[i] not in (0, ball_body)]
    lowest = min(box_corners(model, data, i)[:, 2].min() for i in robot_geoms)
    data.qpos[2] -= lowest
    mujoco.mj_kinematics(model, data)
    toe = box_corners(model, data, model.body("r_foot").id, body=True)
    ball = model.joint(model.body("ball").jntadr[0]).qposadr[0]
    data.qpos[ball:ball + 3] = [toe[:, 0].max() + TOE_GAP + BALL_R, toe[:, 1].mean(), BALL_R]
    data.qpos[ball + 3:ball + 7] = [1, 0, 0, 0]
    data.ctrl[:] = q0
    mujoco.mj_forward(model, data)


def box_corners(model, data, index, body=False):
    geoms = [i for i in range(model.ngeom) if model.geom_bodyid[i] == index] if body else [index]
    corners = []
    for i in geoms:
        half = model.geom_size[i]
        for sx in (-1, 1):
            for sy in (-1, 1):
                for sz in (-1, 1):
                    local = np.array([sx * half[0], sy * half[1], sz * half[2]])
                    corners.append(data.geom_xpos[i] + data.geom_xmat[i].reshape(3, 3) @ local)
    return np.array(corners)


def ball_damping(model, data):
    body = model.body("ball").id
    dof = model.body_dofadr[body]
    inertia = 0.4 * BALL_M * BALL_R**2
    # A free joint's angular velocity is in the body's frame; the applied torque in the world's.
    omega = data.xmat[body].reshape(3, 3) @ data.qvel[dof + 3:dof + 6]
    data.xfrc_applied[body, 3:6] = -BALL_DAMPING * inertia * omega


def play(model, data, frames, hold_steps):
    """The robot's steps; CPU seconds of them and whether the robot stood."""
    waist_body = model.body("waist").id
    start = time.process_time()
    for q in frames:
        data.ctrl[:] = q
        ball_damping(model, data)
        mujoco.mj_step(model, data)
    for _ in range(hold_steps):
        ball_damping(model, data)
        mujoco.mj_step(model, data)
    cpu = time.process_time() - start
    up = data.xmat[waist_body].reshape(3, 3)[2, 2]
    return cpu, bool(up > np.cos(0.5))


def roll(model, data, start_x):
    ball = model.body("ball").id
    dof = model.body_dofadr[ball]
    for _ in range(30_000):
        ball_damping(model, data)
        mujoco.mj_step(model, data)
        if np.linalg.norm(data.qvel[dof:dof + 3]) < 1e-3:
            break
    return float(data.xpos[ball][0] - start_x)


def main():
    urdf, export, runs = sys.argv[1], sys.argv[2], int(sys.argv[3])
    header, joints = read_csv(f"{export}/joints.csv")
    names = [h[: -len("_rad")] for h in header[1:] if h.endswith("_rad")]
    frames = joints[:, 1 : 1 + len(names)]
    _, waist = read_csv(f"{export}/waist.csv")
    model = build(urdf, names)
    data = mujoco.MjData(model)
    hold = round(HOLD_S / DT)
    cpus = []
    for _ in range(runs):
        place(model, data, waist[0, 1:], frames[0], names)
        start_x = float(data.xpos[model.body("ball").id][0])
        cpu, stood = play(model, data, frames, hold)
        cpus.append(cpu)
    r = roll(model, data, start_x)
    print(json.dumps({
        "mujoco": mujoco.__version__,
        "robot_steps": len(frames) + hold,
        "cpu_s_median": statistics.median(cpus),
        "cpu_s_all": cpus,
        "stood": stood,
        "ball_distance_m": r,
    }))


if __name__ == "__main__":
    main()
