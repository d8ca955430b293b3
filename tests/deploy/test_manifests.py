"""The Kubernetes manifests in deploy/k8s, checked without a cluster: structure, that the pieces refer to each other
correctly, that they agree with the Dockerfile, and that the cache tier's nginx.conf is deploy/nginx.conf (which
test_cache_tier.py runs) apart from the lines that must differ in a cluster, and passes `nginx -t`."""

from __future__ import annotations

import re
import shutil
import subprocess
from pathlib import Path

import pytest
import yaml
from deploy_support import REPO

K8S = REPO / "deploy" / "k8s"


def _objects() -> list[dict]:
    docs = []
    for path in sorted(K8S.glob("*.yaml")):
        docs += [d for d in yaml.safe_load_all(path.read_text()) if d]
    return docs


def _one(kind: str, name: str) -> dict:
    found = [d for d in _objects() if d["kind"] == kind and d["metadata"]["name"] == name]
    assert len(found) == 1, (kind, name, len(found))
    return found[0]


def test_every_object_is_in_the_namespace() -> None:
    objs = _objects()
    kinds = sorted(d["kind"] for d in objs)
    assert kinds == sorted(
        ["Namespace", "Deployment", "Deployment", "Service", "Service", "Service", "ConfigMap", "PodDisruptionBudget"]
    ), kinds
    for d in objs:
        assert d.get("apiVersion"), d["metadata"]
        if d["kind"] != "Namespace":
            assert d["metadata"]["namespace"] == "ppj", d["metadata"]


def test_services_select_their_deployments_pods() -> None:
    deployments = {d["metadata"]["name"]: d for d in _objects() if d["kind"] == "Deployment"}
    targets = {"ppj": "ppj", "ppj-replicas": "ppj", "ppj-cache": "ppj-cache"}
    for svc_name, dep_name in targets.items():
        svc = _one("Service", svc_name)
        dep = deployments[dep_name]
        labels = dep["spec"]["template"]["metadata"]["labels"]
        assert svc["spec"]["selector"].items() <= labels.items(), (svc_name, svc["spec"]["selector"], labels)
        assert dep["spec"]["selector"]["matchLabels"].items() <= labels.items()
        port_names = {p["name"] for c in dep["spec"]["template"]["spec"]["containers"] for p in c["ports"]}
        for port in svc["spec"]["ports"]:
            assert port["targetPort"] in port_names, (svc_name, port)
    assert _one("Service", "ppj-replicas")["spec"]["clusterIP"] == "None"  # headless: one record per pod


def test_service_deployment_matches_the_image() -> None:
    dockerfile = (REPO / "Dockerfile").read_text()
    uid = int(re.search(r"--uid (\d+)", dockerfile).group(1))
    exposed = int(re.search(r"^EXPOSE (\d+)$", dockerfile, re.MULTILINE).group(1))
    pod = _one("Deployment", "ppj")["spec"]["template"]["spec"]
    (ctr,) = pod["containers"]
    assert pod["securityContext"]["runAsNonRoot"] is True
    assert pod["securityContext"]["runAsUser"] == uid
    assert ctr["securityContext"]["readOnlyRootFilesystem"] is True
    assert ctr["securityContext"]["allowPrivilegeEscalation"] is False
    assert ctr["ports"][0]["containerPort"] == exposed
    for probe in ("startupProbe", "readinessProbe", "livenessProbe"):
        assert ctr[probe]["httpGet"] == {"path": "/healthz", "port": "http"}, probe
    env = {e["name"]: e["value"] for e in ctr["env"]}
    assert env["PPJ_PORT"] == str(exposed)
    # The memory limit leaves room above the cache bound for the rest of the process.
    units = {"Mi": 1 << 20, "Gi": 1 << 30, "MiB": 1 << 20, "GiB": 1 << 30}

    def size(text: str) -> int:
        m = re.fullmatch(r"(\d+)([A-Za-z]+)", text)
        return int(m.group(1)) * units[m.group(2)]

    assert size(ctr["resources"]["limits"]["memory"]) >= size(env["PPJ_CACHE_BYTES"]) + (256 << 20)
    assert ctr["resources"]["requests"]["cpu"]
    mounts = {m["mountPath"] for m in ctr["volumeMounts"]}
    assert "/tmp" in mounts  # the only writable places with a read-only root


def _normalise(conf: str) -> list[str]:
    """Directives only, with the lines that differ by design between the file and the cluster dropped."""
    lines = []
    in_upstream = False
    for raw in conf.splitlines():
        line = raw.split("#", 1)[0].strip() if not raw.strip().startswith("return") else raw.strip()
        if not line:
            continue
        if line.startswith("upstream "):
            in_upstream = True
        if in_upstream:
            if line == "}":
                in_upstream = False
            continue
        if re.match(r"(pid|error_log|access_log|resolver) ", line):
            continue
        lines.append(line)
    return lines


def _configmap_conf() -> str:
    return _one("ConfigMap", "ppj-nginx")["data"]["nginx.conf"]


def test_cache_tier_config_is_deploy_nginx_conf() -> None:
    assert _normalise(_configmap_conf()) == _normalise((REPO / "deploy" / "nginx.conf").read_text())
    conf = _configmap_conf()
    assert re.search(r"server ppj-replicas\.ppj\.svc\.cluster\.local:8000 resolve", conf)
    assert "zone ppj_replicas" in conf
    assert "listen 8080;" in conf
    dep = _one("Deployment", "ppj-cache")["spec"]["template"]["spec"]
    assert dep["containers"][0]["ports"][0]["containerPort"] == 8080


def test_cache_tier_config_passes_nginx_t(tmp_path: Path) -> None:
    nginx = shutil.which("nginx") or "/usr/sbin/nginx"
    if not Path(nginx).exists():
        pytest.fail("nginx is not installed: run scripts/install-deps.sh deploy (make test does)")
    conf = _configmap_conf()
    # nginx here is older than 1.27.3 (no `resolve` in upstream) and cannot resolve cluster names: the upstream
    # becomes a loopback address; everything else is checked as it stands, paths moved under tmp_path.
    conf = re.sub(r"^\s*resolver .*$", "", conf, flags=re.MULTILINE)
    conf = re.sub(r"^\s*zone ppj_replicas .*$", "", conf, flags=re.MULTILINE)
    conf = conf.replace("ppj-replicas.ppj.svc.cluster.local:8000 resolve", "127.0.0.1:9")
    conf = conf.replace("/var/cache/nginx/", f"{tmp_path}/").replace("pid /tmp/nginx.pid", f"pid {tmp_path}/pid")
    conf = conf.replace("error_log /dev/stderr", f"error_log {tmp_path}/error.log")
    (tmp_path / "nginx.conf").write_text(conf)
    r = subprocess.run(
        [nginx, "-t", "-p", f"{tmp_path}/", "-c", str(tmp_path / "nginx.conf"), "-g", "daemon off;"],
        capture_output=True, text=True, timeout=30, check=False,
    )  # fmt: skip
    assert r.returncode == 0, r.stderr
