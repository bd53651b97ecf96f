#!/usr/bin/env python3
"""Writes the robot example jobs (ur5_table.json, ur5_shelf.json, ur5_shelf_2pi.json,
ur5_cage.json, ur5_cage_2pi.json, kr5_panel.json, panda_table.json).

Each is a taskseq.v1.SolveJob in JSON: a URDF robot from examples/robots, box obstacles for
the cell, and a grid of task poses on a work surface with the tool axis normal to it and
free to turn about that axis. Run from anywhere: python3 examples/generate_robot_jobs.py

With --scale DIR it writes instead the UR5 table job at 261, 842, 2,982 and 9,913 tasks
(grids of 20 x 15 to 125 x 95, robot paths absolute) into DIR, for robot_bench --scale DIR.
"""
import json
import math
import os
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
DOWN = {"x": 1.0, "y": 0.0, "z": 0.0, "w": 0.0}  # tool z axis along world -z
S = math.sqrt(0.5)
UR5_HOME = [0.0, -1.57, 1.57, -1.57, -1.57, 0.0]


def box(name, centre, size):
    return {"name": name, "box": {"size": dict(zip("xyz", size))},
            "pose": {"position": dict(zip("xyz", centre))}}


def grid(xs, ys, z, keep=lambda x, y: True):
    return [(x, y, z) for x in xs for y in ys if keep(x, y)]


def linspace(a, b, n):
    return [a + (b - a) * i / (n - 1) for i in range(n)]


def tasks(points, orientation, step, prefix):
    return [{"id": f"{prefix}{i:03d}",
             "pose": {"position": dict(zip("xyz", p)), "orientation": orientation},
             "free_axis_step": step} for i, p in enumerate(points)]


def ur5_table(n_x=11, n_y=10, name="ur5_table", robots="robots"):
    # A UR5 on a 0.91 m pedestal drills a table in front of it. The TCP sits 0.2 m out of
    # tool0, past the force sensor and gripper; targets are approach poses 5 cm above the holes.
    top = 0.78
    fixtures = [(0.50, -0.15), (0.62, 0.22)]
    clear = lambda x, y: all(math.hypot(x - fx, y - fy) > 0.09 for fx, fy in fixtures)
    points = grid(linspace(0.36, 0.72, n_x), linspace(-0.42, 0.42, n_y), top + 0.05, clear)
    return {
        "name": name,
        "robot": {"urdf": {"path": f"{robots}/ur5/ur5.urdf",
                           "srdf_path": f"{robots}/ur5/ur5.srdf",
                           "base_link": "base_link", "tip_link": "tool0",
                           "tcp": {"position": {"z": 0.20}}}},
        "obstacles": [
            box("pedestal", (0, 0, 0.45), (0.2, 0.2, 0.9)),
            box("table", (0.55, 0, top - 0.025), (0.5, 1.1, 0.05)),
            box("fixture_a", (fixtures[0][0], fixtures[0][1], top + 0.06), (0.08, 0.08, 0.12)),
            box("fixture_b", (fixtures[1][0], fixtures[1][1], top + 0.06), (0.08, 0.08, 0.12)),
            box("back_panel", (0.95, 0, top + 0.3), (0.02, 1.2, 0.6)),
        ],
        "tasks": tasks(points, DOWN, math.pi / 4, "hole"),
        "home": UR5_HOME,
    }


def quaternion_product(a, b):
    ax, ay, az, aw = a
    bx, by, bz, bw = b
    return (aw * bx + ax * bw + ay * bz - az * by, aw * by - ax * bz + ay * bw + az * bx,
            aw * bz + ax * by - ay * bx + az * bw, aw * bw - ax * bx - ay * by - az * bz)


def tilted(base, tilt_y, tilt_z):
    # `base` turned by tilt_y about the world y axis and tilt_z about the world z axis [rad].
    about_y = (0.0, math.sin(tilt_y / 2), 0.0, math.cos(tilt_y / 2))
    about_z = (0.0, 0.0, math.sin(tilt_z / 2), math.cos(tilt_z / 2))
    q = quaternion_product(about_z, quaternion_product(about_y, base))
    return dict(zip("xyzw", q))


