#!/usr/bin/python3
"""What can be tested of the deployment without a container engine (deploy/test-image runs
the image itself): the manifests parse and carry the ports, probes and volume the server
expects, and the image's entrypoint starts the server the same way outside a container
(health SERVING, graceful SIGTERM)."""

import argparse
import os
import re
import signal
import subprocess
import tempfile

import yaml

PORT = 50051
CACHE = "/var/cache/taskseq"


def check(condition, message):
    if not condition:
        raise AssertionError(message)


def load_all(path):
    with open(path) as f:
        return [d for d in yaml.safe_load_all(f) if d is not None]


def check_dockerfile(deploy):
    with open(os.path.join(deploy, "Dockerfile")) as f:
        text = f.read()
    stages = re.findall(r"^FROM (\S+)", text, re.M)
    check(len(stages) == 2 and all(s.startswith("debian:12") for s in stages),
          f"two Debian 12 stages, got {stages}")
    check("deploy/packages.txt" in text, "the build stage installs deploy/packages.txt")
    users = re.findall(r"^USER (\S+)", text, re.M)
    check(users and users[-1] not in ("0", "root"), "the runtime runs as a non-root user")
    check(re.search(rf"^VOLUME {CACHE}$", text, re.M), "the cache is a volume")
    check(re.search(rf"^EXPOSE {PORT}$", text, re.M), "the gRPC port is exposed")
    check(re.search(r"HEALTHCHECK[\s\S]*taskseq\", \"health\"", text), "a gRPC health check")
    check("ENTRYPOINT [\"/usr/local/bin/entrypoint.sh\"]" in text, "the entrypoint script")


def check_compose(deploy):
    (compose,) = load_all(os.path.join(deploy, "compose.yaml"))
    server = compose["services"]["server"]
    check(f"{PORT}:{PORT}" in server["ports"], "compose publishes the port")
    check(any(v.endswith(":" + CACHE) for v in server["volumes"]), "compose mounts the cache")
    check("health" in server["healthcheck"]["test"], "compose health check uses gRPC health")
    rig = compose["services"]["rig"]
    check(rig["depends_on"]["server"]["condition"] == "service_healthy", "rig waits for health")
    command = " ".join(rig["entrypoint"])
    check("taskseq solve" in command and "--server server:50051" in command,
          "the rig solves an example against the server")


def check_kubernetes(deploy):
    docs = {}
    for name in sorted(os.listdir(os.path.join(deploy, "k8s"))):
        for doc in load_all(os.path.join(deploy, "k8s", name)):
            docs.setdefault(doc["kind"], []).append(doc)
    (deployment,) = docs["Deployment"]
    pod = deployment["spec"]["template"]
    labels = pod["metadata"]["labels"]
    check(deployment["spec"]["selector"]["matchLabels"].items() <= labels.items(),
          "the Deployment selects its pods")
    (container,) = pod["spec"]["containers"]
    check([p["containerPort"] for p in container["ports"]] == [PORT], "the container port")
    for probe in ("readinessProbe", "livenessProbe"):
        check(container[probe]["grpc"]["port"] == PORT, f"{probe} is a gRPC probe on {PORT}")
    check("requests" in container["resources"], "resource requests")
    env = {e["name"]: e["value"] for e in container["env"]}
    check(env["TASKSEQ_CACHE_DIR"] == CACHE, "the cache directory the server is given")
    check(env["TASKSEQ_LISTEN"].endswith(f":{PORT}"), "the server listens on the port")
    # The cache plus every concurrent job at its memory limit fits in the container, so the
    # server refuses a job too big (RESOURCE_EXHAUSTED) before the kernel kills the pod.
    limit = container["resources"]["limits"]["memory"]
    check(limit.endswith("Gi"), "the memory limit is in Gi")
    worst_mb = (int(env["TASKSEQ_MEMORY_MB"]) +
                int(env["TASKSEQ_MAX_CONCURRENT"]) * int(env["TASKSEQ_MAX_JOB_MEMORY_MB"]))
    check(worst_mb < int(limit[:-2]) * 1024,
          f"cache + concurrent jobs ({worst_mb} MiB) fit the container's {limit}")
    check(float(env["TASKSEQ_MAX_JOB_S"]) > 0, "jobs have a time limit")
    mounts = {m["name"]: m["mountPath"] for m in container["volumeMounts"]}
    volumes = {v["name"]: v for v in pod["spec"]["volumes"]}
    check(mounts.get("cache") == CACHE, "the cache volume is mounted where the server writes")
    claim = volumes["cache"]["persistentVolumeClaim"]["claimName"]
    check(claim in [p["metadata"]["name"] for p in docs["PersistentVolumeClaim"]],
          "the claim exists")
    check(pod["spec"]["securityContext"]["runAsNonRoot"], "pods run as non-root")
    services = docs["Service"]
    check(len(services) == 2, "a Service and a headless Service")
    check(any(s["spec"].get("clusterIP") == "None" for s in services), "a headless Service")
    for s in services:
        check(s["spec"]["selector"].items() <= labels.items(), "Services select the pods")
        check(s["spec"]["ports"][0]["port"] == PORT, "Services expose the port")
    (hpa,) = docs["HorizontalPodAutoscaler"]
    check(hpa["spec"]["scaleTargetRef"]["name"] == deployment["metadata"]["name"],
          "the autoscaler scales the Deployment")


def check_entrypoint(deploy, server_bin, cli):
    with tempfile.TemporaryDirectory() as tmp:
        env = dict(os.environ, TASKSEQ_SERVER=server_bin, TASKSEQ_LISTEN="127.0.0.1:0",
                   TASKSEQ_CACHE_DIR=os.path.join(tmp, "cache"), TASKSEQ_GRACE_S="2")
        server = subprocess.Popen(["sh", os.path.join(deploy, "entrypoint.sh")], env=env,
                                  stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        try:
            line = server.stdout.readline()
            check(line.startswith("listening on "), f"the server started: {line!r}")
            address = line.split()[-1]
            health = subprocess.run([cli, "health", "--server", address], capture_output=True,
                                    text=True, timeout=30)
            check(health.returncode == 0 and health.stdout.strip() == "SERVING",
                  f"health: {health.stdout} {health.stderr}")
        finally:
            server.send_signal(signal.SIGTERM)
            code = server.wait(timeout=30)
        check(code == 0, f"the server exits 0 on SIGTERM, got {code}")
        log = server.stderr.read()
        check(f"cache {tmp}/cache" in log, "the entrypoint passed the cache directory")


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--deploy", required=True)
    parser.add_argument("--server", required=True)
    parser.add_argument("--cli", required=True)
    args = parser.parse_args()
    check_dockerfile(args.deploy)
    check_compose(args.deploy)
    check_kubernetes(args.deploy)
    check_entrypoint(args.deploy, args.server, args.cli)
    print("deploy: manifests and entrypoint OK")


if __name__ == "__main__":
    main()
