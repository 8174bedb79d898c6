# Prometheus scraping pmf-server's metrics (docs/metrics.md: every metric,
# and a dashboard's queries). Each pmf-server serves its own /metrics when its
# config sets metrics.listen; Prometheus scrapes each server directly.
#   prometheus --config.file=docker/prometheus/prometheus.yml
global:
  # pmf's counters and histograms are cumulative; 15 s resolves a robot's
  # minute-scale load changes at a few KB per scrape (~350 lines).
  scrape_interval: 15s
  scrape_timeout: 5s

scrape_configs:
  # One robot: pmf-server on the same machine as Prometheus, with
  # {"metrics": {"listen": "127.0.0.1:9464"}} in its config.
  - job_name: pmf
    metrics_path: /metrics
    static_configs:
      - targets: ["127.0.0.1:9464"]
        labels:
          robot: pepper-1

  # A fleet (docs/fleet.md): every pmf-server exposes its own metrics port;
  # scrape each server, not the gRPC load balancer (it balances gRPC only, and
  # one server's numbers are not the fleet's). Inside the fleet's network each
  # server listens on 0.0.0.0:9464 (metrics.listen), unpublished.
  - job_name: pmf-fleet
    static_configs:
      - targets: ["pmf-server-a:9464", "pmf-server-b:9464"]
        labels:
          fleet: lab
