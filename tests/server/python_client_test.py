#!/usr/bin/python3
"""An independent client: Python's grpcio with stubs generated from our proto now, against
a real taskseq-server process on a loopback port. It solves the planar job and checks the
tour, checks health and a bad request's status, then stops the server with SIGTERM and
restarts it on the same cache directory. It holds streams open as a cell controller does:
an idle stream holds no slot, a queued solve is told its place at once, a bad update is
rejected and the stream goes on, and an idle stream is ended naming the limit. Every solve's
progress is checked as a bar would draw it."""

import argparse
import math
import os
import queue
import shutil
import signal
import subprocess
import tempfile
import threading
import time

import taskseq_stubs
from taskseq_stubs import check


def start_server(binary, cache_dir, extra=(), env=None):
    return taskseq_stubs.start_server(binary, ["--cache-dir", cache_dir, "--grace-s", "2", *extra],
                                      env=env)


def stop_server(server):
    server.send_signal(signal.SIGTERM)
    code = server.wait(timeout=30)
    if code != 0:
        raise AssertionError(f"server exited with {code} after SIGTERM")


def list_services(channel, metadata=None):
    """Server reflection's list_services (field 7 of ServerReflectionRequest, an empty
    string), sent as raw bytes: the reply is returned raw."""
    reflect = channel.stream_stream("/grpc.reflection.v1alpha.ServerReflection/ServerReflectionInfo",
                                    request_serializer=lambda m: m,
                                    response_deserializer=lambda m: m)
    return b"".join(reflect(iter([b"\x3a\x00"]), timeout=10, metadata=metadata))


# The stages progress may name, as planner_service.proto documents them.
STAGES = {"queued", "roadmap", "ik", "correlation", "edge costs", "gtsp", "refine", "lift",
          "confirm", "done"}


def check_progress(progress):
    """A solve's progress events, as a client drawing a bar reads them."""
    check(progress, "progress events")
    check(all(p.stage in STAGES for p in progress),
          f"documented stages only: {sorted({p.stage for p in progress} - STAGES)}")
    overall = [p.overall for p in progress]
    check(all(b >= a for a, b in zip(overall, overall[1:])), f"overall only grows: {overall}")
    check(progress[-1].stage == "done" and overall[-1] == 1.0, "the last is done, overall 1")
    first_gtsp = next(i for i, p in enumerate(progress) if p.stage == "gtsp")
    check(not any(p.HasField("best_cost") for p in progress[:first_gtsp]),
          "no best cost before the GTSP finds a tour")
    check(all(p.HasField("best_cost") and p.best_cost > 0 for p in progress[first_gtsp:]),
          "a best cost on every event once there is a tour")


def solve(stub, pb, job, timeout=120):
    results = []
    accepted = []
    progress = []
    for event in stub.Solve(iter([pb.SolveRequest(job=job)]), timeout=timeout):
        if event.HasField("accepted"):
            accepted.append(event.accepted.job_id)
        if event.HasField("progress"):
            progress.append(event.progress)
        if event.HasField("result"):
            results.append(event.result)
    check(len(accepted) == 1 and accepted[0], "one accepted event with a job id")
    check(len(results) == 1, f"one result, got {len(results)}")
    check_progress(progress)
    return results[0]


def check_tour(result, job):
    check(len(result.stops) + len(result.unreachable) == len(job.tasks),
          "every task is a stop or reported unreachable")
    check(len(result.legs) == len(result.stops), "a closed tour: one leg per stop")
    total = 0.0
    for i, leg in enumerate(result.legs):
        check(len(leg.path) >= 2, f"leg {i} has a path")
        start = list(leg.path[0].values)
        end = list(leg.path[-1].values)
        here = list(result.stops[i].q.values)
        there = list(result.stops[(i + 1) % len(result.stops)].q.values)
        check(all(abs(a - b) < 1e-9 for a, b in zip(start, here)), f"leg {i} starts at its stop")
        check(all(abs(a - b) < 1e-9 for a, b in zip(end, there)), f"leg {i} ends at the next")
        total += leg.cost
    check(abs(total - result.cost) < 1e-9, "the cost is the sum of the legs")
    for u in result.unreachable:
        check(u.reason, f"unreachable task {u.task_id} has a reason")


