"""/metrics in the Prometheus text exposition format (version 0.0.4)."""

from __future__ import annotations

from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from .app import Service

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


def _label(value: str) -> str:
    return value.replace("\\", "\\\\").replace('"', '\\"').replace("\n", "\\n")


def render(service: Service) -> bytes:
    figures = {**service.cache.figures(), **service.bodies.figures()}
    lines = [
        "# HELP ppj_info The service's version, algorithm and configured backend.",
        "# TYPE ppj_info gauge",
        f'ppj_info{{version="{_label(service.version)}",algorithm="{_label(service.algorithm)}",'
        f'backend="{_label(service.settings.backend)}"}} 1',
        "# HELP ppj_max_count The largest count one request may ask for.",
        "# TYPE ppj_max_count gauge",
        f"ppj_max_count {service.settings.max_count}",
    ]
    for key, name, kind, text in _CACHE_METRICS:
        lines += [f"# HELP {name} {text}", f"# TYPE {name} {kind}", f"{name} {figures[key]}"]
    lines += [
        "# HELP ppj_http_responses_total HTTP responses sent, by status code.",
        "# TYPE ppj_http_responses_total counter",
    ]
    for code, n in sorted(service.responses.items()):
        lines.append(f'ppj_http_responses_total{{code="{code}"}} {n}')
    return ("\n".join(lines) + "\n").encode()