def ur5_job(name, obstacles, targets, limit, home=None):
    # The table cell's UR5 (TCP 0.2 m out of tool0) with `obstacles`; every joint in
    # [-limit, limit] when `limit` is given, else the URDF's limits.
    job = {
        "name": name,
        "robot": {"urdf": {"path": "robots/ur5/ur5.urdf",
                           "srdf_path": "robots/ur5/ur5.srdf",
                           "base_link": "base_link", "tip_link": "tool0",
                           "tcp": {"position": {"z": 0.20}}}},
        "obstacles": obstacles,
        "tasks": targets,
    }
    if home is not None:
        job["home"] = home
    if limit is not None:
        job["joint_limits"] = [{"lower": -limit, "upper": limit} for _ in range(6)]
    return job


def ur5_shelf(limit=None, name="ur5_shelf"):
    # The table cell's UR5 reaches into a three-board shelf in front of it, with boxes
    # standing on the boards between the targets. Tool orientations vary: the approach axis
    # points into the shelf, tilted up to 0.3 rad up or down and to either side (a fixed
    # pattern, so the job is the same every time); no free tool axis.
    boards = [0.80, 1.08, 1.36]
    into_shelf = (0.0, S, 0.0, S)  # tool z axis along world +x
    jobs = []
    i = 0
    for level, z in enumerate(boards):
        for depth, x in enumerate([0.50, 0.58]):
            for y in linspace(-0.32, 0.32, 17):
                tilt_y = 0.3 * math.sin(1.7 * i + 0.4 * level)
                tilt_z = 0.3 * math.sin(2.3 * i + 1.1 * depth)
                jobs.append({"id": f"slot{i:03d}",
                             "pose": {"position": {"x": x, "y": y, "z": z + 0.10},
                                      "orientation": tilted(into_shelf, tilt_y, tilt_z)}})
                i += 1
    obstacles = [box("pedestal", (0, 0, 0.45), (0.2, 0.2, 0.9)),
                 box("shelf_back", (0.86, 0, 1.1), (0.02, 0.9, 0.9)),
                 box("shelf_left", (0.72, 0.44, 1.1), (0.3, 0.02, 0.9)),
                 box("shelf_right", (0.72, -0.44, 1.1), (0.3, 0.02, 0.9))]
    for level, z in enumerate(boards):
        obstacles.append(box(f"board_{level}", (0.72, 0, z - 0.015), (0.3, 0.9, 0.03)))
        for k, y in enumerate([-0.36, 0.0, 0.36]):
            obstacles.append(box(f"object_{level}_{k}", (0.80, y, z + 0.06), (0.08, 0.06, 0.12)))
    return ur5_job(name, obstacles, jobs, limit)


def ur5_cage(limit=None, name="ur5_cage"):
    # The table cell's UR5 inside a guard cage: rails on four posts around it and overhead,
    # and two posts at the front corners between three work tables (front, left, right), so
    # a move from one table to the next swings round a post under the roof. Tools point down,
    # tilted up to 0.3 rad and turned about their axis (a fixed pattern); no free tool axis.
    top = 0.78
    zones = [  # (xs, ys) of each table's targets
        (linspace(0.40, 0.66, 6), linspace(-0.30, 0.30, 6)),
        (linspace(-0.34, 0.22, 8), linspace(0.46, 0.62, 4)),
        (linspace(-0.34, 0.22, 8), linspace(-0.62, -0.46, 4)),
    ]
    targets = []
    i = 0
    for xs, ys in zones:
        for x in xs:
            for y in ys:
                tilt_y = 0.3 * math.sin(1.3 * i)
                tilt_z = 1.2 * math.sin(0.7 * i + 0.5)
                targets.append({"id": f"pick{i:03d}",
                                "pose": {"position": {"x": x, "y": y, "z": top + 0.06},
                                         "orientation": tilted((1.0, 0.0, 0.0, 0.0), tilt_y, tilt_z)}})
                i += 1
    obstacles = [box("pedestal", (0, 0, 0.45), (0.2, 0.2, 0.9)),
                 box("table_front", (0.55, 0, top - 0.02), (0.36, 0.8, 0.04)),
                 box("table_left", (-0.06, 0.56, top - 0.02), (0.72, 0.28, 0.04)),
                 box("table_right", (-0.06, -0.56, top - 0.02), (0.72, 0.28, 0.04)),
                 box("post_front_left", (0.52, 0.52, 1.25), (0.05, 0.05, 0.94)),
                 box("post_front_right", (0.52, -0.52, 1.25), (0.05, 0.05, 0.94)),
                 box("roof", (0.0, 0.0, 1.95), (1.7, 1.7, 0.04))]
    for sx in (-1, 1):
        for sy in (-1, 1):
            obstacles.append(box(f"post_{sx:+d}{sy:+d}", (0.85 * sx, 0.85 * sy, 1.0),
                                 (0.05, 0.05, 2.0)))
    for z in (1.1, 1.6):
        obstacles += [box(f"rail_front_{z}", (0.85, 0, z), (0.04, 1.7, 0.04)),
                      box(f"rail_back_{z}", (-0.85, 0, z), (0.04, 1.7, 0.04)),
                      box(f"rail_left_{z}", (0, 0.85, z), (1.7, 0.04, 0.04)),
                      box(f"rail_right_{z}", (0, -0.85, z), (1.7, 0.04, 0.04))]
    return ur5_job(name, obstacles, targets, limit, home=UR5_HOME)


