# ppj service image: the package is built into a wheel in a build stage and installed into a slim runtime
# stage that carries Mesa lavapipe (a Vulkan CPU driver) and the Vulkan loader, so the vulkan backend runs
# with or without a GPU. On a machine with an NVIDIA GPU, see docs/DEPLOY.md (NVIDIA Container Toolkit).
#
#   docker build -t ppj .                      (or: buildah bud --format docker -t ppj .)
#   docker run --init --rm -p 8000:8000 ppj
#
# BASE may name a local Debian 12 image (deploy/make-base-image.sh makes one with debootstrap).
ARG BASE=debian:bookworm-slim

FROM ${BASE} AS build
ENV DEBIAN_FRONTEND=noninteractive PIP_DISABLE_PIP_VERSION_CHECK=1 PIP_NO_CACHE_DIR=1
# System packages through the same script the README and CI use (check-deps.sh: it checks them after installing).
COPY scripts/install-deps.sh scripts/check-deps.sh /src/scripts/
RUN bash /src/scripts/install-deps.sh build && rm -rf /var/lib/apt/lists/*
COPY . /src
WORKDIR /src
# One wheel with the packages ppj, ppj_service and ppj_bench and the C++ extension (scikit-build-core).
# Behind a TLS-intercepting proxy, give pip its CA bundle as the optional build secret ca_bundle:
#   docker build --secret id=ca_bundle,src=/etc/ssl/certs/ca-certificates.crt .
RUN --mount=type=secret,id=ca_bundle,required=false \
    if [ -f /run/secrets/ca_bundle ]; then export PIP_CERT=/run/secrets/ca_bundle; fi \
 && python3 -m venv /opt/build-venv \
 && CMAKE_BUILD_PARALLEL_LEVEL="$(nproc)" /opt/build-venv/bin/pip wheel --no-deps --wheel-dir /wheels . \
 && ls -l /wheels

FROM ${BASE} AS runtime
ENV DEBIAN_FRONTEND=noninteractive PIP_DISABLE_PIP_VERSION_CHECK=1 PIP_NO_CACHE_DIR=1
COPY scripts/install-deps.sh scripts/check-deps.sh /tmp/deps/
RUN bash /tmp/deps/install-deps.sh runtime && rm -rf /var/lib/apt/lists/* /tmp/deps
COPY --from=build /wheels /wheels
RUN --mount=type=secret,id=ca_bundle,required=false \
    if [ -f /run/secrets/ca_bundle ]; then export PIP_CERT=/run/secrets/ca_bundle; fi \
 && python3 -m venv /opt/ppj \
 && /opt/ppj/bin/pip install "$(ls /wheels/ppj-*.whl)[serve]" \
 && rm -rf /wheels \
 && useradd --system --uid 10001 --user-group --home-dir /home/ppj --create-home --shell /usr/sbin/nologin ppj

# MALLOC_MMAP_THRESHOLD_: glibc maps every buffer over 128 KiB on its own and returns it to the system when freed,
# instead of raising the threshold and keeping freed sample buffers in its heaps; resident memory then stays near
# the cache bound (docs/DEPLOY.md, "Limits and hardening", has the figures).
# Inside a container the service must listen on all interfaces to be reachable through a published port
# (outside one, `ppj serve` binds 127.0.0.1). PPJ_PORT, PPJ_BACKEND, PPJ_CACHE_BYTES and PPJ_MAX_COUNT
# can be set with -e as well.
ENV PATH=/opt/ppj/bin:$PATH \
    PPJ_PORT=8000 \
    HOME=/home/ppj \
    XDG_RUNTIME_DIR=/tmp \
    XDG_CACHE_HOME=/home/ppj/.cache \
    PYTHONUNBUFFERED=1 \
    MALLOC_MMAP_THRESHOLD_=131072
USER ppj
WORKDIR /home/ppj
EXPOSE 8000
# No curl in the image: the health check is the image's own Python.
HEALTHCHECK --interval=30s --timeout=5s --start-period=20s --retries=3 \
    CMD ["python3", "-c", "import os, sys, urllib.request; r = urllib.request.urlopen('http://127.0.0.1:%s/healthz' % os.environ.get('PPJ_PORT', '8000'), timeout=4); sys.exit(0 if r.status == 200 else 1)"]
# Exec form: ppj is the process that gets SIGTERM: it finishes what it can within PPJ_SHUTDOWN_TIMEOUT and exits 0.
# Run with --init (docker/podman) so a minimal init reaps children and forwards signals.
STOPSIGNAL SIGTERM
CMD ["ppj", "serve", "--host", "0.0.0.0"]
