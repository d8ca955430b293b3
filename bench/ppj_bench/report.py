"""Markdown tables of the results."""

from __future__ import annotations

from typing import Any

from ppj_bench import paper
from ppj_bench.speed import PEERS
from ppj_bench.speed import batch_label as speed_label

CORE_ORDER = [
    "paper-cpu-pj",
    "cpu-reference",
    "cpu",
    "cpu-1t",
    "cpu-index",
    "vulkan-level",
    "vulkan-index",
    "inline-pj1",
    "inline-pmj02",
    "memset",
    "memset-4k",
    "memset-nt",
]
# The second core table: pmj02-1 and padded pairs beside pj-1's fast paths and the floor.
PMJ02_ORDER = [
    "cpu",
    "cpu-pmj02",
    "cpu-reference-pmj02",
    "vulkan-level",
    "vulkan-pmj02",
    "cpu-d4",
    "cpu-pmj02-d4",
    "memset",
]
PEER_ORDER = list(PEERS)


def ms(value: float | None) -> str:
    if value is None:
        return "-"
    if value < 0.001:
        return f"{value:.2g}"
    if value < 0.1:
        return f"{value:.4f}"
    if value < 10:
        return f"{value:.3f}"
    return f"{value:.1f}"


def count_label(n: int) -> str:
    k = 0
    while 4**k < n:
        k += 1
    return f"{n} (4^{k})" if 4**k == n else str(n)


def table(header: list[str], rows: list[list[str]]) -> str:
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(r) + " |" for r in rows]
    return "\n".join(lines)


def _lookup(rows: list[dict[str, Any]]) -> dict[tuple[str, int], dict[str, Any]]:
    return {(r["method"], r["count"]): r for r in rows}


def environment(result: dict[str, Any]) -> str:
    m = result["machine"]
    lines = [
        f"- date: {m['date']}",
        f"- CPU: {m['cpu']}, {m['cpu_count']} logical CPUs ({m['os']})",
    ]
    for d in m.get("vulkan_devices", []):
        lines.append(
            f"- Vulkan device: {d.get('deviceName', '?')} ({d.get('deviceType', '?')}), driver "
            f"{d.get('driverName', '?')} {d.get('driverInfo', '')}, API {d.get('apiVersion', '?')}"
        )
    if m.get("nvidia_smi"):
        lines.append(f"- nvidia-smi: {m['nvidia_smi']}")
    lines.append(
        f"- Python {m['python']}, numpy {m.get('numpy')}, scipy {m.get('scipy')}, ppj {m.get('ppj')}"
        + (f", OPENBLAS_CORETYPE={m['OPENBLAS_CORETYPE']}" if m.get("OPENBLAS_CORETYPE") else "")
    )
    lines.append(f"- command: `{result['command']}`")
    return "\n".join(lines)


def _cell(row: dict[str, Any] | None) -> str:
    """A table cell: the median and, in parentheses, the minimum of a result row."""
    return f"{ms(row['median_ms'])} ({ms(row['min_ms'])})" if row and "median_ms" in row else "-"


def _table1(core: dict[str, Any], methods: list[str], available: dict[str, Any]) -> list[str]:
    rows = _lookup(core["results"])
    paper_rows = {row[0]: row for row in paper.TABLE1}
    header = ["samples"] + [m if available[m]["available"] else f"{m} (n/a)" for m in methods]
    header += ["seed: PJ CPU (i7-5960X)", "seed: GPU (GTX 980Ti)"]
    body = []
    for n in core["counts"]:
        p = paper_rows.get(n)
        body.append(
            [count_label(n)]
            + [_cell(rows.get((m, n))) for m in methods]
            + [ms(p[1]) if p else "-", ms(p[2]) if p else "-"]
        )
    out = [
        f"## Table 1 on this machine: time to generate, ms (median of {core['runs']} interleaved runs, minimum in "
        f"parentheses), {core['dtype']} output into a preallocated, touched buffer",
        "",
        table(header, body),
        "",
        "The last two columns are the seed paper's own Table 1 (its hardware, not this machine).",
        "",
    ]
    for buffer in core.get("buffers", []):
        why = f": {buffer['why_not_huge']}" if buffer.get("why_not_huge") else ""
        out.append(
            f"- buffer of {buffer['pages']} pages ({buffer['bytes'] >> 20} MiB): "
            f"{max(buffer['huge_bytes'], 0) >> 20} MiB of it in huge pages{why}"
        )
    if core.get("buffers"):
        out.append("")
    return out


def _floor_pass(floor: dict[str, Any] | None) -> list[str]:
    if not floor:
        return []
    rows_floor = _lookup(floor["results"])
    names = [m["name"] for m in floor["methods"] if m["available"]]
    median = [count_label(4**11) + " median"]
    minimum = [count_label(4**11) + " minimum"]
    for m in names:
        r = rows_floor.get((m, 4**11))
        median.append(ms(r["median_ms"]) if r and "median_ms" in r else "-")
        minimum.append(ms(r["min_ms"]) if r and "min_ms" in r else "-")
    return [
        f"## The floor pass: cpu and the floors alone, float32 at 4^11 (32 MiB), ms over {floor['runs']}"
        " interleaved runs",
        "",
        table(["samples", *names], [median, minimum]),
        "",
    ]


