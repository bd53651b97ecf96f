#!/usr/bin/python3
"""Hostile input, as a table: each entry goes through the CLI in process and through the CLI
against a real taskseq-server, and must get its exit code (2: bad input) and a one-line
message naming the field. Malformed protobuf goes to the server directly. After all of it
the server still solves."""

import argparse
import copy
import json
import math
import os
import signal
import struct
import subprocess
import tempfile

import taskseq_stubs

LINK = ("<link name='{name}'><collision><geometry>{geometry}</geometry>"
        "</collision></link>")
BOX = "<box size='0.1 0.1 0.1'/>"
JOINT = ("<joint name='{name}' type='revolute'><parent link='{parent}'/><child link='{child}'/>"
         "<origin xyz='0.5 0 0'/><axis xyz='0 0 1'/>"
         "<limit lower='-{limit}' upper='{limit}' effort='1' velocity='1'/>{extra}</joint>")


def triangle_dae():
    """One triangle in COLLADA: fuzz_robot_upload's seed, after its first byte (which picks
    the format there)."""
    seed = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "fuzz", "corpus",
                        "robot_upload", "triangle.dae")
    with open(seed) as f:
        return f.read()[1:]


def urdf(links, joints, mesh=None, geometry=None, limit="3", extra=""):
    """A URDF of box links; `geometry` replaces the second link's; `extra` goes in the last
    joint."""
    body = "".join(LINK.format(name=l, geometry=geometry if i == 1 and geometry else BOX)
                   for i, l in enumerate(links))
    if mesh is not None:
        body += (f"<link name='m'><collision><geometry><mesh filename='{mesh}'/></geometry>"
                 "</collision></link>")
        joints = joints + [("jm", "base", "m")]
    body += "".join(JOINT.format(name=n, parent=p, child=c, limit=limit,
                                 extra=extra if i == len(joints) - 1 else "")
                    for i, (n, p, c) in enumerate(joints))
    return f"<robot name='r'>{body}</robot>"


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--cli", required=True)
    parser.add_argument("--server", required=True)
    parser.add_argument("--examples", required=True)
    args = parser.parse_args()
    with open(os.path.join(args.examples, "planar_rr.json")) as f:
        planar = json.load(f)

    with tempfile.TemporaryDirectory() as tmp:
        def job_with(edit):
            job = copy.deepcopy(planar)
            edit(job)
            return job

        def robot_job(xml, path="robot.urdf", setup=None, ik=None, srdf=None):
            # Each entry writes its own URDF beside the job file when it runs (or `setup`
            # makes what `path` names).
            robot = {"path": path, **({"ik": ik} if ik else {}),
                     **({"srdfPath": srdf} if srdf else {})}
            return {"urdf": xml, "setup": setup,
                    "job": {"robot": {"urdf": robot},
                            "tasks": [{"id": "a", "pose": {"position": {"x": 0.3}}}]}}

        def fifo(path):
            if not os.path.exists(path):
                os.mkfifo(path)

        def dev_zero_link(path):
            if not os.path.lexists(path):
                os.symlink("/dev/zero", path)

        def folder(path):
            os.makedirs(path, exist_ok=True)

        def fan_stl(triangles):
            """A binary STL of `triangles` thin triangles fanned around the origin."""
            out = bytearray(80) + struct.pack("<I", triangles)
            for i in range(triangles):
                a, b = 0.001 * i, 0.001 * (i + 1)
                out += struct.pack("<12fH", 0, 0, 1, 0, 0, 0, math.cos(a), math.sin(a), 0,
                                   math.cos(b), math.sin(b), 0, 0)
            return bytes(out)

        def many_meshes(path):
            # 51 collision elements through one 20,000-triangle mesh: 1,020,000 to check.
            body = "".join("<collision><geometry><mesh filename='fan.stl'/></geometry>"
                           "</collision>" for _ in range(51))
            with open(path, "w") as f:
                f.write(urdf(["base", "l1", "tool0"], chain).replace(
                    "<link name='tool0'>", "<link name='tool0'>" + body, 1))
            with open(os.path.join(os.path.dirname(path), "fan.stl"), "wb") as f:
                f.write(fan_stl(20000))

        def with_file(name, content, mesh=None):
            """A setup writing the usual URDF (one link colliding through `mesh`, if given)
            and `name` beside it."""
            def setup(path):
                with open(path, "w") as f:
                    f.write(urdf(["base", "l1", "tool0"], chain, mesh=mesh))
                target = os.path.join(os.path.dirname(path), name)
                os.makedirs(os.path.dirname(target), exist_ok=True)
                with open(target, "w") as f:
                    f.write(content)
            return setup

        def with_mesh(name, content):
            """A setup writing the URDF with one link colliding through mesh `name`, and it."""
            return with_file(name, content, mesh=name)

        def options(**edit):
            return job_with(lambda j: j["options"].update(edit))

        def limits(value):
            return job_with(lambda j: j.update(
                jointLimits=[{"lower": -value, "upper": value}] * 2))

        def task(i):
            return {"id": str(i), "pose": {"position": {"x": 1.0, "y": 1.0}}, "positionOnly": True}

        with open(os.path.join(tmp, "big.stl"), "wb") as f:
            f.truncate((64 << 20) + 1)
        chain = [("j1", "base", "l1"), ("j2", "l1", "tool0")]
        table = [
            ("malformed JSON", "{not json", "job:"),
            ("NaN", job_with(lambda j: j["tasks"][0]["pose"]["position"].update(x="NaN")),
             "tasks[0].pose"),
            ("infinity",
             job_with(lambda j: j["tasks"][3]["pose"]["position"].update(y="Infinity")),
             "tasks[3].pose"),
            ("zero quaternion", job_with(lambda j: j["tasks"][1]["pose"].update(
                orientation={"x": 0, "y": 0, "z": 0, "w": 0})),
             "tasks[1].pose.orientation: quaternion norm is 0"),
            ("unnormalised quaternion", job_with(lambda j: j["tasks"][1]["pose"].update(
                orientation={"w": 2})), "tasks[1].pose.orientation: quaternion norm is 2"),
            ("empty job", job_with(lambda j: j.update(tasks=[])), "tasks: the job has no tasks"),
            ("100,001 tasks", job_with(lambda j: j.update(tasks=[task(i) for i in range(100001)])),
             "at most 100000"),
            ("duplicate ids", job_with(lambda j: j["tasks"][2].update(id="0")), "duplicate"),
            ("home outside the limits", job_with(lambda j: j.update(home=[9.0, 0.0])), "home"),
            ("lower > upper", job_with(lambda j: j["jointLimits"][1].update(lower=1, upper=0)),
             "joint_limits[1]: lower 1 > upper 0"),
            ("URDF with a loop",
             robot_job(urdf(["base", "l1", "tool0"], chain + [("j3", "tool0", "l1")])),
             "robot.urdf"),
            ("URDF with a missing parent",
             robot_job(urdf(["base", "l1", "tool0"], [("j1", "nowhere", "l1")] + chain[1:])),
             "robot.urdf"),
            ("mesh path with ..",
             robot_job(urdf(["base", "l1", "tool0"], chain, mesh="../outside.stl")),
             "robot.urdf.path: mesh '../outside.stl': the path escapes the model root"),
            ("absolute mesh path",
             robot_job(urdf(["base", "l1", "tool0"], chain, mesh="/etc/passwd")),
             "mesh '/etc/passwd'"),
            ("oversized mesh", robot_job(urdf(["base", "l1", "tool0"], chain, mesh="big.stl")),
             "67108865 bytes, more than it may have (64 MiB)"),
            # Mesh files that crashed Debian's assimp or made it allocate until memory ran out
            # (fuzz_robot_upload). In process the files are the user's and COLLADA is read,
            # after its numbers are checked; the server reads none without --read-collada.
            ("COLLADA with a word among indices",
             robot_job(None, setup=with_mesh("bad.dae", triangle_dae().replace("0 1 2</p>", "arm 2</p>"))),
             ("mesh 'bad.dae': <p> holds 'arm', not a number",
              "mesh 'bad.dae': COLLADA collision meshes are not read here")),
            ("COLLADA array without a count",
             robot_job(None, setup=with_mesh("bad.dae", triangle_dae().replace(' count="9"', ""))),
             ("mesh 'bad.dae': <float_array> has no count",
              "mesh 'bad.dae': COLLADA collision meshes are not read here")),
            ("OFF mesh with a face past its vertices",
             robot_job(None, setup=with_mesh("bad.off", "OFF\n4 2 0\n0 0 0\n0 0 1 2\n3 0 1 3\n")),
             "mesh 'bad.off': format 'off' is not read (STL, COLLADA .dae, OBJ)"),
            # Each of these once crashed, hung or wedged a solve (issue "Hostile input").
            ("maxNeighbours 2^31-1", options(roadmap={"maxNeighbours": 2147483647}),
             "options.roadmap.max_neighbours: must be in 0..1000"),
            ("threads 10000", options(threads=10000), "options.threads: must be in 0..256"),
            ("resolution 1e-12", options(resolution=1e-12),
             "options.resolution: must be 0 (default) or in 0.0001..0.1 rad"),
            ("resolution 1e308", options(resolution=1e308),
             "options.resolution: must be 0 (default) or in 0.0001..0.1 rad"),
            ("correlation radius NaN", options(correlation={"radius": "NaN"}),
             "options.correlation.radius: must be in 0..1e+06"),
            ("unknown method", options(method=7), "options.method: unknown value 7"),
            ("unknown GTSP mode", options(gtspMode=9), "options.gtsp_mode: unknown value 9"),
            ("joint limits +-1e3", limits(1e3), "joint_limits[0]: limits must be within +-100"),
            ("joint limits +-1e308", limits(1e308),
             "joint_limits[0]: limits must be within +-100"),
            ("joint limits +-50", limits(50.0), "more than a revolute joint may turn"),
            ("10,001 obstacles",
             job_with(lambda j: j.update(obstacles=[j["obstacles"][0]] * 10001)),
             "obstacles: 10001 (with the scene's), at most 10000"),
            ("an empty task id", job_with(lambda j: j["tasks"][0].update(id="")),
             "tasks[0].id: required"),
            ("a 1,000-byte task id", job_with(lambda j: j["tasks"][0].update(id="x" * 1000)),
             "tasks[0].id: 1000 bytes, at most 256"),
            ("URDF 60,000 elements deep",
             robot_job("<robot name='r'>" + "<a>" * 60000 + "</a>" * 60000 + "</robot>"),
             "urdf: elements nest more than 100 deep"),
            ("URDF limits +-1e5", robot_job(urdf(["base", "l1", "tool0"], chain, limit="1e5")),
             "limits must be within +-100"),
            ("sphere radius inf",
             robot_job(urdf(["base", "l1", "tool0"], chain, geometry="<sphere radius='inf'/>")),
             "link 'l1': 1 of its 1 <collision> elements could not be read"),
            ("cylinder radius NaN", robot_job(urdf(["base", "l1", "tool0"], chain,
                                                   geometry="<cylinder radius='nan' length='1'/>")),
             "link 'l1': 1 of its 1 <collision> elements could not be read"),
            ("mimic joint", robot_job(urdf(["base", "l1", "tool0"], chain,
                                           extra="<mimic joint='j1'/>")),
             "joint 'j2': mimics joint 'j1'"),
            ("unknown IK solver",
             robot_job(urdf(["base", "l1", "tool0"], chain), ik={"solver": 9}),
             "robot.urdf.ik.solver: unknown value 9"),
            ("a FIFO as the URDF", robot_job(None, "fifo.urdf", fifo),
             "robot.urdf.path 'fifo.urdf': is not a regular file"),
            ("a folder as the URDF", robot_job(None, "folder.urdf", folder),
             "robot.urdf.path 'folder.urdf': is a folder, not a file"),
            ("/dev/zero as the URDF", robot_job(None, "zero.urdf", dev_zero_link),
             "robot.urdf.path 'zero.urdf': is not a regular file"),
            ("a NUL in the URDF path", robot_job(None, "robot.urdf\u0000.txt", lambda p: None),
             "the path holds a NUL byte"),
            ("a 1 MiB URDF path", robot_job(None, "x" * (1 << 20), lambda p: None),
             "robot.urdf.path 'xxxxxxxx"),
            ("a folder as the SRDF", robot_job(None, setup=with_file("folder.srdf/x", ""),
                                               srdf="folder.srdf"),
             "is a folder, not a file"),
            ("SRDF 100,000 elements deep",
             robot_job(None, setup=with_file("deep.srdf", "<robot name='r'>" + "<a>" * 100000 +
                                             "</a>" * 100000 + "</robot>"), srdf="deep.srdf"),
             "srdf: elements nest more than 100 deep"),
            ("a folder as the scene", job_with(lambda j: j.update(scenePath=tmp)),
             f"scene_path '{tmp}': is a folder, not a file"),
            ("box size -1",
             robot_job(urdf(["base", "l1", "tool0"], chain, geometry="<box size='-1 1 1'/>")),
             "link 'l1': collision[0]: box size must be > 0"),
            ("meshes over 1,000,000 triangles", robot_job(None, setup=many_meshes),
             "the robot's meshes would have more than 1000000 triangles"),
        ]

        server, address = taskseq_stubs.start_server(args.server, ["--log-level", "warn"])
        failures = []
        try:
            for name, job, expected in table:
                path = os.path.join(tmp, "job.json")
                if isinstance(job, dict) and "urdf" in job:
                    if job["setup"] is not None:
                        job["setup"](os.path.join(tmp, job["job"]["robot"]["urdf"]["path"]))
                    else:
                        with open(os.path.join(tmp, "robot.urdf"), "w") as f:
                            f.write(job["urdf"])
                    job = job["job"]
                with open(path, "w") as f:
                    f.write(job if isinstance(job, str) else json.dumps(job))
                for where, extra in (("in process", ["--cache-dir", "none"]),
                                     ("server", ["--server", address])):
                    run = subprocess.run([args.cli, "solve", path] + extra, capture_output=True,
                                         text=True, timeout=300)
                    # Progress lines may come first; the error is the last line, whole.
                    lines = run.stderr.strip().splitlines()
                    want = expected if isinstance(expected, str) else \
                        expected[0 if where == "in process" else 1]
                    # One line, short even when it echoes a 1 MiB path.
                    ok = (run.returncode == 2 and lines and len(lines[-1]) < 2048 and
                          lines[-1].startswith("taskseq solve: ") and want in lines[-1])
                    print(f"{'ok ' if ok else 'BAD'} {name} ({where}): exit {run.returncode}: "
                          f"{lines[-1] if lines else ''}"[:200])
                    if not ok:
                        failures.append(f"{name} ({where})")
            gtsp = subprocess.run([args.cli, "gtsp", os.path.join(tmp, "x.gtsp")],
                                  capture_output=True, text=True)
            print(f"{'ok ' if gtsp.returncode == 2 else 'BAD'} missing GTSP file: exit "
                  f"{gtsp.returncode}: {gtsp.stderr.strip()}")
            if gtsp.returncode != 2:
                failures.append("missing GTSP file")

            # Malformed protobuf, straight to the server.
            import grpc
            channel = grpc.insecure_channel(address)
            raw = channel.stream_stream("/taskseq.v1.Planner/Solve",
                                        request_serializer=lambda m: m,
                                        response_deserializer=lambda m: m)
            try:
                list(raw(iter([b"\xff\xff\xff\xff\x0f"]), timeout=30))
                failures.append("malformed protobuf was accepted")
            except grpc.RpcError as e:
                print(f"ok  malformed protobuf (server): {e.code().name}: {e.details()}")
            unary = channel.unary_unary("/taskseq.v1.Planner/UploadRobot",
                                        request_serializer=lambda m: m,
                                        response_deserializer=lambda m: m)
            try:
                unary(b"\x0a\xff\xff\xff", timeout=30)
                failures.append("a malformed upload was accepted")
            except grpc.RpcError as e:
                # gRPC itself answers a message it cannot decode; our handler never sees it.
                print(f"ok  malformed protobuf upload (server): {e.code().name} "
                      f"(from gRPC's decoder): {e.details()!r}")
            channel.close()
            still = subprocess.run([args.cli, "solve", os.path.join(args.examples,
                                    "planar_rr.json"), "--server", address],
                                   capture_output=True, text=True, timeout=300)
            # Its usual tour: nothing that came before left a mark on it.
            if still.returncode != 0 or server.poll() is not None or \
                    "cost 18.2180 rad" not in still.stdout:
                failures.append(f"the server no longer solves as before: {still.stdout.strip()}")
            else:
                print(f"ok  the server still solves: {still.stdout.strip()}")
        finally:
            server.send_signal(signal.SIGTERM)
            server.wait(timeout=30)
        if failures:
            raise AssertionError("failed: " + ", ".join(failures))
    print("hostile input: OK")


if __name__ == "__main__":
    main()
