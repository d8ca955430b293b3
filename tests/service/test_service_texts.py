"""The service's texts name every algorithm it serves (ppj.ALGORITHMS): `ppj serve --help`, the package's text and
description, /v1/info, the OpenAPI document and the /docs page."""

from __future__ import annotations

import subprocess
import sys
import tomllib
from pathlib import Path

import ppj
import ppj_service
from ppj_service import names

ROOT = Path(__file__).parents[2]


def test_serve_help_names_every_algorithm():
    result = subprocess.run(
        [sys.executable, "-m", "ppj_service", "--help"], capture_output=True, text=True, timeout=60, check=True
    )
    text = " ".join(result.stdout.split())
    for name in ppj.ALGORITHMS:
        assert f"{name}:" in text, name
    assert "pj-1 only" not in text


def test_the_package_texts_name_every_algorithm():
    description = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]["description"]
    for name in ppj.ALGORITHMS:
        assert name in description and name in (ppj_service.__doc__ or ""), name


def test_info_openapi_and_docs_name_every_algorithm(client):
    info = client.get("/v1/info").json()
    assert info["algorithms"] == list(ppj.ALGORITHMS)
    spec = client.get("/openapi.json").json()
    samples = spec["paths"]["/v1/samples"]["get"]
    parameter = next(p for p in samples["parameters"] if p["name"] == "algorithm")
    page = client.get("/docs").text
    for name in ppj.ALGORITHMS:
        assert name in spec["info"]["summary"] and name in samples["summary"], name
        assert f"{name}:" in parameter["description"] and name in page, name


def test_a_name_without_a_description_is_still_named(monkeypatch):
    monkeypatch.setattr(ppj, "ALGORITHMS", (*ppj.ALGORITHMS, "new-1"))
    assert names.listed().endswith(", new-1") and names.described().endswith("; new-1")
    assert names.described().startswith("pj-1: progressive jittered")
