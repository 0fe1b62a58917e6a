# repose on PostgreSQL with workers in containers of their own: the API (no local worker),
# the database, and N workers that claim runs from its queue.
#
#   export REPOSE_API_TOKEN=$(openssl rand -hex 32) POSTGRES_PASSWORD=$(openssl rand -hex 16)
#   docker compose -f deploy/compose.yaml -p repose up -d --scale worker=4
#
# Workers on other hosts join with the same image and `worker`, pointed at this database
# (publish 5432 to them, not to the internet): see the guide, docs/src/operations.md, "Many hosts".
x-database-url: &database-url
  REPOSE_DB: postgres://repose:${POSTGRES_PASSWORD:?set POSTGRES_PASSWORD}@postgres:5432/repose

services:
  postgres:
    image: postgres:15
    environment:
      POSTGRES_USER: repose
      POSTGRES_PASSWORD: ${POSTGRES_PASSWORD:?set POSTGRES_PASSWORD}
      POSTGRES_DB: repose
    volumes:
      - postgres-data:/var/lib/postgresql/data
    healthcheck:
      test: ["CMD", "pg_isready", "-U", "repose", "-d", "repose"]
      interval: 5s
      timeout: 5s
      retries: 10
    restart: unless-stopped

  api:
    build: ..
    image: repose
    command: ["serve", "--workers", "0"]
    environment:
      <<: *database-url
      REPOSE_API_TOKEN: ${REPOSE_API_TOKEN:?set REPOSE_API_TOKEN}
    ports:
      - "8080:8080"
    depends_on:
      postgres:
        condition: service_healthy
    restart: unless-stopped

  worker:
    image: repose
    command: ["worker"]
    # Simulations at once per container, and their threads: the cores it sees, unless
    # REPOSE_THREADS is set here.
    environment: *database-url
    # SIGTERM gives the runs in hand back to the queue at once; give it time to say so.
    stop_grace_period: 30s
    healthcheck:
      disable: true
    depends_on:
      postgres:
        condition: service_healthy
      api:
        condition: service_started
    restart: unless-stopped

volumes:
  postgres-data:
