# The server, and a test-rig job that solves an example against it once it is healthy.
#   docker compose -f deploy/compose.yaml up --build --abort-on-container-exit
services:
  server:
    build:
      context: ..
      dockerfile: deploy/Dockerfile
    image: taskseq:latest
    ports:
      - "50051:50051"
    environment:
      TASKSEQ_MAX_CONCURRENT: "2"
      TASKSEQ_MAX_QUEUE: "64"
    volumes:
      - taskseq-cache:/var/cache/taskseq
    healthcheck:
      test: ["CMD", "/usr/local/bin/taskseq", "health", "--server", "127.0.0.1:50051"]
      interval: 5s
      timeout: 5s
      retries: 10
    stop_grace_period: 30s
  rig:
    image: taskseq:latest
    depends_on:
      server:
        condition: service_healthy
    # It waits for the server's health itself too: not every engine waits for the condition.
    entrypoint: ["/bin/sh", "-c",
                 "timeout 60 sh -c 'until taskseq health --server server:50051 > /dev/null 2>&1;
                  do sleep 0.5; done' && exec taskseq solve /opt/taskseq/examples/planar_rr.json
                  --server server:50051"]
volumes:
  taskseq-cache:
