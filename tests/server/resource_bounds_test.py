#!/usr/bin/python3
"""Per-job resource bounds against the real taskseq-server. Under an address-space limit
(RLIMIT_AS) the server refuses jobs whose estimated memory passes --max-job-memory-mb with
RESOURCE_EXHAUSTED naming what would not fit, and stays up; a job past --max-job-s gets
DEADLINE_EXCEEDED naming the limit. Without the memory bound, under the same address-space
limit, the same job runs out of memory on its own thread: it ends with RESOURCE_EXHAUSTED
and the server goes on solving. Sanitizer builds pass --no-rlimit: their shadow memory does
not fit any such limit."""

import argparse
import os
import resource
import tempfile

import taskseq_stubs
from taskseq_stubs import check

ADDRESS_SPACE = 3 << 30  # bytes: the "machine" the server runs in
JOB_MEMORY_MB = 1024


def start(binary, flags, rlimit):
    def limit():
        resource.setrlimit(resource.RLIMIT_AS, (ADDRESS_SPACE, ADDRESS_SPACE))
    return taskseq_stubs.start_server(binary, ["--log-level", "warn", *flags],
                                      preexec_fn=limit if rlimit else None)


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--server", required=True)
    parser.add_argument("--proto", required=True)
    parser.add_argument("--examples", required=True)
    parser.add_argument("--no-rlimit", action="store_true")
    args = parser.parse_args()
    rlimit = not args.no_rlimit

    with tempfile.TemporaryDirectory() as tmp:
        taskseq_stubs.generate(args.proto, tmp)
        import grpc
        from google.protobuf import json_format
        from taskseq.v1 import planner_pb2 as jobs
        from taskseq.v1 import planner_service_pb2 as pb
        from taskseq.v1 import planner_service_pb2_grpc as rpc

        with open(os.path.join(args.examples, "planar_rr.json")) as f:
            planar = json_format.Parse(f.read(), jobs.SolveJob())

        def solve(address, job, timeout=120):
            with grpc.insecure_channel(address) as channel:
                try:
                    result = None
                    for event in rpc.PlannerStub(channel).Solve(
                            iter([pb.SolveRequest(job=job)]), timeout=timeout):
                        if event.HasField("result"):
                            result = event.result
                    return grpc.StatusCode.OK, result
                except grpc.RpcError as e:
                    return e.code(), e.details()

        def roadmap_job(nodes):
            job = jobs.SolveJob()
            job.CopyFrom(planar)
            job.options.roadmap.nodes = nodes
            return job

        # 40,000 tasks: the benchmark's 30, each 1,334 times, a micrometre apart. Its
        # correlation radius (2 m) makes nearly every pair of the 28,000 reachable ones a
        # neighbour: 392 million pairs, refused while they are listed.
        many = jobs.SolveJob()
        many.CopyFrom(planar)
        del many.tasks[:]
        for copy in range(1334):
            for t in planar.tasks:
                moved = many.tasks.add()
                moved.CopyFrom(t)
                moved.id = f"{t.id}/{copy}"
                moved.pose.position.x += 1e-6 * copy

        process, address = start(args.server, ["--max-job-memory-mb", str(JOB_MEMORY_MB)],
                                 rlimit)
        try:
            refused = [
                ("2,000,000 roadmap nodes", roadmap_job(2_000_000),
                 "memory: the roadmap (2000000 nodes) would need about"),
                ("40,000 tasks", many,
                 "memory: correlated task pairs (more than "),
            ]
            for name, job, expected in refused:
                code, details = solve(address, job)
                print(f"{name}: {code.name}: {details}")
                check(code == grpc.StatusCode.RESOURCE_EXHAUSTED, f"{name}: got {code}")
                check(expected in details, f"{name}: message {details!r}")
                check(f"over this job's limit of {JOB_MEMORY_MB} MiB" in details,
                      f"{name}: the limit is not named: {details!r}")
                check(process.poll() is None, f"{name}: the server died")
            with grpc.insecure_channel(address) as channel:
                request = pb.CreateWorkspaceRequest()
                request.robot.CopyFrom(planar.robot)
                request.obstacles.extend(planar.obstacles)
                request.joint_limits.extend(planar.joint_limits)
                request.roadmap.nodes = 2_000_000
                try:
                    for _ in rpc.PlannerStub(channel).CreateWorkspace(request, timeout=60):
                        pass
                    raise AssertionError("CreateWorkspace of 2,000,000 nodes succeeded")
                except grpc.RpcError as e:
                    print(f"CreateWorkspace, 2,000,000 nodes: {e.code().name}: {e.details()}")
                    check(e.code() == grpc.StatusCode.RESOURCE_EXHAUSTED, f"got {e.code()}")
            code, result = solve(address, planar)
            check(code == grpc.StatusCode.OK, f"the planar job after the refusals: {code}")
            print(f"then the planar job: {len(result.stops)} stops, cost {result.cost:.4f} rad, "
                  f"estimated peak {result.stats.estimated_peak_memory_mb:.1f} MiB")
        finally:
            process.terminate()
            check(process.wait(timeout=60) == 0, "the bounded server did not exit cleanly")

        # The time bound: the client would wait two minutes, the server allows half a second.
        process, address = start(args.server, ["--max-job-s", "0.5"], rlimit)
        try:
            code, details = solve(address, roadmap_job(400_000))
            print(f"400,000 roadmap nodes, --max-job-s 0.5: {code.name}: {details}")
            check(code == grpc.StatusCode.DEADLINE_EXCEEDED, f"got {code}")
            check("(this server allows 0.5 s per job: --max-job-s)" in details, details)
            check(process.poll() is None, "the server died")
        finally:
            process.terminate()
            check(process.wait(timeout=60) == 0, "the timed server did not exit cleanly")

        if rlimit:
            # No memory bound, same address space, same job: the allocation that fails is
            # caught on the solve's own thread, and only that job ends (it once killed the
            # whole server). The bound above refuses it sooner, naming what would not fit.
            process, address = start(args.server, ["--max-job-memory-mb", "0"], rlimit)
            try:
                code, details = solve(address, many)
                print(f"no memory bound: {code.name}: {details}")
                check(code == grpc.StatusCode.RESOURCE_EXHAUSTED, f"got {code}")
                check("out of memory" in details, details)
                check(process.poll() is None, "out of memory, the server died")
                code, result = solve(address, planar)
                check(code == grpc.StatusCode.OK, f"the planar job after running out: {code}")
            finally:
                process.terminate()
                check(process.wait(timeout=60) == 0, "the unbounded server did not exit cleanly")
        print("resource bounds OK")


if __name__ == "__main__":
    main()