class OpenStream:
    """A Solve stream that stays open for updates: requests come from a queue."""

    def __init__(self, stub, pb, job, timeout):
        self.pb = pb
        self.requests = queue.Queue()
        self.requests.put(pb.SolveRequest(job=job))
        self.requests.put(pb.SolveRequest(start=pb.StartSolve()))
        self.call = stub.Solve(iter(self.requests.get, None), timeout=timeout)

    def send(self, request):
        self.requests.put(request)

    def until(self, field):
        """Reads events until one carries `field`; returns it and the time it took."""
        start = time.monotonic()
        for event in self.call:
            if event.HasField(field):
                return event, time.monotonic() - start
        raise AssertionError(f"the stream ended before a {field} event")

    def close(self):
        self.requests.put(None)
        for _ in self.call:
            pass


def check_streams(args, jobs, pb, rpc, job):
    """Streams held open, with one solve slot (--max-concurrent 1)."""
    import grpc
    server, address = taskseq_stubs.start_server(
        args.server, ["--cache-dir", "none", "--max-concurrent", "1", "--idle-stream-s", "4"])
    try:
        channel = grpc.insecure_channel(address)
        stub = rpc.PlannerStub(channel)
        # 1. A stream that has its result and stays open holds no slot.
        held = OpenStream(stub, pb, job, timeout=120)
        first, _ = held.until("result")
        start = time.monotonic()
        try:
            other = solve(stub, pb, job, timeout=20)
        except grpc.RpcError as e:
            raise AssertionError(f"a solve beside an idle open stream: {e.code()}") from e
        beside = time.monotonic() - start
        check(abs(other.cost - first.result.cost) < 1e-9, "the same tour beside an open stream")
        print(f"python client: a solve beside an idle open stream took {beside:.2f} s")

        # 5. Bad updates are rejected by events naming the field; the stream goes on.
        duplicate = pb.SolveRequest(update=pb.TaskUpdate(add=[job.tasks[1]]))
        everything = pb.SolveRequest(update=pb.TaskUpdate(remove=[t.id for t in job.tasks]))
        unknown = pb.SolveRequest(update=pb.TaskUpdate(remove=["no-such-task"]))
        for number, (update, field) in enumerate(
                ((duplicate, "update.add[0].id"), (everything, "update.remove"),
                 (unknown, "update.remove[0]")), start=1):
            held.send(update)
            event, _ = held.until("update_rejected")
            check(event.update_rejected.update == number, f"rejected update {number}")
            check(event.update_rejected.message.startswith(field),
                  f"update {number}: {event.update_rejected.message}")
        held.send(pb.SolveRequest(update=pb.TaskUpdate(remove=[job.tasks[0].id])))
        event, _ = held.until("result")
        check(event.result.revision == 2, "the good update after three bad ones re-solved")
        named = [s.task_id for s in event.result.stops] + [u.task_id for u in event.result.unreachable]
        check(job.tasks[0].id not in named and len(named) == len(job.tasks) - 1,
              "revision 2 holds every task but the removed one")
        print("python client: 3 bad updates rejected by events, the 4th re-solved as revision 2")

        # 2. A queued solve is told so at once: `accepted` with its place.
        slow = jobs.SolveJob()
        slow.CopyFrom(job)
        slow.options.roadmap.nodes = 400000
        busy = OpenStream(stub, pb, slow, timeout=60)
        busy.until("started")
        waiting = OpenStream(stub, pb, job, timeout=60)
        event, first_event_s = waiting.until("accepted")
        check(event.accepted.queue_position == 1, f"queue position {event.accepted.queue_position}")
        check(first_event_s < 2.0, f"accepted after {first_event_s:.2f} s in the queue")
        busy.send(pb.SolveRequest(cancel=pb.CancelSolve()))
        try:
            busy.close()
        except grpc.RpcError as e:
            check(e.code() == grpc.StatusCode.CANCELLED, f"the slow solve: {e.code()}")
        event, _ = waiting.until("started")
        check(event.started.queued_seconds > 0, "started says how long it queued")
        waiting.until("result")
        waiting.close()
        print(f"python client: a queued solve got 'accepted' (place 1) after {first_event_s:.3f} s")

        # 1. (bounds) An idle stream is ended after --idle-stream-s, naming it.
        try:
            held.until("result")
            raise AssertionError("an idle stream sent another result")
        except grpc.RpcError as e:
            check(e.code() == grpc.StatusCode.DEADLINE_EXCEEDED, f"idle stream: {e.code()}")
            check("--idle-stream-s" in e.details(), f"idle stream: {e.details()}")
        channel.close()
    finally:
        stop_server(server)


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--server", required=True)
    parser.add_argument("--proto", required=True)
    parser.add_argument("--examples", required=True)
    args = parser.parse_args()

    with tempfile.TemporaryDirectory() as tmp:
        taskseq_stubs.generate(args.proto, tmp)
        import grpc
        from google.protobuf import json_format
        from taskseq.v1 import planner_pb2 as jobs
        from taskseq.v1 import planner_service_pb2 as pb
        from taskseq.v1 import planner_service_pb2_grpc as rpc

        with open(os.path.join(args.examples, "planar_rr.json")) as f:
            job = json_format.Parse(f.read(), jobs.SolveJob())
        # A coarser motion-check resolution: the same tour for a sixth of the checks.
        job.options.resolution = 0.05
        cache = os.path.join(tmp, "cache")
        server, address = start_server(args.server, cache)
        try:
            channel = grpc.insecure_channel(address)
            stub = rpc.PlannerStub(channel)
            health = channel.unary_unary("/grpc.health.v1.Health/Check",
                                         request_serializer=lambda m: m,
                                         response_deserializer=lambda m: m)
            check(health(b"", timeout=10) == b"\x08\x01", "health: SERVING")
            check(b"taskseq.v1.Planner" in list_services(channel), "reflection lists the Planner")

            result = solve(stub, pb, job)
            check_tour(result, job)
            # The planar benchmark's optimum is 18.13 rad; RoboTSP gets about 30.
            check(18.0 < result.cost < 20.0, f"cost {result.cost:.3f} near the optimum")
            print(f"python client: {len(result.stops)} stops, "
                  f"{len(result.unreachable)} unreachable, cost {result.cost:.4f} rad")

            bad = jobs.SolveJob()
            bad.CopyFrom(job)
            bad.tasks[0].pose.position.x = math.nan
            try:
                solve(stub, pb, bad)
                raise AssertionError("a NaN position was accepted")
            except grpc.RpcError as e:
                check(e.code() == grpc.StatusCode.INVALID_ARGUMENT, f"NaN: {e.code()}")
                check("tasks[0].pose" in e.details(), f"NaN: {e.details()}")
            channel.close()
        finally:
            stop_server(server)

        # A restart on the same cache directory finds the workspace and solves alike.
        server, address = start_server(args.server, cache)
        try:
            channel = grpc.insecure_channel(address)
            stub = rpc.PlannerStub(channel)
            listed = stub.ListWorkspaces(pb.ListWorkspacesRequest(), timeout=10)
            check(len(listed.workspaces) == 1, "the workspace survived the restart")
            again = solve(stub, pb, job)
            check(again.stats.roadmap_cached, "the roadmap came from the cache directory")
            check(abs(again.cost - result.cost) < 1e-9, "the same tour after the restart")
            # Idle, with this client's channel still open: SIGTERM stops it at once (it used
            # to wait out the whole grace, --grace-s 2 here, for the idle connection).
            start = time.monotonic()
            stop_server(server)
            stopped = time.monotonic() - start
            check(stopped < 1.5, f"an idle server took {stopped:.2f} s to stop on SIGTERM")
            print(f"python client: an idle server with an open channel stopped {stopped:.2f} s "
                  f"after SIGTERM")
            channel.close()
        finally:
            if server.poll() is None:
                stop_server(server)

        check_streams(args, jobs, pb, rpc, job)

        # How a call ended is logged as what it was: a cancel before the job came, a deadline
        # that passed before it and a message over --max-message-mb are not bad requests.
        log_path = os.path.join(tmp, "server.log")
        with open(log_path, "w") as log:
            server, address = taskseq_stubs.start_server(
                args.server, ["--cache-dir", "none", "--max-message-mb", "1"], stderr=log)
        try:
            channel = grpc.insecure_channel(address)
            stub = rpc.PlannerStub(channel)
            for timeout, cancel in ((30, True), (0.3, False)):
                sent = threading.Event()

                def requests():
                    sent.wait(10)
                    return
                    yield  # A generator that sends nothing until told to end.
                call = stub.Solve(requests(), timeout=timeout)
                time.sleep(0.5)
                if cancel:
                    call.cancel()
                sent.set()
                try:
                    list(call)
                except grpc.RpcError:
                    pass
            try:
                list(stub.Solve(iter([pb.SolveRequest(job=jobs.SolveJob(name="x" * (2 << 20)))]),
                                timeout=10))
                raise AssertionError("a 2 MiB message passed --max-message-mb 1")
            except grpc.RpcError as e:
                check(e.code() == grpc.StatusCode.RESOURCE_EXHAUSTED, f"2 MiB job: {e.code()}")
            channel.close()
            time.sleep(0.3)
        finally:
            stop_server(server)
        with open(log_path) as f:
            ended = [line.split(" Solve ")[1].split()[0] for line in f if " Solve " in line]
        check(ended == ["CANCELLED", "DEADLINE_EXCEEDED", "CANCELLED"],
              f"calls logged as {ended}")
        print(f"python client: calls ended by the client or gRPC logged as {ended}")

        # TLS with a self-signed certificate, and a bearer token from the environment.
        if shutil.which("openssl") is None:
            print("python client: no openssl here; TLS not tested")
        else:
            cert = os.path.join(tmp, "cert.pem")
            key = os.path.join(tmp, "key.pem")
            subprocess.run(["openssl", "req", "-x509", "-newkey", "rsa:2048", "-nodes",
                            "-keyout", key, "-out", cert, "-days", "1", "-subj", "/CN=localhost",
                            "-addext", "subjectAltName=DNS:localhost,IP:127.0.0.1"],
                           check=True, capture_output=True)
            env = dict(os.environ, TASKSEQ_TOKEN="t0ken")
            server, address = start_server(args.server, cache,
                                           ["--tls-cert", cert, "--tls-key", key], env)
            try:
                with open(cert, "rb") as f:
                    credentials = grpc.ssl_channel_credentials(root_certificates=f.read())
                channel = grpc.secure_channel(address, credentials)
                stub = rpc.PlannerStub(channel)
                try:
                    stub.GetServerInfo(pb.GetServerInfoRequest(), timeout=10)
                    raise AssertionError("no token was accepted")
                except grpc.RpcError as e:
                    check(e.code() == grpc.StatusCode.UNAUTHENTICATED, f"no token: {e.code()}")
                info = stub.GetServerInfo(pb.GetServerInfoRequest(), timeout=10,
                                          metadata=[("authorization", "Bearer t0ken")])
                check(info.version, "server info over TLS with the token")
                # Reflection sits behind the token too; health stays open to probes.
                try:
                    list_services(channel)
                    raise AssertionError("reflection answered without the token")
                except grpc.RpcError as e:
                    check(e.code() == grpc.StatusCode.CANCELLED, f"reflection, no token: {e.code()}")
                try:
                    list_services(channel, [("authorization", "Bearer wrong")])
                    raise AssertionError("reflection answered a wrong token")
                except grpc.RpcError as e:
                    check(e.code() == grpc.StatusCode.CANCELLED, f"reflection, wrong token: {e.code()}")
                listed = list_services(channel, [("authorization", "bearer t0ken")])
                check(b"taskseq.v1.Planner" in listed, "reflection with the token")
                health = channel.unary_unary("/grpc.health.v1.Health/Check",
                                             request_serializer=lambda m: m,
                                             response_deserializer=lambda m: m)
                check(health(b"", timeout=10) == b"\x08\x01", "health without the token")
                channel.close()
                plain = grpc.insecure_channel(address)
                try:
                    rpc.PlannerStub(plain).GetServerInfo(pb.GetServerInfoRequest(), timeout=5)
                    raise AssertionError("plaintext reached a TLS server")
                except grpc.RpcError as e:
                    check(e.code() == grpc.StatusCode.UNAVAILABLE, f"plaintext: {e.code()}")
                plain.close()
                print(f"python client: TLS and token OK (server {info.version})")
            finally:
                stop_server(server)
    print("python client: OK")


if __name__ == "__main__":
    main()