def kr5_panel():
    # A KR5 sixx R650 drills a vertical panel in front of it. Its URDF (from DART) is y-up:
    # root_pose turns it z-up with the base at the origin. The TCP is a 0.1 m drill along
    # the flange axis (the palm's x axis).
    points = [(0.52, y, z) for z in linspace(0.20, 0.55, 6) for y in linspace(-0.22, 0.22, 7)]
    into_panel = {"x": 0.0, "y": S, "z": 0.0, "w": S}  # tool z axis along world +x
    return {
        "name": "kr5_panel",
        "robot": {"urdf": {"path": "robots/kr5/kr5.urdf", "base_link": "base_link",
                           "tip_link": "palm",
                           "root_pose": {"position": {"z": 0.5},
                                         "orientation": {"x": S, "y": 0, "z": 0, "w": S}},
                           "tcp": {"position": {"x": 0.10},
                                   "orientation": {"x": 0, "y": S, "z": 0, "w": S}}}},
        "obstacles": [
            box("floor", (0, 0, -0.03), (2.0, 2.0, 0.05)),
            box("panel", (0.54, 0, 0.4), (0.02, 0.7, 0.7)),
        ],
        "tasks": tasks(points, into_panel, math.pi / 2, "hole"),
    }


def panda_table():
    # A Panda picks from a table it stands on; the free joint is panda_joint7.
    points = grid(linspace(0.35, 0.65, 6), linspace(-0.3, 0.3, 5), 0.06,
                  lambda x, y: not (0.45 < x < 0.55 and abs(y) < 0.08))
    return {
        "name": "panda_table",
        "robot": {"urdf": {"path": "robots/panda/panda.urdf",
                           "srdf_path": "robots/panda/panda.srdf",
                           "tip_link": "panda_grasptarget",
                           "ik": {"free_joint": "panda_joint7", "free_joint_step": 0.5,
                                  "numeric_starts": 8}}},
        "obstacles": [
            box("table", (0.4, 0, -0.027), (1.2, 1.2, 0.05)),
            box("bin_divider", (0.5, 0, 0.05), (0.06, 0.12, 0.1)),
        ],
        "tasks": tasks(points, DOWN, math.pi / 2, "pick"),
    }


def write(job, file):
    with open(os.path.join(HERE, file), "w") as out:
        json.dump(job, out, indent=1)
        out.write("\n")


def write_scale_jobs(folder):
    os.makedirs(folder, exist_ok=True)
    robots = os.path.join(HERE, "robots")
    for n_x, n_y, tag in [(20, 15, 300), (40, 25, 1000), (70, 51, 3000), (125, 95, 10000)]:
        write(ur5_table(n_x, n_y, f"ur5_table_{tag}", robots),
              os.path.join(os.path.abspath(folder), f"ur5_table_{tag}.json"))


if __name__ == "__main__":
    if len(sys.argv) == 3 and sys.argv[1] == "--scale":
        write_scale_jobs(sys.argv[2])
        sys.exit(0)
    if len(sys.argv) != 1:
        sys.exit("usage: generate_robot_jobs.py [--scale DIR]")
    write(ur5_table(), "ur5_table.json")
    write(ur5_shelf(), "ur5_shelf.json")
    write(ur5_shelf(2 * math.pi, "ur5_shelf_2pi"), "ur5_shelf_2pi.json")
    write(ur5_cage(), "ur5_cage.json")
    write(ur5_cage(2 * math.pi, "ur5_cage_2pi"), "ur5_cage_2pi.json")
    write(kr5_panel(), "kr5_panel.json")
    write(panda_table(), "panda_table.json")
    # The benchmark's job sizes.
    for n_x, n_y, tag in [(6, 5, 25), (8, 7, 50), (11, 10, 100), (16, 14, 200)]:
        write(ur5_table(n_x, n_y, f"ur5_table_{tag}", "../../examples/robots"),
              f"../bench/data/ur5_table_{tag}.json")
