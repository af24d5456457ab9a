"""Scenes for the arm-planning benchmark (`bench/plan_arms.py`): the Franka Panda (hand, its
MoveIt SRDF) from ../shared/robots before a table, a shelf and a bookcase, and two UR5s
facing each other; each as a cspace task over every arm joint (radians), written by code.

    python3 bench/arm_scenes.py OUT_DIR      # writes OUT_DIR/<scene>/task.toml
"""
import os
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
ROBOTS = os.path.join(os.path.dirname(ROOT), "shared", "robots")

PANDA = """robot = "{r}/franka_description/robots/panda/panda.urdf.xacro"
xacro_args = {{ hand = "true" }}
angles = "rad"
safe_distance = 0.01
point_spacing = 0.01
sampling = "surface"
[collision]
srdf = "{r}/panda_moveit_config/config/panda.srdf.xacro"
"""

UR5S = """angles = "rad"
safe_distance = 0.01
point_spacing = 0.01
sampling = "surface"
[[robot]]
description = "{r}/ur_description/urdf/ur5.xacro"
prefix = "l_"
srdf = "{r}/ur5_moveit_config/config/ur5.srdf"
xacro_args = {{ name = "ur5" }}
[[robot]]
description = "{r}/ur_description/urdf/ur5.xacro"
prefix = "r_"
base = {{ xyz = [1.0, 0, 0], rpy = [0, 0, 3.14159265] }}
srdf = "{r}/ur5_moveit_config/config/ur5.srdf"
xacro_args = {{ name = "ur5" }}
"""

# Boxes: name, size (m), centre (m). The Panda stands at the origin facing +x.
TABLE = [("table", (0.7, 1.4, 0.04), (0.55, 0.0, -0.02))]
SHELF = TABLE + [
    ("shelf_board", (0.3, 0.9, 0.02), (0.62, 0.0, 0.42)),
    ("shelf_back", (0.02, 0.9, 0.8), (0.78, 0.0, 0.4)),
]
BOOKCASE = TABLE + [
    ("board_low", (0.3, 1.0, 0.02), (0.62, 0.0, 0.25)),
    ("board_mid", (0.3, 1.0, 0.02), (0.62, 0.0, 0.5)),
    ("board_high", (0.3, 1.0, 0.02), (0.62, 0.0, 0.75)),
    ("post_left", (0.3, 0.02, 1.0), (0.62, 0.5, 0.5)),
    ("post_mid", (0.3, 0.02, 1.0), (0.62, 0.0, 0.5)),
    ("post_right", (0.3, 0.02, 1.0), (0.62, -0.5, 0.5)),
    ("back", (0.02, 1.0, 1.0), (0.78, 0.0, 0.5)),
    ("crate", (0.25, 0.25, 0.25), (0.1, 0.45, 0.125)),
    ("wall", (1.4, 0.02, 1.0), (0.1, -0.6, 0.5)),
]
UR5_TABLE = [("table", (1.6, 0.8, 0.04), (0.5, 0.0, -0.03))]

PANDA_JOINTS = [f"panda_joint{k}" for k in range(1, 8)]
UR5_JOINTS = ["shoulder_pan_joint", "shoulder_lift_joint", "elbow_joint", "wrist_1_joint",
              "wrist_2_joint", "wrist_3_joint"]

SCENES = {
    "panda-table": (PANDA, TABLE, PANDA_JOINTS),
    "panda-shelf": (PANDA, SHELF, PANDA_JOINTS),
    "panda-bookcase": (PANDA, BOOKCASE, PANDA_JOINTS),
    "ur5-pair": (UR5S, UR5_TABLE, [p + j for p in ("l_", "r_") for j in UR5_JOINTS]),
}


def task_text(scene):
    head, boxes, joints = SCENES[scene]
    text = head.format(r=ROBOTS)
    for name, size, xyz in boxes:
        text += f'[[obstacle]]\nname = "{name}"\nshape = "box"\nsize = {list(size)}\nxyz = {list(xyz)}\n'
    # Every joint's full range: the axis's start and end default to the joint's limits.
    for joint in joints:
        text += f'[[axis]]\njoint = "{joint}"\nstep = 0.5\n'
    return text


def write(out, scene):
    d = os.path.join(out, scene)
    os.makedirs(d, exist_ok=True)
    task = os.path.join(d, "task.toml")
    with open(task, "w") as f:
        f.write(task_text(scene))
    return task


if __name__ == "__main__":
    if not os.path.isdir(ROBOTS):
        sys.exit(f"{ROBOTS} is absent: the benchmark needs ../shared/robots")
    for scene in SCENES:
        print(write(sys.argv[1], scene))
