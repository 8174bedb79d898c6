# Adds the config file (read-only) and the access token (a secret) to
# compose.yaml:
#   docker compose -f docker/compose.yaml -f docker/compose.token.yaml up -d --build
# pmf-config.json sets access.token_file to the secret's path; every other
# config key (docs/configuration.md) goes into the same file. The token file
# docker/secrets/pmf_token is not in git (docker/.gitignore); docker/README.md
# says how to make it readable for the container's user (uid/gid 10001).
services:
  pmf-server:
    # Appended to the image's ENTRYPOINT (pmf-server --listen 0.0.0.0:50051
    # --data-dir /data).
    command: ["--config", "/etc/pmf/config.json"]
    volumes:
      - type: bind
        source: ./pmf-config.json
        target: /etc/pmf/config.json
        read_only: true
    secrets:
      - pmf_token

secrets:
  # Mounted at /run/secrets/pmf_token.
  pmf_token:
    file: ./secrets/pmf_token
