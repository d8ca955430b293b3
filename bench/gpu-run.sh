#!/usr/bin/env bash
# gpu-run.sh - the benchmarks on a machine with a real GPU and its Vulkan driver (e.g. NVIDIA's).
#
#   bench/gpu-run.sh [OUT_DIR]        (default: bench/results/gpu)
#
# Builds the core benchmark (build-gpu/, or $BUILD), runs it over 4^2..4^12, installs ppj into a
# virtual environment there when python3 -m venv and pip work, runs `ppj bench --quick`, and
# writes everything with the device name and driver version (vulkaninfo --summary, nvidia-smi)
# into OUT_DIR. Set ACCURACY=1 to add `ppj bench --accuracy` (the same figures on any machine,
# plus the trade plot with this machine's timings). It runs without a GPU too (on Mesa lavapipe),
# but says so: the figures are then this CPU's.
set -euo pipefail

here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
root="$(cd "$here/.." && pwd)"
cd "$root"
out="${1:-$root/bench/results/gpu}"
build="${BUILD:-$root/build-gpu}"
export XDG_RUNTIME_DIR="${XDG_RUNTIME_DIR:-/tmp}"
mkdir -p "$out"

say() { printf 'gpu-run: %s\n' "$*" >&2; }

# 1. Tools: the project's own package script when something is missing (Debian, root or sudo).
need=()
for tool in cmake c++ glslangValidator; do
    command -v "$tool" >/dev/null 2>&1 || need+=("$tool")
done
if [ ${#need[@]} -gt 0 ]; then
    say "missing ${need[*]}: running scripts/install-deps.sh build"
    bash scripts/install-deps.sh build
fi
generator=()
command -v ninja >/dev/null 2>&1 && generator=(-G Ninja)

# 2. The device and driver, before anything else can fail.
{
    echo "date: $(date -u +%Y-%m-%dT%H:%M:%SZ)"
    echo "cpu: $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2- | sed 's/^ //') ($(nproc) CPUs)"
    if command -v nvidia-smi >/dev/null 2>&1; then
        echo "nvidia-smi: $(nvidia-smi --query-gpu=name,driver_version,memory.total --format=csv,noheader 2>&1 | head -4)"
    else
        echo "nvidia-smi: not found"
    fi
    if command -v vulkaninfo >/dev/null 2>&1; then
        vulkaninfo --summary 2>/dev/null | grep -E 'deviceName|deviceType|driverName|driverInfo|driverVersion|apiVersion' || true
    else
        echo "vulkaninfo: not found (Debian: vulkan-tools)"
    fi
} | tee "$out/device.txt"
if ! grep -qE 'deviceType += PHYSICAL_DEVICE_TYPE_(DISCRETE|INTEGRATED)_GPU' "$out/device.txt"; then
    say "WARNING: no GPU Vulkan device found; the vulkan figures will be those of a CPU driver (lavapipe)"
fi

# 3. The core benchmark.
cmake -S . -B "$build" "${generator[@]}" -DCMAKE_BUILD_TYPE=Release -DPPJ_TESTS=OFF -DPPJ_BENCH=ON >/dev/null
cmake --build "$build" --target ppj_core_bench -j "$(nproc)"
core="$build/bench/ppj_core_bench"
"$core" --json "$out/core-float32.json" | tee "$out/core-float32.txt"

# 4. ppj bench --quick (peers and ppj.generate from Python) when a virtual environment can be made.
venv="$build/venv"
if python3 -m venv "$venv" >/dev/null 2>&1 && "$venv/bin/python" -m pip --version >/dev/null 2>&1; then
    "$venv/bin/python" -m pip install -q --upgrade pip
    "$venv/bin/python" -m pip install -q -C build-dir="$build/py" "$root[bench]"
    "$venv/bin/ppj" bench --quick --core-bench "$core" --out-dir "$out" --no-progress | tee "$out/ppj-bench-quick.txt"
    if [ "${ACCURACY:-0}" = 1 ]; then
        "$venv/bin/ppj" bench --accuracy --core-bench "$core" --out-dir "$out" --no-progress |
            tee "$out/ppj-bench-accuracy.txt"
    fi
else
    say "python3 -m venv or pip is not available: only the core benchmark ran"
fi
say "results in $out"