def _float64_pass(wide: dict[str, Any] | None) -> list[str]:
    if not wide:
        return []
    rows64 = _lookup(wide["results"])
    names = [m["name"] for m in wide["methods"] if m["available"]]
    line = [count_label(4**11)] + [_cell(rows64.get((m, 4**11))) for m in names]
    return [
        f"## float64 at 4^11 (64 MiB of output): ms, median of {wide['runs']} interleaved runs (minimum)",
        "",
        table(["samples", *names], [line]),
        "",
    ]


def _pmj02_table(core: dict[str, Any], second: list[str], available: dict[str, Any]) -> list[str]:
    if not any(m.endswith("pmj02") or m.endswith("-d4") for m in second):
        return []
    rows = _lookup(core["results"])
    body = [[count_label(n)] + [_cell(rows.get((m, n))) for m in second] for n in core["counts"]]
    return [
        "## pmj02-1 and padded pairs: time to generate, ms (median, minimum in parentheses; same runs)",
        "",
        table(["samples"] + [m if available[m]["available"] else f"{m} (n/a)" for m in second], body),
        "",
        "`*-pmj02`: pmj02-1; `*-d4`: 4 padded pairs per sample (dimensions=4, 4x the bytes of a plain "
        "sample); the others pj-1.",
        "",
    ]


def _end_to_end(core: dict[str, Any], methods: list[str], available: dict[str, Any]) -> list[str]:
    out = []
    unavailable = [m for m in methods if not available[m]["available"]]
    for m in unavailable:
        out.append(f"- `{m}` unavailable: {available[m]['reason']}")
    if unavailable:
        out.append("")
    rows = _lookup(core["results"])
    body = []
    for n in core["counts"]:
        line = [count_label(n)]
        for m in methods:
            r = rows.get((m, n))
            line.append(ms(r.get("e2e_median_ms")) if r else "-")
        body.append(line)
    return [
        *out,
        "## End to end: a fresh buffer per call, allocated as ppj.generate allocates its arrays (allocation and "
        "first-touch page faults included), median ms",
        "",
        table(["samples", *methods], body),
        "",
    ]


# The one-time figures of the core program, by key, in the order of their table.
ONE_TIME_LABELS = {
    "raw_instance_ms": "Vulkan instance creation (the backend's context alone)",
    "raw_device_ms": "Vulkan device creation (the backend's context alone)",
    "cold_create_ms": "vulkan backend creation (instance, device, pipelines), empty shader cache",
    "cold_backend_instance_ms": "- of which instance (the backend's own timer)",
    "cold_backend_device_ms": "- of which device choice and creation",
    "cold_backend_pipelines_ms": "- of which shader modules + both compute pipelines, empty cache",
    "cold_backend_first_dispatch_ms": "- of which the first dispatch of each kernel (warm-up), empty cache",
    "warm_create_ms": "vulkan backend creation, filled shader cache",
    "warm_backend_pipelines_ms": "- of which shader modules + both compute pipelines, filled cache",
    "warm_backend_first_dispatch_ms": "- of which the first dispatch of each kernel, filled cache",
    "cold_first_level_ms": "first level-kernel call after creation (1024 samples), empty cache",
    "cold_first_index_ms": "first index-kernel call after creation (1024 samples), empty cache",
    "warm_first_level_ms": "first level-kernel call, filled cache",
    "warm_first_index_ms": "first index-kernel call, filled cache",
    "cold_second_level_ms": "second level-kernel call (1024 samples)",
    "cold_second_index_ms": "second index-kernel call (1024 samples)",
}
ONE_TIME_CHILDREN = {
    "raw_": "context child",
    "cold_": "backend child, empty cache",
    "warm_": "backend child, filled cache",
}


def _one_time(one: dict[str, Any] | None) -> list[str]:
    if not one or not one.get("figures_ms"):
        return []
    body = []
    for key, text in ONE_TIME_LABELS.items():
        fig = one["figures_ms"].get(key)
        if fig and "median_ms" in fig:
            body.append([text, ms(fig["median_ms"]), ms(fig["min_ms"])])
    for key, fig in one["figures_ms"].items():
        if "error" in fig:
            body.append([ONE_TIME_CHILDREN.get(key, key), "error: " + fig["error"], ""])
    return [
        f"## One-time costs of the vulkan backend ({one.get('device', '')}; {one.get('repeats')} child processes each)",
        "",
        table(["what", "median ms", "min ms"], body),
        "",
    ]


