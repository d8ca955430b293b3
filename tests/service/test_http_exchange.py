"""The exchange (exchange.py) of one request and its response, driven in-process: what an app sends that cannot go
out (bad status, field names, values or lengths) is a 500 or an aborted connection, never a split response; the
framing of each kind of answer; receive() and the disconnect; the app's failures at each stage."""

from __future__ import annotations

import pytest

from ppj_service.heads import BadHead, bad_field, render_head

from .httpkit import App, _shut_loops, client, parse  # noqa: F401


def answer(path: str, method: str = "GET", version: str = "1.1") -> tuple[App, object, list]:
    app = App()
    c = client(app)
    c.send(f"{method} {path} HTTP/{version}\r\nhost: x\r\n\r\n".encode())
    if c.transport.aborted:  # a response cut short on purpose: h11 rightly refuses it
        return app, c, []
    return app, c, parse(c.output(), [method], closed=c.transport.closed)


@pytest.mark.parametrize(
    "path",
    [
        "/crlf-value", "/lf-value", "/cr-value", "/nul-value", "/bad-name", "/colon-name", "/empty-name",
        "/str-header", "/status-1xx", "/status-big", "/status-text", "/bad-length", "/two-lengths",
        "/signed-length", "/spaced-length", "/unicode-length", "/upper-name",
    ],
)  # fmt: skip
def test_a_head_the_app_should_not_send_is_a_500_and_none_of_it_goes_out(path):
    _app, c, answers = answer(path)
    [(status, headers, body)] = answers
    assert status == 500 and headers["connection"] == "close" and body.startswith(b"{")
    out = c.output()
    assert b"injected" not in out and b"x-a" not in out and b"bad" not in out and out.count(b"HTTP/1.1") == 1
    assert c.counted == [500]


def test_two_equal_lengths_are_one():
    _, _, [(status, headers, body)] = answer("/same-lengths")
    assert (status, headers["content-length"], body) == (200, "3", b"bad")


@pytest.mark.parametrize("path", ["/over-length", "/over-length-later", "/under-length"])
def test_a_body_that_breaks_its_content_length_aborts_the_connection(path):
    app, c, _ = answer(path)
    assert c.transport.aborted and isinstance(app.raised[-1], RuntimeError)
    assert b"12345" not in c.output()


def test_204_has_neither_length_nor_body_and_304_keeps_its_length_but_no_body():
    _, c, [(status, headers, body)] = answer("/nocontent")
    assert status == 204 and "content-length" not in headers and "transfer-encoding" not in headers
    assert c.output().endswith(b"\r\n\r\n") and not c.transport.closed
    for path in ("/notmodified", "/notmodified-stream"):
        _, c, [(status, headers, body)] = answer(path)
        assert status == 304 and body == b"" and headers["etag"] == '"x"' and b"0123" not in c.output()
        assert "transfer-encoding" not in headers and not c.transport.closed


def test_head_has_the_headers_of_get_and_no_body():
    for path in ("/", "/length", "/big", "/big-length"):
        _, _get, [(_, get_headers, get_body)] = answer(path)
        _, head, [(status, headers, body)] = answer(path, "HEAD")
        assert status == 200 and body == b"" and get_body
        assert headers.keys() == get_headers.keys() and headers["content-length"] == get_headers["content-length"]
        assert head.output().endswith(b"\r\n\r\n")
    _, head, [(status, headers, body)] = answer("/stream", "HEAD")
    assert "content-length" not in headers and "transfer-encoding" not in headers and body == b""
    assert not head.transport.closed  # nothing to delimit: the connection stays
    _, head, [(status, headers, body)] = answer("/stream", "HEAD", "1.0")
    assert headers["connection"] == "close" and body == b""


def test_the_framing_of_each_kind_of_answer():
    _, c, [(_, headers, body)] = answer("/stream")
    assert headers["transfer-encoding"] == "chunked" and body == b"onetwothree"
    assert b"\r\n0\r\n\r\n" in c.output() and b"\r\n0\r\n\r\n3\r\n" not in c.output()  # the empty piece is no chunk
    _, c, [(_, headers, body)] = answer("/length")
    assert headers["content-length"] == "6" and body == b"abcdef"
    _, c, [(_, headers, body)] = answer("/big")
    assert headers["content-length"] == "100000" and body == b"b" * 100_000
    _, c, [(_, headers, body)] = answer("/big-length")
    assert list(headers).count("content-length") == 1 and body == b"b" * 100_000


