#!/usr/bin/python3
"""Soak: 200 solve requests from 8 concurrent clients against a real taskseq-server, with
random cancellations and, midway, a kill -9 of the server and a restart on the same cache
directory and port. Every request that was not cancelled must end with a valid tour or a
clear error; those the crash cut off are retried after the restart. Afterwards the cache must
read back cleanly. Prints its counts."""

import argparse
import collections
import os
import random
import signal
import tempfile

import taskseq_stubs
from taskseq_stubs import check
import threading
import time

REQUESTS = 200
CLIENTS = 8
SEEDS = (1, 2, 3)


class Server:
    def __init__(self, binary, cache):
        self.binary = binary
        self.cache = cache
        self.port = 0
        self.process = None

    def start(self):
        self.process, address = taskseq_stubs.start_server(
            self.binary, ["--cache-dir", self.cache, "--max-concurrent", "2", "--max-queue", "64",
                          "--grace-s", "2", "--log-level", "warn"],
            listen=f"127.0.0.1:{self.port}")
        self.port = int(address.split(":")[-1])

    def address(self):
        return f"127.0.0.1:{self.port}"


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--server", required=True)
    parser.add_argument("--proto", required=True)
    parser.add_argument("--examples", required=True)
    args = parser.parse_args()
    random.seed(7)

    with tempfile.TemporaryDirectory() as tmp:
        taskseq_stubs.generate(args.proto, tmp)
        import grpc
        from google.protobuf import json_format
        from taskseq.v1 import planner_pb2 as jobs
        from taskseq.v1 import planner_service_pb2 as pb
        from taskseq.v1 import planner_service_pb2_grpc as rpc

        with open(os.path.join(args.examples, "planar_rr.json")) as f:
            base = json_format.Parse(f.read(), jobs.SolveJob())
        # A coarser motion-check resolution: the same tour for a sixth of the checks.
        base.options.resolution = 0.05
        server = Server(args.server, os.path.join(tmp, "cache"))
        server.start()

        counts = collections.Counter()
        costs = collections.defaultdict(set)
        lock = threading.Lock()
        next_request = [0]
        done = [0]
        restarted = threading.Event()
        problems = []

        def one_solve(seed, cancel_after):
            job = jobs.SolveJob()
            job.CopyFrom(base)
            job.options.seed = seed
            channel = grpc.insecure_channel(server.address())
            try:
                call = rpc.PlannerStub(channel).Solve(iter([pb.SolveRequest(job=job)]),
                                                      timeout=120)
                if cancel_after is not None:
                    threading.Timer(cancel_after, call.cancel).start()
                result = None
                for event in call:
                    if event.HasField("result"):
                        result = event.result
                return "ok", result
            except grpc.RpcError as e:
                return e.code(), e.details()
            finally:
                channel.close()

        def client():
            while True:
                with lock:
                    if next_request[0] >= REQUESTS:
                        return
                    next_request[0] += 1
                seed = random.choice(SEEDS)
                cancel_after = random.uniform(0.01, 0.5) if random.random() < 0.15 else None
                for attempt in range(20):
                    outcome, value = one_solve(seed, cancel_after)
                    if outcome == grpc.StatusCode.UNAVAILABLE:
                        # The server is down (killed): retry once it is back.
                        with lock:
                            counts["retried"] += 1
                        time.sleep(0.25)
                        continue
                    break
                with lock:
                    done[0] += 1
                    if outcome == "ok":
                        r = value
                        valid = (r is not None and len(r.legs) == len(r.stops) and
                                 len(r.stops) + len(r.unreachable) == len(base.tasks) and
                                 abs(sum(l.cost for l in r.legs) - r.cost) < 1e-9)
                        if not valid:
                            problems.append(f"seed {seed}: an invalid tour")
                        counts["tours"] += 1
                        costs[seed].add(round(r.cost, 9))
                    elif outcome == grpc.StatusCode.CANCELLED and cancel_after is not None:
                        counts["cancelled"] += 1
                    else:
                        counts[f"error {outcome.name}"] += 1
                        if not value:
                            problems.append(f"{outcome} without a message")
                        if outcome in (grpc.StatusCode.INTERNAL, grpc.StatusCode.UNKNOWN):
                            problems.append(f"{outcome}: {value}")

        threads = [threading.Thread(target=client) for _ in range(CLIENTS)]
        start = time.time()
        for t in threads:
            t.start()
        # Midway: kill -9, then restart on the same port and cache directory.
        while True:
            with lock:
                if done[0] >= REQUESTS // 2:
                    break
            time.sleep(0.01)
        server.process.send_signal(signal.SIGKILL)
        server.process.wait()
        counts["kill -9"] += 1
        time.sleep(0.5)
        server.start()
        restarted.set()
        for t in threads:
            t.join()
        elapsed = time.time() - start

        # The cache reads back: every workspace the killed and the restarted server wrote.
        channel = grpc.insecure_channel(server.address())
        stub = rpc.PlannerStub(channel)
        listed = stub.ListWorkspaces(pb.ListWorkspacesRequest(), timeout=30).workspaces
        for w in listed:
            got = stub.GetWorkspace(pb.GetWorkspaceRequest(workspace_id=w.workspace_id),
                                    timeout=120)
            check(got.roadmap_nodes > 0, f"workspace {w.workspace_id} has a roadmap")
        info = stub.GetServerInfo(pb.GetServerInfoRequest(), timeout=30)
        channel.close()
        server.process.send_signal(signal.SIGTERM)
        check(server.process.wait(timeout=30) == 0, "the restarted server stops cleanly")
        leftovers = [n for _, _, names in os.walk(server.cache) for n in names if ".tmp." in n]

        print(f"soak: {REQUESTS} requests, {CLIENTS} clients, {elapsed:.1f} s")
        for key in sorted(counts):
            print(f"  {key}: {counts[key]}")
        print(f"  workspaces read back after the run: {len(listed)}")
        print(f"  temporary files left by the kill: {len(leftovers)} (never read)")
        print("  distinct costs per seed: " +
              ", ".join(f"seed {s}: {sorted(c)}" for s, c in sorted(costs.items())))
        print(f"  restarted server: {info.solves_completed} solves completed, "
              f"{info.cache.disk_loads} cache loads from disk")
        check(not problems, "; ".join(problems[:5]))
        check(counts["tours"] + counts["cancelled"] +
              sum(v for k, v in counts.items() if k.startswith("error")) == REQUESTS,
              "every request ended one way or another")
        check(counts["tours"] >= REQUESTS // 2, "most requests got tours")
        for seed, seen in costs.items():
            check(len(seen) == 1, f"seed {seed}: the same job gave different tours {seen}")
        check(len(listed) >= 1, "the cache survived the kill")
    print("soak: OK")


if __name__ == "__main__":
    main()