def _core_sections(result: dict[str, Any], core: dict[str, Any]) -> list[str]:
    available = {m["name"]: m for m in core["methods"]}
    methods = [m for m in CORE_ORDER if m in available]
    second = [m for m in PMJ02_ORDER if m in available]
    out = _table1(core, methods, available)
    out += _floor_pass(result.get("core_floor"))
    out += _float64_pass(result.get("core_float64"))
    pmj02 = _pmj02_table(core, second, available)
    if pmj02:
        methods = methods + [m for m in second if m not in methods]
    out += pmj02
    out += _end_to_end(core, methods, available)
    return out + _one_time(core.get("one_time"))


def speed_markdown(result: dict[str, Any], stem: str) -> str:
    out = [f"# ppj bench: {result['label']}", "", environment(result), ""]
    core = result.get("core")
    if core:
        out += _core_sections(result, core)
    out += [peers_markdown(result), ratios_markdown(result)]
    out += [
        "## Plots",
        "",
        f"![time against count]({stem}-time.png)",
        "",
        f"![ns per sample]({stem}-ns-per-sample.png)",
        "",
    ]
    return "\n".join(out)


def _peers_table(peers: list[dict[str, Any]]) -> list[str]:
    if not peers:
        return []
    rows = _lookup(peers)
    methods = [m for m in PEER_ORDER if any(r["method"] == m for r in peers)]
    counts = sorted({r["count"] for r in peers})
    body = []
    for n in counts:
        line = [count_label(n)]
        for m in methods:
            r = rows.get((m, n))
            line.append(ms(r["median_ms"]) if r and "median_ms" in r else ("error" if r else "-"))
        body.append(line)
    out = [
        "## From Python, with a new array per call: the peers and ppj.generate, median ms",
        "",
        table(["samples", *methods], body),
        "",
    ]
    return out + [f"- `{m}`: `{PEERS[m]}`" for m in methods] + [""]


def _batch(many: dict[str, Any] | None) -> list[str]:
    if not many or "median_ms" not in many["generate_many"]:
        return []
    out = [
        f"generate_many({many['count']}, {many['seeds']} seeds): {ms(many['generate_many']['median_ms'])} ms; "
        f"{many['seeds']} separate generate({many['count']}, seed=s) calls: "
        f"{ms(many['separate_calls']['median_ms'])} ms (medians).",
        "",
    ]
    total = many["count"] * many["seeds"]
    figures = [
        (f"generate_many({many['count']}, seeds)", "generate_many"),
        (f"generate_many({many['count']}, seeds, out=)", "generate_many_out"),
        (f"generate({total})", "one_request"),
        (f"generate({total}, out=)", "one_request_out"),
    ]
    body = [
        [label, ms(many[key]["median_ms"]), f"{many[key]['median_ms'] * 1e6 / total:.3f}"]
        for label, key in figures
        if "median_ms" in many.get(key, {})
    ]
    return out + ([table(["call", "median ms", "ns per sample"], body), ""] if body else [])


def _batch_row(b: dict[str, Any]) -> list[str]:
    total = b["count"] * b["seeds"]
    times: list[float | None] = [b[key].get("median_ms") for key in ("generate_many", "separate_calls", "one_request")]
    many_ms, loop_ms, one_ms = times
    assert many_ms is not None
    return [
        speed_label(b),
        ms(many_ms),
        ms(loop_ms) if loop_ms is not None else "-",
        ms(one_ms) if one_ms is not None else "-",
        f"{loop_ms / many_ms:.3g}x" if loop_ms else "-",
        f"{many_ms / one_ms:.3g}x" if one_ms else "-",
        f"{many_ms * 1e6 / total:.3f}",
    ]


def _other_batches(batches: list[dict[str, Any]]) -> list[str]:
    extra = [b for b in batches if "median_ms" in b["generate_many"]]
    if not extra:
        return []
    header = [
        "batch",
        "generate_many ms",
        "separate calls ms",
        "one request ms",
        "separate / batch",
        "batch / one request",
        "ns per sample",
    ]
    return [
        f"The same batch ({extra[0]['seeds']} seeds of {extra[0]['count']} samples, new arrays, medians) for the"
        " other algorithm and with padded pairs; with `dimensions` a sample is that many pairs:",
        "",
        table(header, [_batch_row(b) for b in extra]),
        "",
    ]


def peers_markdown(result: dict[str, Any]) -> str:
    out = _peers_table(result.get("peers") or [])
    out += _batch(result.get("generate_many"))
    out += _other_batches(result.get("batches") or [])
    return "\n".join(out)


def ratios_markdown(result: dict[str, Any]) -> str:
    out: list[str] = []
    if result.get("ratios"):
        body = []
        for r in result["ratios"]:
            value = "-" if r["value"] is None else (f"{r['value']:.3g}" + (" us" if r["unit"] == "us" else "x"))
            body.append([r["key"], value, r["meaning"]])
        out += [
            "## Ratios (4^11 = 4,194,304 samples, float32 where there is a choice)",
            "",
            table(["ratio", "value", "meaning"], body),
            "",
        ]
    return "\n".join(out)
