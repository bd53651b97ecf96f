"""What the Python tests that are independent clients of the server share: stubs of our
proto, generated at test time with protoc and Debian's grpc_python_plugin; starting a
taskseq-server; and the check that fails a test."""

import os
import subprocess
import sys


def generate(proto_dir, out_dir):
    """Writes taskseq/v1/*_pb2*.py under out_dir and puts it on sys.path."""
    protos = [os.path.join(proto_dir, "taskseq", "v1", name)
              for name in ("planner.proto", "planner_service.proto")]
    subprocess.run(["protoc", f"--python_out={out_dir}", f"--grpc_python_out={out_dir}",
                    "--plugin=protoc-gen-grpc_python=/usr/bin/grpc_python_plugin",
                    "-I", proto_dir] + protos, check=True)
    sys.path.insert(0, out_dir)


def load(proto_dir, out_dir):
    """generate(), then the modules a client uses, as attributes: grpc, json_format, jobs
    (planner_pb2), pb (planner_service_pb2) and rpc (its gRPC stubs)."""
    generate(proto_dir, out_dir)
    import types
    import grpc
    from google.protobuf import json_format
    from taskseq.v1 import planner_pb2, planner_service_pb2, planner_service_pb2_grpc
    return types.SimpleNamespace(grpc=grpc, json_format=json_format, jobs=planner_pb2,
                                 pb=planner_service_pb2, rpc=planner_service_pb2_grpc)


def check(condition, message):
    """Fails the test with `message` unless `condition` holds."""
    if not condition:
        raise AssertionError(message)


def start_server(binary, flags=(), listen="127.0.0.1:0", env=None, preexec_fn=None, stderr=None):
    """Starts taskseq-server with `flags` (its log to `stderr`, a file, if given); returns
    (process, "HOST:PORT") once it listens."""
    process = subprocess.Popen([binary, "--listen", listen, *flags], stdout=subprocess.PIPE,
                               text=True, env=env, preexec_fn=preexec_fn, stderr=stderr)
    line = process.stdout.readline()
    if not line.startswith("listening on "):
        process.kill()
        raise RuntimeError(f"server did not start: {line!r}")
    return process, line.split()[-1]
