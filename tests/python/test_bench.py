"""`ppj bench` end to end, small: the speed run and the accuracy run as real subprocesses.

Nothing here looks at a time: the checks are that every method ran, that the core benchmark
verified each pj-1 method bit for bit against cpu-reference, and that the accuracy study sees
what the sequence guarantees (zero stratification failures) and what the naive float loop breaks.
"""

from __future__ import annotations

import json
import re
import subprocess
import sys
from pathlib import Path

PPJ = [sys.executable, "-m", "ppj"]


def run_bench(args: list[str], clean_env: dict[str, str]) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [*PPJ, "bench", "--no-progress", "--no-plots", "--machine", "smoke", *args],
        env=clean_env,
        capture_output=True,
        text=True,
        timeout=300,
    )


def test_speed_run_measures_every_method(tmp_path: Path, clean_env) -> None:
    result = run_bench(["--max-level", "3", "--runs", "1", "--out-dir", str(tmp_path)], clean_env)
    assert result.returncode == 0, result.stderr[-2000:]
    report = json.loads((tmp_path / "smoke.json").read_text())
    core = report["core"]
    assert core["verified_equal_to_cpu_reference"] is True
    assert report["machine"]["cpu"] == core["machine"]["cpu"]  # one cpu model: the core's, read through ppj
    methods = {m["name"]: m for m in core["methods"]}
    every = ("paper-cpu-pj", "cpu-reference", "cpu", "cpu-index", "vulkan-level", "vulkan-index", "memset")
    for name in (*every, "inline-pj1", "inline-pmj02"):
        assert methods[name]["available"], (name, methods[name].get("reason"))
    timed = {(r["method"], r["count"]) for r in core["results"]}
    for name in methods:
        assert {(name, 16), (name, 64)} <= timed, name
    peers = {p["method"] for p in report["peers"]}
    assert {"sobol-f64", "numpy-f32", "numpy-f64", "ppj-auto-f32"} <= peers
    assert "paper-cpu-pj" in (tmp_path / "smoke.md").read_text()


def test_accuracy_run_sees_exact_pj1_and_a_broken_float_loop(tmp_path: Path, clean_env) -> None:
    result = run_bench(["--accuracy", "--quick", "--seeds", "8", "--out-dir", str(tmp_path)], clean_env)
    assert result.returncode == 0, result.stderr[-2000:]
    report = json.loads((tmp_path / "smoke-accuracy.json").read_text())
    subjects = {s["name"]: s for s in report["exactness"]["subjects"]}
    pj1 = [s for name, s in subjects.items() if name.startswith("pj-1 ")]
    assert len(pj1) >= 3
    for subject in pj1:
        assert all(level["failures"] == 0 for level in subject["levels"]), subject["name"]
    naive = subjects["naive float32 PJ"]["levels"]
    assert any(level["failures"] > 0 for level in naive if level["level"] >= 10)
    frames = report["frames"]  # blue noise for every algorithm, white for one seed per pixel
    for algorithm, per in frames["methods"].items():
        for spp in ("1", "2", "4", "16"):
            assert per["smooth"][spp]["lf"]["mean"] < 0.5, (algorithm, spp)
            assert 0.7 < per["smooth"][spp]["lf_one_seed_per_pixel"]["mean"] < 1.3, (algorithm, spp)
    assert any(t["what"].startswith("pmj02-1 frames") for t in frames["targets"])
    methods = report["integration"]["methods"]
    for integrand in ("disk", "triangle", "step", "gaussian", "bilinear"):
        pj = methods["pj-1"][integrand]["rmse_at_powers"]["1024"]
        random = methods["random"][integrand]["rmse_at_powers"]["1024"]
        assert pj < random / 3, (integrand, pj, random)


def test_plain_morton_order_has_stripes_and_frames_do_not() -> None:
    """The spectra behind the choice of map: the plain Morton order's error spectrum has peaks (stripes), the
    frames' is blue noise with none (8 frames of one sample per pixel, the step integrand)."""
    import ppj
    from ppj_bench import frames

    _, step, exact = frames.INTEGRANDS["step"]

    def errors(make) -> list:
        return [step(f[..., 0], f[..., 1]).mean(axis=2) - exact for f in (make(seed) for seed in range(1, 9))]

    plain = errors(lambda seed: frames._mapped_frame(ppj, 1, seed, "plain"))
    ours = errors(lambda seed: ppj.generate_frame(1, seed, width=128, height=128, dtype="float64"))
    _, peak_plain, _, _ = frames.spectrum_measures(plain)
    lf, peak, axis, _ = frames.spectrum_measures(ours)
    assert peak_plain > 100
    assert peak < 10 and lf < 0.5 and 0.7 < axis < 1.4, (lf, peak, axis)


def test_frame_speed_times_frames_and_generate_alike() -> None:
    import ppj
    from ppj_bench import frame_speed

    ticks = []
    result = frame_speed.run(ppj, 1, lambda: ticks.append(1), width=64, height=32)
    assert result["pairs"] == 64 * 32 * 16 * 4
    for name in ("frame cpu", "generate cpu"):
        assert result["methods"][name]["min_ms"] > 0, result["methods"][name]
    assert result["ratio_cpu"] > 0 and ticks
    assert "frame / generate" in frame_speed.markdown(result)


