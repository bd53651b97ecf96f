# taskseq-server image: built on Debian 12 with the packages deploy/setup installs, run from
# a slim Debian 12 with only the shared libraries the binaries link, as a non-root user.
#   docker build -f deploy/Dockerfile -t taskseq .
#   podman build --format docker -f deploy/Dockerfile -t taskseq .   (OCI drops HEALTHCHECK)
#   docker run -p 50051:50051 -v taskseq-cache:/var/cache/taskseq taskseq

FROM debian:12 AS build
COPY deploy/packages.txt /src/deploy/packages.txt
RUN apt-get update \
 && grep -v '^\s*#' /src/deploy/packages.txt | sed '/^\s*$/d' \
    | xargs env DEBIAN_FRONTEND=noninteractive apt-get install -y --no-install-recommends \
 && rm -rf /var/lib/apt/lists/*
COPY . /src
WORKDIR /src
RUN cmake --preset release -DTASKSEQ_BUILD_TESTS=OFF -DTASKSEQ_BUILD_BENCH=OFF \
 && cmake --build build --target taskseq-server taskseq -j "$(nproc)"
# The shared libraries both binaries need, for the runtime stage. Each goes under its
# folder's real path: ldd says /lib/..., and Debian 12's /lib is a link to usr/lib that a
# copied /lib folder would replace, leaving the slim image's own programs without libc.
RUN mkdir -p /runtime/usr/local/bin \
 && cp build/taskseq-server build/taskseq deploy/entrypoint.sh /runtime/usr/local/bin/ \
 && ldd build/taskseq-server build/taskseq | awk '/=> \//{print $3}' | sort -u \
    | while read -r lib; do \
        dir=$(readlink -f "$(dirname "$lib")"); \
        mkdir -p "/runtime$dir" && cp -L "$lib" "/runtime$dir/"; \
      done \
 && mkdir -p /runtime/opt/taskseq && cp -r examples /runtime/opt/taskseq/

FROM debian:12-slim
COPY --from=build /runtime/ /
RUN useradd --uid 10001 --no-create-home --home-dir /var/cache/taskseq --shell /usr/sbin/nologin \
      taskseq \
 && mkdir -p /var/cache/taskseq && chown taskseq /var/cache/taskseq
USER 10001
VOLUME /var/cache/taskseq
EXPOSE 50051
ENV TASKSEQ_LISTEN=0.0.0.0:50051 TASKSEQ_CACHE_DIR=/var/cache/taskseq
HEALTHCHECK --interval=10s --timeout=5s --start-period=5s --retries=3 \
  CMD ["/usr/local/bin/taskseq", "health", "--server", "127.0.0.1:50051"]
ENTRYPOINT ["/usr/local/bin/entrypoint.sh"]