def test_the_apps_connection_and_date_fields():
    _, c, [(_, headers, body)] = answer("/close")
    assert headers["connection"] == "close" and body == b"bye" and c.transport.closed
    _, c, [(_, headers, _)] = answer("/keep")
    assert "connection" not in headers and not c.transport.closed
    _, c, [(_, headers, _)] = answer("/date")
    assert headers["date"] == "Thu, 01 Jan 1970 00:00:00 GMT" and c.output().lower().count(b"\r\ndate:") == 1


def test_receive_after_the_response_is_the_request_then_the_disconnect_at_once():
    app, _c, [(status, _, _)] = answer("/after")
    request = {"type": "http.request", "body": b"", "more_body": False}
    assert status == 200 and app.received == [request, {"type": "http.disconnect"}]


@pytest.mark.parametrize("path", ["/raise", "/raise-after-start", "/return-nothing", "/return-started"])
def test_an_app_that_fails_before_its_body_is_a_500(path):
    _, c, [(status, headers, _)] = answer(path)
    assert status == 500 and headers["connection"] == "close" and c.transport.eof_written is False
    assert c.transport.closed


@pytest.mark.parametrize("path", ["/raise-mid-body", "/return-mid-body"])
def test_an_app_that_fails_mid_body_aborts_the_connection(path):
    _, c, _ = answer(path)
    assert c.transport.aborted and c.output().count(b"HTTP/1.1") == 1


def test_an_app_that_raises_after_its_answer_keeps_the_answer_and_closes():
    _, c, [(status, _headers, body)] = answer("/raise-after-end")
    assert (status, body) == (200, b"ok") and c.transport.closed


@pytest.mark.parametrize("path", ["/start-twice", "/odd-message", "/body-first", "/body-after-end"])
def test_messages_out_of_order_are_errors_of_the_app(path):
    app, c, answers = answer(path)
    assert isinstance(app.raised[-1], RuntimeError)
    assert c.transport.closed and answers[0][0] in (200, 500)


def test_the_head_writer_refuses_what_it_cannot_send():
    assert render_head(200, [(b"a", b"b")], b"") == b"HTTP/1.1 200 OK\r\na: b\r\n\r\n"
    assert render_head(299, [], b"") == b"HTTP/1.1 299 \r\n\r\n"
    assert render_head(200, [(b"a", b"tab\there")], b"") == b"HTTP/1.1 200 OK\r\na: tab\there\r\n\r\n"
    for status, fields in [(99, []), (600, []), (True, []), (200, [(b"a", "s")]), (200, [(b"a:", b"b")])]:
        with pytest.raises(BadHead):
            render_head(status, fields, b"")
    for status, fields in [(200, [(b"a b", b"1")]), (200, [(b"a", b"1\r")]), (200, [(b"a", b"\n")])]:
        with pytest.raises(BadHead):
            render_head(status, fields, b"")
    parts = [b"ok", b": ", b"1", b"\r\n", b"x", b": ", b"\x7f", b"\r\n"]
    assert bad_field(parts) == (b"x", b"\x7f") and bad_field(parts[:4]) is None


def test_an_app_that_raises_after_the_client_left_is_not_answered():
    app = App()
    c = client(app)
    c.send(b"GET /raise-on-disconnect HTTP/1.1\r\nhost: x\r\n\r\n")
    c.reset()
    assert isinstance(app.raised[-1], ValueError) and c.output() == b"" and c.loop.errors == []


def test_head_of_an_empty_body_without_a_length_says_no_length():
    _, c, [(status, headers, body)] = answer("/empty", "HEAD")
    assert status == 200 and body == b"" and "content-length" not in headers and not c.transport.closed
    _, c, [(status, headers, _body)] = answer("/empty")
    assert headers["content-length"] == "0"
