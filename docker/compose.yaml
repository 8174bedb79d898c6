# pmf-server from docker/Dockerfile, the face gallery and target models in a
# named volume, published on the host's loopback only:
#   docker compose -f docker/compose.yaml up -d --build
# With a token (and a config file): add docker/compose.token.yaml, see
# docker/README.md. The health check comes from the image (HEALTHCHECK).
# Validated without an engine by scripts/lint-docker (docker-compose config -q).
services:
  pmf-server:
    build:
      context: ..
      dockerfile: docker/Dockerfile
    image: pmf-server
    restart: unless-stopped
    # Host 127.0.0.1 only: without access.token_file anyone who reaches the
    # port is served. The server listens on 0.0.0.0 inside the container (its
    # own network namespace, see the Dockerfile); this line decides who
    # reaches it. Publish on other addresses only with the token (and TLS).
    ports:
      - "127.0.0.1:50051:50051"
    volumes:
      - type: volume
        source: pmf-data
        target: /data
    # The server writes only to /data; everything else stays read-only.
    read_only: true
    tmpfs:
      - /tmp
    cap_drop:
      - ALL
    security_opt:
      - no-new-privileges:true

volumes:
  # faces.db (biometric data: face embeddings and thumbnails) and targets/.
  # A fixed name, so the compose project's name does not prefix it; one server
  # per volume (the server holds /data/.lock).
  pmf-data:
    name: pmf-data
