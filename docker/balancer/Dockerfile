# The gRPC load balancer of docker/compose.fleet.yaml (issue 22): Debian 12's
# nginx (1.22: grpc_pass, HTTP/2 upstreams) with nginx.conf from this folder,
# the build context:
#   docker build -t pmf-balancer docker/balancer
# scripts/lint-docker lints this file as it lints docker/Dockerfile.
FROM debian:12-slim

SHELL ["/bin/bash", "-euo", "pipefail", "-c"]

# Pinned to the upstream version the config is tested with (nginx -t in the
# lint tests, scripts/fleet-demo); the Debian revision floats for security
# updates. Debian's image has a policy-rc.d that keeps the package's service
# from starting during the build; nothing else would start it.
RUN apt-get update \
  && DEBIAN_FRONTEND=noninteractive apt-get install -y --no-install-recommends \
    'nginx=1.22.1-*' \
  && rm -rf /var/lib/apt/lists/*

COPY nginx.conf pmf-servers.conf pmf-listen.conf /etc/pmf-balancer/

# An unprivileged user (port 50051 needs no root); the pid file and the temp
# folders go under the prefix /tmp/ (a tmpfs in compose.fleet.yaml).
USER www-data
EXPOSE 50051

# A TCP connect to the listening port: the image has no gRPC client; the
# servers behind it have their own gRPC health checks.
HEALTHCHECK --interval=10s --timeout=3s --start-period=5s --retries=3 \
  CMD ["bash", "-c", "exec 3<>/dev/tcp/127.0.0.1/50051"]

ENTRYPOINT ["nginx", "-p", "/tmp/", "-c", "/etc/pmf-balancer/nginx.conf", "-e", "stderr"]
