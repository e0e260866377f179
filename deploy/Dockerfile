# syntax=docker/dockerfile:1
# palletdockd in a container. Build from the repository root:
#   docker build -f deploy/Dockerfile -t palletdock:0.1.0 .
# Stage 1 builds with deploy/install-deps.sh (the same packages as CI);
# stage 2 is debian:bookworm-slim with only the shared libraries the built
# executables load (found by deploy/runtime-packages.sh), run as a non-root user.

FROM debian:bookworm AS build
WORKDIR /src
COPY deploy/install-deps.sh deploy/runtime-packages.sh deploy/
RUN bash deploy/install-deps.sh && rm -rf /var/lib/apt/lists/*
COPY CMakeLists.txt CMakePresets.json ./
COPY core core
COPY proto proto
COPY server server
COPY client client
COPY deploy deploy
RUN cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release \
      -DPALLETDOCK_BUILD_TESTS=OFF -DPALLETDOCK_BUILD_BENCHMARKS=OFF \
 && cmake --build build --target palletdockd palletctl palletdock_health_probe \
 && mkdir -p /out/bin \
 && cp build/server/palletdockd build/client/palletctl build/deploy/palletdock-health-probe /out/bin/ \
 && strip /out/bin/* \
 && bash deploy/runtime-packages.sh /out/bin/* > /out/runtime-packages.txt

FROM debian:bookworm-slim AS runtime
COPY --from=build /out/runtime-packages.txt /tmp/runtime-packages.txt
# No version pins: the list comes from the build stage, which is the same bookworm suite.
RUN apt-get update \
 && xargs -a /tmp/runtime-packages.txt apt-get install -y --no-install-recommends \
 && rm -rf /var/lib/apt/lists/* /tmp/runtime-packages.txt \
 && groupadd --system --gid 10001 palletdock \
 && useradd --system --uid 10001 --gid palletdock --home-dir /nonexistent --shell /usr/sbin/nologin palletdock
COPY --from=build /out/bin/ /usr/local/bin/
# The image's config listens on 0.0.0.0 of the container's own network with
# allow_insecure_plaintext: publish the port on loopback only (compose does),
# or serve TLS by mounting PEM files and adding --tls-cert FILE --tls-key FILE
# (and --tls-client-ca FILE for per-truck client certificates) to the command;
# the HEALTHCHECK then needs the probe's --tls-ca.
COPY deploy/config/palletdockd.json /etc/palletdock/config.json
COPY deploy/config/models/ /etc/palletdock/models/
USER 10001:10001
EXPOSE 50051 9464
# The gRPC health check (grpc.health.v1), not just "the port is open": the
# server turns NOT_SERVING as soon as it starts draining on SIGTERM.
HEALTHCHECK --interval=10s --timeout=5s --start-period=5s --retries=3 \
  CMD ["palletdock-health-probe", "127.0.0.1:50051", "3"]
STOPSIGNAL SIGTERM
ENTRYPOINT ["palletdockd"]
CMD ["--config", "/etc/palletdock/config.json"]
