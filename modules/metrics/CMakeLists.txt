# Prometheus metrics: counters, gauges and histograms with labels, updated
# with atomics, rendered as the text exposition format 0.0.4. Nothing of HTTP
# or gRPC: pmf-server serves the text (server/metrics_endpoint.h).
pmf_add_module(NAME metrics
  SRCS src/metric.cc src/registry.cc src/text_format.cc
  DEPS Threads::Threads)
