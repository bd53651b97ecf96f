#!/usr/bin/python3
"""Hostile input, as a table: each entry goes through the CLI in process and through the CLI
against a real taskseq-server, and must get its exit code (2: bad input) and a one-line
message naming the field. Malformed protobuf goes to the server directly. After all of it
the server still solves."""

import argparse
import copy
import json
import os
import signal
import subprocess
import tempfile

import taskseq_stubs

LINK = ("<link name='{name}'><collision><geometry><box size='0.1 0.1 0.1'/></geometry>"
        "</collision></link>")
JOINT = ("<joint name='{name}' type='revolute'><parent link='{parent}'/><child link='{child}'/>"
         "<axis xyz='0 0 1'/><limit lower='-3' upper='3' effort='1' velocity='1'/></joint>")


def urdf(links, joints, mesh=None):
    body = "".join(LINK.format(name=l) for l in links)
    if mesh is not None:
        body += (f"<link name='m'><collision><geometry><mesh filename='{mesh}'/></geometry>"
                 "</collision></link>")
        joints = joints + [("jm", "base", "m")]
    body += "".join(JOINT.format(name=n, parent=p, child=c) for n, p, c in joints)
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

        def robot_job(xml):
            # Each entry writes its own URDF beside the job file when it runs.
            return {"urdf": xml,
                    "job": {"robot": {"urdf": {"path": "robot.urdf"}},
                            "tasks": [{"id": "a", "pose": {"position": {"x": 0.3}}}]}}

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
             "tasks[1].pose.rotation: quaternion norm is 0"),
            ("unnormalised quaternion", job_with(lambda j: j["tasks"][1]["pose"].update(
                orientation={"w": 2})), "tasks[1].pose.rotation: quaternion norm is 2"),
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
             "robot.urdf: mesh '../outside.stl': the path escapes the model root"),
            ("absolute mesh path",
             robot_job(urdf(["base", "l1", "tool0"], chain, mesh="/etc/passwd")),
             "mesh '/etc/passwd'"),
            ("oversized mesh", robot_job(urdf(["base", "l1", "tool0"], chain, mesh="big.stl")),
             "67108865 bytes, more than it may have (64 MiB)"),
        ]

        server, address = taskseq_stubs.start_server(args.server, ["--log-level", "warn"])
        failures = []
        try:
            for name, job, expected in table:
                path = os.path.join(tmp, "job.json")
                if isinstance(job, dict) and "urdf" in job:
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
                    ok = (run.returncode == 2 and lines and
                          lines[-1].startswith("taskseq solve: ") and expected in lines[-1])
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
            if still.returncode != 0 or server.poll() is not None:
                failures.append("the server no longer solves")
        finally:
            server.send_signal(signal.SIGTERM)
            server.wait(timeout=30)
        if failures:
            raise AssertionError("failed: " + ", ".join(failures))
    print("hostile input: OK")


if __name__ == "__main__":
    main()
