#!/usr/bin/python3
"""No job can wedge the server. Against one real taskseq-server: files in its model root
that would block a reader (a FIFO, /dev/zero) are refused at once; twenty slow jobs with 1 s
deadlines, each beside a normal job, stop soon after their deadline while every normal job
gets its usual tour; health stays SERVING; SIGTERM stops the server within its grace. Then
the token: a blank one refuses to start, and the bearer scheme is case-insensitive."""

import argparse
import os
import signal
import subprocess
import tempfile
import threading
import time

import taskseq_stubs
from taskseq_stubs import check

GRACE_S = 5


def main():
    parser = argparse.ArgumentParser()
    for flag in ("--server", "--proto", "--examples"):
        parser.add_argument(flag, required=True)
    args = parser.parse_args()

    with tempfile.TemporaryDirectory() as tmp:
        stubs = taskseq_stubs.load(args.proto, tmp)
        grpc, jobs, pb, rpc = stubs.grpc, stubs.jobs, stubs.pb, stubs.rpc
        with open(os.path.join(args.examples, "planar_rr.json")) as f:
            planar = stubs.json_format.Parse(f.read(), jobs.SolveJob())
        root = os.path.join(tmp, "models")
        os.makedirs(root)
        os.mkfifo(os.path.join(root, "fifo.urdf"))
        os.mkfifo(os.path.join(root, "fifo.yaml"))
        os.symlink("/dev/zero", os.path.join(root, "zero.urdf"))

        def solve(stub, job, timeout, metadata=None):
            """(code, result or details, seconds)."""
            start = time.monotonic()
            try:
                result = None
                for event in stub.Solve(iter([pb.SolveRequest(job=job)]), timeout=timeout,
                                        metadata=metadata):
                    if event.HasField("result"):
                        result = event.result
                return grpc.StatusCode.OK, result, time.monotonic() - start
            except grpc.RpcError as e:
                return e.code(), e.details(), time.monotonic() - start

        server, address = taskseq_stubs.start_server(
            args.server, ["--log-level", "warn", "--model-root", root, "--stuck-s", "2",
                          "--grace-s", str(GRACE_S)])
        try:
            channel = grpc.insecure_channel(address)
            stub = rpc.PlannerStub(channel)
            health = channel.unary_unary("/grpc.health.v1.Health/Check")

            # Reading a FIFO blocks until someone writes; /dev/zero never ends.
            for field, name in (("robot.urdf.path", "fifo.urdf"), ("scene_path", "fifo.yaml"),
                                ("robot.urdf.path", "zero.urdf")):
                job = jobs.SolveJob()
                job.CopyFrom(planar)
                if field == "scene_path":
                    job.scene_path = name
                else:
                    job.robot.urdf.path = name
                code, details, seconds = solve(stub, job, timeout=30)
                print(f"{field} = {name}: {code.name} in {seconds:.2f} s: {details}")
                check(code == grpc.StatusCode.INVALID_ARGUMENT, f"{name}: got {code}")
                # The link to /dev/zero leaves the root, and is refused as such first.
                check("is not a regular file" in details or "outside the model root" in details,
                      details)
                check(seconds < 5, f"{name}: took {seconds:.1f} s")

            code, reference, _ = solve(stub, planar, timeout=120)
            check(code == grpc.StatusCode.OK, f"the reference solve: {code}")

            # Slow on purpose, each in its own way: the finest resolution allowed, a large
            # roadmap, a thorough GTSP with a long budget on a larger job.
            fine = jobs.SolveJob()
            fine.CopyFrom(planar)
            fine.options.resolution = 1e-4
            big_roadmap = jobs.SolveJob()
            big_roadmap.CopyFrom(planar)
            big_roadmap.options.roadmap.nodes = 400_000
            thorough = jobs.SolveJob()
            thorough.CopyFrom(planar)
            thorough.options.gtsp_mode = jobs.GTSP_MODE_THOROUGH
            thorough.options.gtsp_time_limit_s = 1000
            for copy in range(1, 8):
                for t in planar.tasks:
                    moved = thorough.tasks.add()
                    moved.CopyFrom(t)
                    moved.id = f"{t.id}/{copy}"
                    moved.pose.position.x += 1e-3 * copy
            slow = [fine, big_roadmap, thorough]

            def idle_after(deadline):
                """Seconds past `deadline` until the server runs no solve."""
                while stub.GetServerInfo(pb.GetServerInfoRequest(), timeout=10).running_solves:
                    time.sleep(0.005)
                return time.monotonic() - deadline

            lags = []
            for i in range(20):
                outcome = {}

                def hostile():
                    outcome["slow"] = solve(stub, slow[i % len(slow)], timeout=1.0)

                started = time.monotonic()
                thread = threading.Thread(target=hostile)
                thread.start()
                code, result, _ = solve(stub, planar, timeout=120)
                check(code == grpc.StatusCode.OK, f"round {i}: the normal job: {code}")
                check(abs(result.cost - reference.cost) < 1e-9,
                      f"round {i}: cost {result.cost} instead of {reference.cost}")
                thread.join()
                slow_code = outcome["slow"][0]
                check(slow_code == grpc.StatusCode.DEADLINE_EXCEEDED,
                      f"round {i}: the slow job: {slow_code}")
                lags.append(idle_after(started + 1.0))
            lags.sort()
            print(f"20 slow jobs, 1 s deadlines: the server idle {lags[len(lags) // 2] * 1e3:.0f} "
                  f"ms (median), {lags[-1] * 1e3:.0f} ms (worst) after the deadline; every "
                  f"normal job {reference.cost:.4f} rad")
            # The stuck bar is 2 s; a prompt stop is far below it.
            check(lags[-1] < 1.0, f"a slow job ran on {lags[-1]:.2f} s past its deadline")
            check(health(b"", timeout=10) == b"\x08\x01", "health: not SERVING")
            channel.close()
        finally:
            start = time.monotonic()
            server.send_signal(signal.SIGTERM)
            status = server.wait(timeout=60)
        stopped = time.monotonic() - start
        print(f"SIGTERM: exit {status} after {stopped:.2f} s")
        check(status == 0 and stopped < GRACE_S, f"exit {status} after {stopped:.1f} s")

        # A solve still running when the grace runs out is cancelled, and the log says so: an
        # operator must see that a client lost its tour to the shutdown.
        log_path = os.path.join(tmp, "grace.log")
        with open(log_path, "w") as log:
            server, address = taskseq_stubs.start_server(
                args.server, ["--log-level", "warn", "--grace-s", "1"], stderr=log)
        try:
            with grpc.insecure_channel(address) as channel:
                stub = rpc.PlannerStub(channel)
                outcome = {}
                thread = threading.Thread(
                    target=lambda: outcome.update(slow=solve(stub, thorough, timeout=120)))
                thread.start()
                while not stub.GetServerInfo(pb.GetServerInfoRequest(),
                                             timeout=10).running_solves:
                    time.sleep(0.01)
                start = time.monotonic()
                server.send_signal(signal.SIGTERM)
                status = server.wait(timeout=60)
                stopped = time.monotonic() - start
                thread.join(timeout=30)
        finally:
            if server.poll() is None:
                server.kill()
        with open(log_path) as f:
            logged = f.read()
        warning = [line for line in logged.splitlines() if "grace ran out" in line]
        print(f"SIGTERM during a solve, --grace-s 1: exit {status} after {stopped:.2f} s; the "
              f"client got {outcome['slow'][0].name}; logged: {warning}")
        # A sanitizer's report or an abort's message is in the log: show its end.
        check(status == 0 and 1.0 <= stopped < 5.0,
              f"exit {status} after {stopped:.1f} s; the server's log ends:\n{logged[-8000:]}")
        check(not thread.is_alive(), "the cancelled solve's call did not end")
        check(outcome["slow"][0] != grpc.StatusCode.OK, "the cut-off solve reported a tour")
        check(len(warning) == 1 and "still running (1)" in warning[0], logged)

        # A blank token would turn authentication off: the server refuses to start.
        blank = os.path.join(tmp, "blank.token")
        with open(blank, "w") as f:
            f.write("  \n")
        for flags, env in ((["--token-file", blank], None),
                           ([], {**os.environ, "TASKSEQ_TOKEN": ""})):
            run = subprocess.run([args.server, "--listen", "127.0.0.1:0", *flags], env=env,
                                 capture_output=True, text=True, timeout=30)
            print(f"blank token ({'file' if flags else 'environment'}): exit {run.returncode}: "
                  f"{run.stderr.strip()}")
            check(run.returncode == 2 and "empty" in run.stderr, run.stderr)

        # The scheme is case-insensitive (RFC 7235); the token is not.
        token = os.path.join(tmp, "good.token")
        with open(token, "w") as f:
            f.write("s3cret\n")
        server, address = taskseq_stubs.start_server(
            args.server, ["--log-level", "warn", "--token-file", token])
        try:
            with grpc.insecure_channel(address) as channel:
                stub = rpc.PlannerStub(channel)
                for value, ok in (("Bearer s3cret", True), ("bearer s3cret", True),
                                  ("BEARER s3cret", True), ("Bearer S3CRET", False),
                                  ("s3cret", False)):
                    try:
                        stub.GetServerInfo(pb.GetServerInfoRequest(), timeout=10,
                                           metadata=[("authorization", value)])
                        got = True
                    except grpc.RpcError as e:
                        check(e.code() == grpc.StatusCode.UNAUTHENTICATED, f"{value}: {e.code()}")
                        got = False
                    check(got == ok, f"authorization {value!r}: {'accepted' if got else 'refused'}")
        finally:
            server.send_signal(signal.SIGTERM)
            server.wait(timeout=30)
    print("wedge: OK")


if __name__ == "__main__":
    main()
