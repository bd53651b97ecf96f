#!/bin/sh
# Starts taskseq-server from environment variables: the container's entrypoint, and the
# same script outside a container (tests run it with TASKSEQ_SERVER=build/taskseq-server).
#   TASKSEQ_LISTEN          HOST:PORT            (default 0.0.0.0:50051)
#   TASKSEQ_CACHE_DIR       roadmap cache volume (default /var/cache/taskseq)
#   TASKSEQ_MODEL_ROOT      folder of URDFs the server may read (default: none)
#   TASKSEQ_MAX_CONCURRENT  solves at once       (default: the CPUs)
#   TASKSEQ_MAX_QUEUE       solves waiting       (default 64)
#   TASKSEQ_MAX_STREAMS     Solve streams open   (default 128; 32 per client address)
#   TASKSEQ_IDLE_STREAM_S   idle stream closed after (default 300)
#   TASKSEQ_MEMORY_MB       cache memory budget  (default 2048)
#   TASKSEQ_MAX_JOB_MEMORY_MB  estimated memory one job may use (default 1024)
#   TASKSEQ_MAX_JOB_S       seconds one job may run (default 600)
#   TASKSEQ_GRACE_S         SIGTERM grace        (default 20)
#   TASKSEQ_TOKEN_FILE, TASKSEQ_TLS_CERT, TASKSEQ_TLS_KEY: optional
# Extra arguments go to the server.
set -eu
server=${TASKSEQ_SERVER:-/usr/local/bin/taskseq-server}
set -- --listen "${TASKSEQ_LISTEN:-0.0.0.0:50051}" \
  --cache-dir "${TASKSEQ_CACHE_DIR:-/var/cache/taskseq}" \
  --max-concurrent "${TASKSEQ_MAX_CONCURRENT:-$(nproc)}" \
  --max-queue "${TASKSEQ_MAX_QUEUE:-64}" \
  --max-streams "${TASKSEQ_MAX_STREAMS:-128}" \
  --idle-stream-s "${TASKSEQ_IDLE_STREAM_S:-300}" \
  --memory-budget-mb "${TASKSEQ_MEMORY_MB:-2048}" \
  --max-job-memory-mb "${TASKSEQ_MAX_JOB_MEMORY_MB:-1024}" \
  --max-job-s "${TASKSEQ_MAX_JOB_S:-600}" \
  --grace-s "${TASKSEQ_GRACE_S:-20}" "$@"
[ -n "${TASKSEQ_MODEL_ROOT:-}" ] && set -- "$@" --model-root "$TASKSEQ_MODEL_ROOT"
[ -n "${TASKSEQ_TOKEN_FILE:-}" ] && set -- "$@" --token-file "$TASKSEQ_TOKEN_FILE"
[ -n "${TASKSEQ_TLS_CERT:-}" ] && set -- "$@" --tls-cert "$TASKSEQ_TLS_CERT" --tls-key "${TASKSEQ_TLS_KEY:?TASKSEQ_TLS_KEY must go with TASKSEQ_TLS_CERT}"
# exec: the server is PID 1's child no more; it gets SIGTERM itself and shuts down gracefully.
exec "$server" "$@"