def test_http_hands_over_to_the_load_benchmark(clean_env) -> None:
    result = subprocess.run(
        [*PPJ, "bench", "--http", "--help"], env=clean_env, capture_output=True, text=True, timeout=60
    )
    assert result.returncode == 0, result.stderr[-2000:]
    assert result.stdout.startswith("usage: bench/http/run.py")  # its own arguments, not ppj bench's


def test_fuzz_http_hands_over_to_the_fuzz_run(clean_env) -> None:
    result = subprocess.run(
        [*PPJ, "bench", "--fuzz-http", "--help"], env=clean_env, capture_output=True, text=True, timeout=60
    )
    assert result.returncode == 0, result.stderr[-2000:]
    assert result.stdout.startswith("usage: bench/http/fuzz.py")


def test_every_method_has_its_plot_style() -> None:
    from ppj_bench import accuracy, plots, report

    methods = [*report.CORE_ORDER, *report.PEER_ORDER, *accuracy.METHOD_LABELS, "jittered-prefix"]
    assert [m for m in methods if m not in plots.STYLE] == []


def _thp_mode() -> str:
    """The kernel's transparent huge page mode ('always', 'madvise', 'never'), or '' without one."""
    try:
        text = Path("/sys/kernel/mm/transparent_hugepage/enabled").read_text()
    except OSError:
        return ""
    found = re.search(r"\[(\w+)\]", text)
    return found.group(1) if found else ""


def test_core_bench_buffers_are_huge_pages_where_the_kernel_grants_them(tmp_path: Path, clean_env) -> None:
    from ppj_bench import core

    out = tmp_path / "core.json"
    command = [str(core.find()), "--methods", "memset,memset-4k", "--counts", str(2**21), "--runs", "1"]
    result = subprocess.run(
        [*command, "--no-e2e", "--no-one-time", "--json", str(out)],
        env=clean_env,
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert result.returncode == 0, result.stderr[-2000:]
    report = json.loads(out.read_text())
    pages = {m["name"]: m["pages"] for m in report["methods"]}
    assert pages == {"memset": "2 MiB", "memset-4k": "4 KiB"}
    huge, small = report["buffers"]
    assert (huge["pages"], huge["alignment"], small["pages"]) == ("2 MiB", 2 << 20, "4 KiB")
    assert small["huge_bytes"] == 0, small
    mode = _thp_mode()
    assert huge["thp_enabled"] == mode
    if huge["huge_bytes"] == huge["bytes"]:
        assert mode in ("always", "madvise") and huge["why_not_huge"] == "", huge
    elif mode in ("always", "madvise"):
        # Granted unless the kernel had no free 2 MiB page, and then the report says so.
        assert huge["thp_fault_fallback_during_touch"] > 0, huge
        assert "thp_fault_fallback rose by" in huge["why_not_huge"], huge
    else:
        assert huge["huge_bytes"] == 0 and "transparent huge pages" in huge["why_not_huge"], huge
    assert f"{huge['huge_bytes'] >> 20} MiB of it in huge pages" in result.stdout


def test_the_floor_pass_gives_the_cpu_over_memset_ratios() -> None:
    """cpu/memset comes from the floor pass (cpu and the floors alone), the full run's figure is listed beside it."""
    from ppj_bench import core, machine, report, speed

    binary = core.find()
    n = str(4**11)
    floor, _ = core.run_timing(
        binary, ["--counts", n, "--runs", "1", "--methods", speed.FLOAT64_METHODS, "--no-e2e", "--no-one-time"]
    )
    full, _ = core.run_timing(
        binary,
        ["--counts", n, "--runs", "1", "--methods", "cpu,memset,memset-4k", "--no-e2e", "--no-one-time", "--no-verify"],
    )

    def median(result: dict, method: str) -> float:
        return next(r["median_ms"] for r in result["results"] if r["method"] == method and r["count"] == 4**11)

    ratios = {r["key"]: r for r in speed.ratios(full, [], None, None, None, floor)}
    assert ratios["cpu/memset"]["value"] == median(floor, "cpu") / median(floor, "memset")
    assert ratios["cpu-1t/memset"]["value"] == median(floor, "cpu-1t") / median(floor, "memset")
    assert ratios["cpu/memset, full run"]["value"] == median(full, "cpu") / median(full, "memset")
    assert "floor pass" in ratios["cpu/memset"]["meaning"] and "cold floor" in ratios["cpu/memset, full run"]["meaning"]
    result = {"label": "smoke", "command": "test", "machine": machine.describe(None), "core": full, "core_floor": floor}
    text = report.speed_markdown(result, "smoke")
    assert "## The floor pass: cpu and the floors alone, float32 at 4^11" in text
    assert (
        f"| 4194304 (4^11) minimum | {report.ms(next(r['min_ms'] for r in floor['results'] if r['method'] == 'cpu'))}"
        in text
    )
    # Without a floor pass there is no cpu/memset claim, only the full run's figure.
    plain = {r["key"] for r in speed.ratios(full, [], None)}
    assert "cpu/memset" not in plain and "cpu/memset, full run" in plain
