"""Python stubs of our proto, generated at test time with protoc and Debian's
grpc_python_plugin, for the tests that are independent clients of the server."""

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
