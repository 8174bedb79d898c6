# A fleet (issue 22, docs/fleet.md): PostgreSQL 15 as the shared store, two
# pmf-servers from docker/Dockerfile sharing it, and nginx (docker/balancer)
# as the gRPC load balancer, the only service published (host loopback):
#   docker compose -f docker/compose.fleet.yaml up -d --build
# The database password is one secret file, not in git (docker/.gitignore);
# docs/fleet.md says how to make it. Validated without an
# engine by scripts/lint-docker (docker-compose config -q).

# The two pmf-servers differ only in their name and their volume.
x-pmf-server: &pmf-server
  build:
    context: ..
    dockerfile: docker/Dockerfile
  image: pmf-server
  restart: unless-stopped
  # Appended to the image's ENTRYPOINT (pmf-server --listen 0.0.0.0:50051
  # --data-dir /data): store.url, store.password_file (the secret below; the
  # password is in neither the config, the URL nor the compose file, and the
  # server never logs it), the fleet's routing rule and metrics.listen
  # 0.0.0.0:9464: Prometheus on this network scrapes each server's /metrics
  # (docker/prometheus/prometheus.yml); the port is not published.
  command: ["--config", "/etc/pmf/config.json"]
  secrets:
    - pmf_db_password
  depends_on:
    postgres:
      condition: service_healthy
  read_only: true
  tmpfs:
    - /tmp
  cap_drop:
    - ALL
  security_opt:
    - no-new-privileges:true
  # The health check comes from the image (HEALTHCHECK: pmf health).

services:
  postgres:
    # The PostgreSQL project's image of 15 on Debian 12: its entrypoint makes
    # the cluster, the role and the database on first start, with the
    # password read from the secret.
    image: postgres:15-bookworm
    restart: unless-stopped
    environment:
      POSTGRES_USER: pmf
      POSTGRES_DB: pmf
      POSTGRES_PASSWORD_FILE: /run/secrets/pmf_db_password
    secrets:
      - pmf_db_password
    volumes:
      - type: volume
        source: pmf-fleet-db
        target: /var/lib/postgresql/data
    healthcheck:
      test: ["CMD", "pg_isready", "--host", "127.0.0.1", "--username", "pmf", "--dbname", "pmf"]
      interval: 5s
      timeout: 3s
      retries: 10
      start_period: 10s

  pmf-server-a:
    <<: *pmf-server
    volumes:
      - type: bind
        source: ./pmf-fleet-config.json
        target: /etc/pmf/config.json
        read_only: true
      - type: volume
        source: pmf-fleet-a
        target: /data

  pmf-server-b:
    <<: *pmf-server
    volumes:
      - type: bind
        source: ./pmf-fleet-config.json
        target: /etc/pmf/config.json
        read_only: true
      - type: volume
        source: pmf-fleet-b
        target: /data

  balancer:
    build:
      context: balancer
    image: pmf-balancer
    restart: unless-stopped
    # nginx resolves the servers' names when it starts: after both are up.
    depends_on:
      pmf-server-a:
        condition: service_healthy
      pmf-server-b:
        condition: service_healthy
    # Host 127.0.0.1 only, as compose.yaml: publish on other addresses only
    # with access.token_file (and TLS) in pmf-fleet-config.json.
    ports:
      - "127.0.0.1:50051:50051"
    read_only: true
    tmpfs:
      - /tmp
    cap_drop:
      - ALL
    security_opt:
      - no-new-privileges:true

secrets:
  # The database password alone, mounted at /run/secrets/pmf_db_password:
  # PostgreSQL's entrypoint sets it for the role pmf on first start, the
  # servers read it (store.password_file). Without swarm compose bind-mounts
  # the host file as it is: it must be readable by the servers' group 10001.
  pmf_db_password:
    file: ./secrets/pmf_db_password

volumes:
  # The shared store: face embeddings and thumbnails of every server
  # (biometric data).
  pmf-fleet-db:
    name: pmf-fleet-db
  # Each server's own data dir (its lock; what the shared store does not hold).
  pmf-fleet-a:
    name: pmf-fleet-a
  pmf-fleet-b:
    name: pmf-fleet-b
