# The calibration service: `docker build -t repose .` then
# `docker run -p 8080:8080 -v repose-data:/data -e REPOSE_API_TOKEN=<secret> repose`: the
# service listens on 0.0.0.0, so without a token anyone who reaches the port can queue and
# cancel jobs (it warns at start); with one every route but /health needs
# `Authorization: Bearer <secret>`.

# Build stage: the release binary (the SQLite library is compiled in; migrations are embedded).
FROM rust:1-bookworm AS build
WORKDIR /src
COPY Cargo.toml Cargo.lock ./
COPY src ./src
COPY migrations ./migrations
RUN cargo build --release --locked --bin repose

# Runtime stage: the binary alone on a slim Debian of the same release (same glibc), run as an
# unprivileged user; the database lives in the /data volume.
FROM debian:bookworm-slim
RUN useradd --system --uid 10001 --user-group --home-dir /data --no-create-home repose \
    && mkdir -p /data && chown repose:repose /data
COPY --from=build /src/target/release/repose /usr/local/bin/repose
COPY examples/materials /usr/share/repose/materials
USER repose
WORKDIR /data
ENV REPOSE_DB=/data/repose.db \
    REPOSE_BIND=0.0.0.0:8080 \
    REPOSE_LOG_FORMAT=json
VOLUME ["/data"]
EXPOSE 8080
# `repose health` asks GET /health at REPOSE_BIND (0.0.0.0 meaning this host): no curl needed.
HEALTHCHECK --interval=30s --timeout=5s --start-period=10s --retries=3 CMD ["repose", "health"]
ENTRYPOINT ["repose"]
CMD ["serve"]
