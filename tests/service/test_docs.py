"""The /docs page: inline markdown rendered, examples on the origin the request came to and clickable, one real
response shown as the server sends it, HEAD described once as GET without the body."""

from __future__ import annotations

import base64
import hashlib
import html
import re
import socket

import pytest

from ppj_service.docs import inline

from .conftest import LiveServer


def _links(page: str) -> list[str]:
    return [html.unescape(h) for h in re.findall(r'<a href="([^"]+)"', page)]


def _section(page: str, anchor: str) -> str:
    start = page.index(f"<h2 id={anchor}>")
    end = page.find("<h2 ", start + 1)
    return page[start:end]


def test_inline_markdown_is_rendered(client):
    page = client.get("/docs").text
    assert "`" not in page  # no markdown left showing
    assert "<code>seed</code>" in page and "<code>x,y</code>" in page and "<code>format</code>" in page


@pytest.mark.parametrize(
    ("text", "rendered"),
    [
        ("a `b<c>` d", "a <code>b&lt;c&gt;</code> d"),
        ("see [the list](#problems).", 'see <a href="#problems">the list</a>.'),
        ("[x](javascript:alert(1))", "[x](javascript:alert(1))"),  # links only to paths and http(s)
        ("<b>&", "&lt;b&gt;&amp;"),
        ("an unpaired ` stays", "an unpaired ` stays"),
    ],
)
def test_the_markdown_subset(text, rendered):
    assert inline(text) == rendered


@pytest.mark.parametrize("host", ["example.org:9000", "ppj.example", "[::1]:8001", "10.0.0.7:80"])
def test_the_examples_name_the_origin_the_request_came_to(client, host):
    page = client.get("/docs", headers={"Host": host}).text
    assert f'href="http://{host}/v1/samples?count=16&amp;seed=7"' in page
    assert "127.0.0.1:8000" not in page and "testserver" not in page
    assert {link.split("/")[2] for link in _links(page) if link.startswith("http")} == {host}


@pytest.mark.parametrize("host", ['evil"><script>x</script>', "a b", "example.org/path", "x" * 300, "h:99999999"])
def test_a_malformed_host_is_never_echoed(client, host):
    page = client.get("/docs", headers={"Host": host}).text
    assert "<script>x" not in page and "example.org/path" not in page and "x" * 300 not in page
    assert 'href="http://127.0.0.1/v1/samples?count=16' in page  # the listening address instead


def test_each_origin_has_its_own_tag_and_304(client):
    a = client.get("/docs", headers={"Host": "a.example"})
    b = client.get("/docs", headers={"Host": "b.example"})
    assert a.headers["etag"] != b.headers["etag"] and a.headers["cache-control"] == "no-cache"
    again = client.get("/docs", headers={"Host": "a.example", "If-None-Match": a.headers["etag"]})
    assert again.status_code == 304 and again.content == b""
    assert client.get("/docs", headers={"Host": "b.example", "If-None-Match": a.headers["etag"]}).status_code == 200


def test_the_policy_allows_the_pages_own_style_only(client):
    r = client.get("/docs")
    style = re.search(r"<style>(.*?)</style>", r.text, re.S).group(1)
    digest = base64.b64encode(hashlib.sha256(style.encode()).digest()).decode()
    policy = r.headers["content-security-policy"]
    assert f"style-src 'sha256-{digest}'" in policy and "default-src 'none'" in policy
    assert "<script" not in r.text


def test_head_is_described_as_get_without_the_body(client):
    page = client.get("/docs").text
    head = _section(page, "headSamples")
    assert "As <code>GET /v1/samples</code>, without the body." in head
    assert "<table" not in head
    assert _section(page, "getSamples").count("<table") == 2  # parameters and responses, once


def test_every_link_on_the_live_page_answers(server: LiveServer):
    status, _, body = server.get("/docs")
    assert status == 200
    page = body.decode()
    links = _links(page)
    for wanted in ("/openapi.json", "/", "/healthz", "/v1/info", "/v1/samples?count=16&seed=7"):
        assert f"{server.base}{wanted}" in links, wanted
    for link in links:
        if link.startswith("#"):
            assert f"id={link[1:]}" in page, link
            continue
        assert link.startswith(server.base + "/"), link
        path = link[len(server.base) :]
        status, _, _ = server.get(path, method="HEAD")
        assert status == 200, link


def test_the_example_response_is_what_the_server_sends(server: LiveServer):
    _, _, body = server.get("/docs")
    shown = html.unescape(re.search(r"<pre id=example-response>(.*?)</pre>", body.decode(), re.S).group(1))
    head, _, shown_body = shown.partition("\n\n")
    status_line, *lines = head.split("\n")
    status, headers, got = server.get("/v1/samples?count=4&seed=7")
    assert status_line == "HTTP/1.1 200 OK" and status == 200
    assert shown_body.encode() == got
    for line in lines:
        name, _, value = line.partition(": ")
        assert headers[name] == value, name


def test_without_a_host_header_the_examples_name_the_listening_address(server: LiveServer):
    # HTTP/1.0 may leave Host out (an HTTP/1.1 request without one is refused, RFC 9112 3.2).
    with socket.create_connection(("127.0.0.1", server.port), timeout=30) as s:
        s.sendall(b"GET /docs HTTP/1.0\r\n\r\n")
        data = b""
        while chunk := s.recv(65536):
            data += chunk
    head, _, body = data.partition(b"\r\n\r\n")
    assert head.startswith(b"HTTP/1.1 200 "), head
    page = body.decode()
    assert f'href="{server.base}/v1/samples?count=16&amp;seed=7"' in page
