#!/usr/bin/env bash
# install-deps.sh - the Debian 12 packages ppj needs, installed only when missing.
#
#   scripts/install-deps.sh [GROUP ...]     groups: build runtime test deploy bench all (default: build test)
#
# build:   compilers, CMake, Vulkan headers and loader, glslang, GLM, pybind11, Python headers, patchelf (make wheel:
#          auditwheel repairs the wheel with it)
# runtime: what a running service needs (Vulkan loader, Mesa lavapipe, Python)
# test:    build + runtime + GoogleTest, the Khronos validation layer, vulkaninfo, clang-format (make lint), chromium (the explorer page's
#          headless-browser test)
# deploy:  nginx, buildah, podman, runc, catatonit, debootstrap (the container and cache-tier tests)
# bench:   wrk (the HTTP load benchmark, bench/http; without it the benchmark falls back to a slower Python client)
# The README's make targets, .ci/run and the Dockerfile all call this one script. Packages go in with
# --no-install-recommends, so a Recommends that a tool needs at run time is listed here itself (catatonit: podman
# run --init). After installing, scripts/check-deps.sh checks that every program and file the groups stand for is there.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)

groups=("$@")
[ ${#groups[@]} -gt 0 ] || groups=(build test)

build=(g++ make cmake ninja-build pkg-config git libvulkan-dev glslang-tools libglm-dev pybind11-dev
       python3 python3-dev python3-venv python3-pip patchelf)
runtime=(libvulkan1 mesa-vulkan-drivers python3 python3-venv ca-certificates)
test=("${build[@]}" "${runtime[@]}" googletest libgtest-dev vulkan-validationlayers vulkan-tools curl clang-format
      chromium)
deploy=(nginx-light buildah podman runc catatonit debootstrap uidmap slirp4netns fuse-overlayfs)
bench=(wrk)

wanted=()
for group in "${groups[@]}"; do
    case "$group" in
        build) wanted+=("${build[@]}") ;;
        runtime) wanted+=("${runtime[@]}") ;;
        test) wanted+=("${test[@]}") ;;
        deploy) wanted+=("${deploy[@]}") ;;
        bench) wanted+=("${bench[@]}") ;;
        all) wanted+=("${test[@]}" "${deploy[@]}" "${bench[@]}") ;;
        *) echo "install-deps.sh: unknown group '$group' (build, runtime, test, deploy, bench, all)" >&2; exit 2 ;;
    esac
done

missing=()
for package in $(printf '%s\n' "${wanted[@]}" | sort -u); do
    if ! dpkg-query -W -f='${Status}' "$package" 2>/dev/null | grep -q "install ok installed"; then
        missing+=("$package")
    fi
done

if [ ${#missing[@]} -eq 0 ]; then
    exit 0
fi

echo "install-deps.sh: installing ${missing[*]}"
sudo=()
if [ "$(id -u)" -ne 0 ]; then
    if ! command -v sudo >/dev/null; then
        echo "install-deps.sh: installing packages needs root: run this as root, or install sudo" >&2
        exit 1
    fi
    sudo=(sudo)
fi
"${sudo[@]}" env DEBIAN_FRONTEND=noninteractive apt-get update -qq
"${sudo[@]}" env DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends "${missing[@]}"
# The Dockerfile copies check-deps.sh next to this script; a copy of this script alone skips the check.
if [ -f "$here/check-deps.sh" ]; then
    bash "$here/check-deps.sh" "${groups[@]}"
fi
