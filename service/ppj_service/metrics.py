"""/metrics in the Prometheus text exposition format (version 0.0.4), written by prometheus_client.

The figures are the service's own counts (the caches' stats, responses by status), read when /metrics is asked
for: nothing is added to the request path.
"""

from __future__ import annotations

from collections.abc import Iterator

from prometheus_client import CollectorRegistry, generate_latest
from prometheus_client.core import CounterMetricFamily, GaugeMetricFamily, Metric
from prometheus_client.registry import Collector

from .state import Service

CONTENT_TYPE = "text/plain; version=0.0.4; charset=utf-8"

# cache figure -> (metric name, type, help)
_CACHE_METRICS = [
    ("hits", "ppj_cache_hits_total", "counter", "Sample requests served from a cached segment."),
    ("misses", "ppj_cache_misses_total", "counter", "Sample requests that started a generation."),
    (
        "coalesced",
        "ppj_cache_coalesced_total",
        "counter",
        "Sample requests that waited for a generation another request had started.",
    ),
    ("evictions", "ppj_cache_evictions_total", "counter", "Segments dropped to stay within the byte bound."),
    ("uncached", "ppj_cache_uncached_total", "counter", "Segments made but larger than the whole cache."),
    ("generations", "ppj_generations_total", "counter", "Generation jobs that succeeded."),
    ("generation_failures", "ppj_generation_failures_total", "counter", "Generation jobs that failed."),
    ("generated_samples", "ppj_generated_samples_total", "counter", "Samples made by generation jobs."),
    ("bytes", "ppj_cache_bytes", "gauge", "Bytes of sample data the cache holds."),
    ("capacity_bytes", "ppj_cache_capacity_bytes", "gauge", "The cache's byte bound."),
    ("entries", "ppj_cache_entries", "gauge", "Segments the cache holds."),
    ("in_flight", "ppj_generations_in_flight", "gauge", "Generation jobs running now."),
    ("body_hits", "ppj_body_cache_hits_total", "counter", "Text responses sent from the encoded-body cache."),
    ("body_evictions", "ppj_body_cache_evictions_total", "counter", "Encoded bodies dropped to stay in bound."),
    ("body_bytes", "ppj_body_cache_bytes", "gauge", "Bytes of encoded bodies held."),
    ("body_capacity_bytes", "ppj_body_cache_capacity_bytes", "gauge", "The encoded-body cache's byte bound."),
    ("body_entries", "ppj_body_cache_entries", "gauge", "Encoded bodies held."),
]


class _Figures(Collector):
    """The service's figures as metric families, read at each collection."""

    def __init__(self, service: Service) -> None:
        self.service = service

    def collect(self) -> Iterator[Metric]:
        service = self.service
        info = GaugeMetricFamily(
            "ppj_info",
            "The service's version, algorithm and configured backend.",
            labels=["version", "algorithm", "backend"],
        )
        info.add_metric([service.version, service.algorithm, service.settings.backend], 1)
        yield info
        yield GaugeMetricFamily(
            "ppj_max_count", "The largest count one request may ask for.", value=service.settings.max_count
        )
        figures = {**service.cache.figures(), **service.bodies.figures()}
        for key, name, kind, text in _CACHE_METRICS:
            family = CounterMetricFamily if kind == "counter" else GaugeMetricFamily
            yield family(name, text, value=figures[key])
        responses = CounterMetricFamily(
            "ppj_http_responses_total", "HTTP responses sent, by status code.", labels=["code"]
        )
        for code, n in sorted(service.responses.items()):
            responses.add_metric([str(code)], n)
        yield responses


def render(service: Service) -> bytes:
    registry = CollectorRegistry(auto_describe=False)
    registry.register(_Figures(service))
    return generate_latest(registry)
