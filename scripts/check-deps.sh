#!/usr/bin/env bash
# check-deps.sh - whether everything the Makefile, the tests and the container tests use is on this machine and runs:
# the programs, files and probes behind each group of scripts/install-deps.sh (which runs this after it installs).
#
#   scripts/check-deps.sh [GROUP ...]     groups: build runtime test deploy bench all (default: build test)
#
# One line per thing that is missing or does not run (with what needs it); exit 1 if there is any, else 0.
# The lists name what the tools need, not the packages: a package left out of install-deps.sh (or a Recommends
# that --no-install-recommends drops) shows up here as the program or file it would have brought.
set -uo pipefail

groups=("$@")
[ ${#groups[@]} -gt 0 ] || groups=(build test)

# Programs in /usr/sbin (nginx, runc, debootstrap) are not on a normal user's PATH on Debian.
PATH=$PATH:/usr/local/sbin:/usr/sbin:/sbin
export XDG_RUNTIME_DIR=${XDG_RUNTIME_DIR:-/tmp}
scratch=$(mktemp -d "${TMPDIR:-/tmp}/ppj-check-deps.XXXXXX")
trap 'rm -rf "$scratch"' EXIT

problems=0
checked=0
problem() {
    echo "check-deps.sh: $1" >&2
    problems=$((problems + 1))
}

# need_cmd NAME WHY [ARG ...]: NAME is a program; with ARGs, `NAME ARG...` must also exit 0 (it loads and runs).
need_cmd() {
    local name=$1 why=$2
    shift 2
    checked=$((checked + 1))
    if ! command -v "$name" >/dev/null 2>&1; then
        problem "missing program $name: $why"
    elif [ $# -gt 0 ] && ! out=$("$name" "$@" 2>&1); then
        problem "$name $* failed ($why): $(printf '%s' "$out" | tail -n 3)"
    fi
}

# need_file PATTERN WHY: at least one file matches the glob PATTERN.
need_file() {
    local pattern=$1 why=$2 f
    checked=$((checked + 1))
    for f in $pattern; do
        [ -e "$f" ] && return 0
    done
    problem "missing file $pattern: $why"
}

# need_run WHY CMD...: CMD exits 0.
need_run() {
    local why=$1 out
    shift
    checked=$((checked + 1))
    if ! out=$("$@" 2>&1); then
        problem "$why: \`$*\` failed: $(printf '%s' "$out" | tail -n 3)"
    fi
}

venv_probe() {
    python3 -m venv "$scratch/venv" && "$scratch/venv/bin/python" -m pip --version
}

python_headers() {
    python3 -c 'import os, sys, sysconfig; sys.exit(not os.path.isfile(os.path.join(sysconfig.get_paths()["include"], "Python.h")))'
}

vulkan_probe() {
    local out
    out=$(vulkaninfo --summary 2>&1) || { printf '%s\n' "$out" | tail -n 3; return 1; }
    grep -q llvmpipe <<<"$out" || { echo "no llvmpipe (lavapipe) device in vulkaninfo --summary"; return 1; }
    grep -q VK_LAYER_KHRONOS_validation <<<"$out" || { echo "no VK_LAYER_KHRONOS_validation in vulkaninfo --summary"; return 1; }
}

check_build() {
    need_cmd git "clones this repository" --version
    need_cmd make "the Makefile" --version
    need_cmd g++ "compiles the core" --version
    need_cmd cmake "configures the core (make build, the Python wheel)" --version
    need_cmd ninja "the CMake generator" --version
    need_cmd pkg-config "finds the Vulkan loader" --version
    need_cmd glslangValidator "compiles the compute shaders at build time" --version
    need_cmd python3 "the .venv and the Python extension" --version
    need_file /usr/include/vulkan/vulkan.h "the Vulkan headers (libvulkan-dev)"
    need_run "the Vulkan loader for linking the C++ tests (libvulkan-dev)" pkg-config --exists vulkan
    need_file "/usr/share/cmake/glm/glmConfig.cmake" "GLM for the core (libglm-dev)"
    need_file "/usr/lib/cmake/pybind11/pybind11Config.cmake" "pybind11 for the extension (pybind11-dev)"
    need_run "Python.h for the extension (python3-dev)" python_headers
    need_run "pip for python3 (python3-pip)" python3 -m pip --version
    need_run "python3 -m venv with pip (python3-venv): the Makefile's .venv" venv_probe
    need_cmd patchelf "auditwheel repair in make wheel (patchelf)" --version
}

check_runtime() {
    need_cmd python3 "ppj serve" --version
    need_file "/usr/lib/*/libvulkan.so.1" "the Vulkan loader (libvulkan1)"
    need_file "/usr/share/vulkan/icd.d/lvp_icd*.json" "the lavapipe Vulkan driver (mesa-vulkan-drivers)"
    need_file /etc/ssl/certs/ca-certificates.crt "TLS for pip and git (ca-certificates)"
    # The build group makes the same venv.
    [ -n "${want[build]:-}" ] || need_run "python3 -m venv with pip (python3-venv)" venv_probe
}

chromium_probe() {
    # Headless, as tests/service/test_explorer.py runs it: a page loads and its DOM comes back.
    local out
    out=$(HOME="$scratch" timeout 60 chromium --headless=new --no-sandbox --disable-gpu \
        --user-data-dir="$scratch/chromium" --dump-dom 'data:text/html,<p id=ok>ok</p>' 2>&1) || {
        printf '%s\n' "$out" | tail -n 3
        return 1
    }
    grep -q 'id="ok"' <<<"$out" || { echo "chromium --dump-dom gave no page"; return 1; }
}

check_test() {
    need_file "/usr/lib/*/cmake/GTest/GTestConfig.cmake" "GoogleTest for the C++ tests (libgtest-dev)"
    need_file /usr/share/vulkan/explicit_layer.d/VkLayer_khronos_validation.json \
        "the Khronos validation layer the Vulkan tests run under (vulkan-validationlayers)"
    need_cmd vulkaninfo "lists the Vulkan devices and layers (vulkan-tools)"
    need_cmd curl "the README's and docs' examples" --version
    need_cmd clang-format "make lint's C++ format check (clang-format)" --version
    need_run "lavapipe and the validation layer seen by the Vulkan loader" vulkan_probe
    need_cmd chromium "the explorer page's headless-browser test (chromium)" --version
    need_run "chromium loads a page headless (the explorer page's test)" chromium_probe
}

check_deploy() {
    need_cmd nginx "the cache tier tests (nginx-light)" -v
    need_cmd buildah "builds the Dockerfile in the container tests" --version
    need_cmd podman "runs the image in the container tests" --version
    need_cmd runc "the OCI runtime of the container tests" --version
    need_cmd conmon "podman's container monitor" --version
    need_cmd /usr/libexec/podman/catatonit "the init of podman run --init (catatonit)" --version
    need_cmd debootstrap "makes the container tests' base image" --version
    need_cmd slirp4netns "podman's user-mode network" --version
    need_cmd fuse-overlayfs "overlay storage without kernel overlayfs" --version
    need_cmd newuidmap "podman's user namespaces (uidmap)"
    need_cmd newgidmap "podman's user namespaces (uidmap)"
}

check_bench() {
    need_cmd wrk "the HTTP load benchmark (ppj bench --http)"
}

# Each group's checks once, however the groups overlap (test includes build and runtime, all includes every group).
declare -A want=()
for group in "${groups[@]}"; do
    case "$group" in
        build | runtime | deploy | bench) want[$group]=1 ;;
        test) want[build]=1; want[runtime]=1; want[test]=1 ;;
        all) want[build]=1; want[runtime]=1; want[test]=1; want[deploy]=1; want[bench]=1 ;;
        *) echo "check-deps.sh: unknown group '$group' (build, runtime, test, deploy, bench, all)" >&2; exit 2 ;;
    esac
done
for group in build runtime test deploy bench; do
    if [ -n "${want[$group]:-}" ]; then
        "check_$group"
    fi
done

if [ "$problems" -gt 0 ]; then
    echo "check-deps.sh: $problems of $checked checks failed for ${groups[*]} (scripts/install-deps.sh ${groups[*]} installs" \
        "them; if it just ran, its package lists lack what is named above)" >&2
    exit 1
fi
echo "check-deps.sh: all $checked checks passed for ${groups[*]}"
