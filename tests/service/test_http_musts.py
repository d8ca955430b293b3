"""Each MUST of RFC 9112 and RFC 9110 that a server can break, one test each, in the order of the table in
docs/HTTP.md ("The MUSTs kept"). Driven in-process over the fake transport; every answer read with h11."""

from __future__ import annotations

import pathlib

import pytest

from .httpkit import App, _shut_loops, client, parse  # noqa: F401


def exchange(data: bytes, methods: list[str] | None = None, **limits: float) -> tuple[object, list]:
    c = client(App(), **limits)
    c.send(data)
    return c, parse(c.output(), methods, closed=c.transport.closed)


def refused(data: bytes, status: int = 400) -> bytes:
    c, answers = exchange(data)
    assert [s for s, _, _ in answers] == [status], answers
    assert answers[0][1]["connection"] == "close" and c.transport.eof_written
    return answers[0][2]


# ---- Host (RFC 9112 3.2) -------------------------------------------------------------------------------------


def test_must_host_missing_in_http_1_1_is_400():
    assert b"bad-host" in refused(b"GET / HTTP/1.1\r\n\r\n")


def test_must_host_repeated_is_400_in_either_version():
    refused(b"GET / HTTP/1.1\r\nhost: a\r\nhost: a\r\n\r\n")
    refused(b"GET / HTTP/1.0\r\nhost: a\r\nHost: b\r\n\r\n")


@pytest.mark.parametrize("value", [b"a b", b"a/b", b"a@b", b"[::1", b"a:b:c", b"a:8o", b"\xff", b"%4", b"a?"])
def test_must_host_invalid_is_400(value):
    refused(b"GET / HTTP/1.1\r\nhost: " + value + b"\r\n\r\n")


@pytest.mark.parametrize(
    "value", [b"", b"example.org", b"example.org:8080", b"10.0.0.7:80", b"[::1]:8000", b"[v1.x]", b"a%41b", b"h:"]
)
def test_must_host_valid_forms_are_served(value):
    _, answers = exchange(b"GET /host HTTP/1.1\r\nhost: " + value + b"\r\n\r\n")
    assert answers == [(200, answers[0][1], value)]


def test_http_1_0_may_omit_host():
    _, [(status, _, body)] = exchange(b"GET /host HTTP/1.0\r\n\r\n")
    assert (status, body) == (200, b"")


# ---- request-target forms (RFC 9112 3.2) --------------------------------------------------------------------


def test_must_absolute_form_is_accepted_and_its_authority_is_the_host():
    _, [(status, _, body)] = exchange(b"GET http://example.org:81/host?x=1 HTTP/1.1\r\nhost: other\r\n\r\n")
    assert (status, body) == (200, b"example.org:81")
    _, [(status, _, body)] = exchange(b"GET HTTPS://[::1]/host HTTP/1.1\r\nhost: a\r\n\r\n")
    assert (status, body) == (200, b"[::1]")
    refused(b"GET ftp://example.org/ HTTP/1.1\r\nhost: a\r\n\r\n")


def test_must_asterisk_only_with_options_answered_200_with_allow_and_length_0():
    c, [(status, headers, body)] = exchange(b"OPTIONS * HTTP/1.1\r\nhost: a\r\n\r\n")
    assert (status, headers["allow"], headers["content-length"], body) == (200, "GET, HEAD", "0", b"")
    assert not c.transport.closed
    _, answers = exchange(b"OPTIONS * HTTP/1.0\r\nconnection: keep-alive\r\n\r\nOPTIONS * HTTP/1.0\r\n\r\n")
    assert [h["connection"] for _, h, _ in answers] == ["keep-alive", "close"]
    assert b"bad-target" in refused(b"GET * HTTP/1.1\r\nhost: a\r\n\r\n")


def test_authority_form_is_refused():
    refused(b"CONNECT example.org:443 HTTP/1.1\r\nhost: example.org:443\r\n\r\n")
    refused(b"GET example.org:443 HTTP/1.1\r\nhost: example.org\r\n\r\n")


def test_versions_other_than_1_0_and_1_1_are_505():
    assert b"version-not-supported" in refused(b"GET / HTTP/2.0\r\nhost: a\r\n\r\n", 505)
    refused(b"GET / HTTP/1.2\r\nhost: a\r\n\r\n")  # the parser's own refusal


def test_http_0_9_request_lines_are_400():
    # No version at all, or HTTP/0.9: not HTTP/1.x syntax (RFC 9112 3), a client error rather than a 5xx.
    for line in (b"GET /healthz\r\n\r\n", b"GET / HTTP/0.9\r\nhost: a\r\n\r\n"):
        assert b"an HTTP/0.9 request line" in refused(line, 400)


# ---- Expect (RFC 9110 10.1.1) ---------------------------------------------------------------------------------

EXPECT = b"POST /%s HTTP/1.1\r\nhost: a\r\nexpect: 100-Continue\r\ncontent-length: 5\r\n\r\n"


def test_must_expect_100_continue_gets_the_final_status_at_once_when_the_head_decides_it():
    app = App()
    c = client(app)
    c.send(EXPECT % b"")  # the app answers from the head (as a 405 or 404 would) without asking for the body
    [(status, headers, body)] = parse(c.output())
    assert (status, body) == (200, b"ok") and headers["connection"] == "close"
    c.send(b"hello" + b"GET / HTTP/1.1\r\nhost: a\r\n\r\n")  # read and dropped, never a second request
    assert len(parse(c.output())) == 1 and c.transport.eof_written
    refused(EXPECT.replace(b"5", b"99999") % b"", 413)


def test_must_expect_100_continue_gets_100_before_the_body_and_the_final_status_after_it():
    app = App()
    c = client(app)
    c.send(EXPECT % b"echo")
    assert c.output() == b"HTTP/1.1 100 Continue\r\n\r\n"
    c.send(b"hel")
    c.send(b"lo")
    [(interim, _, _), (status, headers, body)] = parse(c.output(), closed=False)
    assert (interim, status, body) == (100, 200, b"echo:hello") and "connection" not in headers
    c.send(b"GET / HTTP/1.1\r\nhost: a\r\n\r\n")
    assert [s for s, _, _ in parse(c.output(), closed=False)] == [100, 200, 200]


def test_expect_100_continue_waits_its_turn_behind_a_pipelined_response():
    app = App()
    c = client(app)
    c.send(b"GET /hold HTTP/1.1\r\nhost: a\r\n\r\n" + EXPECT % b"echo")
    assert c.output() == b""
    app.release.set()
    c.settle()
    c.send(b"hello")
    assert [(s, b) for s, _, b in parse(c.output(), closed=False)] == [(200, b"ok"), (100, b""), (200, b"echo:hello")]


def test_expect_100_continue_whose_body_never_comes_is_408_and_the_app_sees_the_disconnect():
    app = App()
    c = client(app, request_timeout=3.0)
    c.send(EXPECT % b"wait-disconnect")
    c.send(b"he")
    c.advance(3.5)
    [(interim, _, _), (status, _, _)] = parse(c.output())
    assert (interim, status) == (100, 408) and c.transport.after_close == []
    assert app.received == [{"type": "http.disconnect"}, {"type": "http.disconnect"}]


def test_expect_100_continue_with_a_body_over_the_bound_is_413_and_the_app_is_let_go():
    app = App()
    c = client(app)
    c.send(b"POST /echo HTTP/1.1\r\nhost: a\r\nexpect: 100-continue\r\ntransfer-encoding: chunked\r\n\r\n")
    c.send(b"%x\r\n" % 70_000 + b"z" * 70_000 + b"\r\n0\r\n\r\n")
    assert [s for s, _, _ in parse(c.output())] == [100, 413] and app.received == [{"type": "http.disconnect"}]


def test_expect_100_continue_without_a_body_is_served_as_it_is():
    _, answers = exchange(b"GET / HTTP/1.1\r\nhost: a\r\nexpect: 100-continue\r\n\r\n")
    assert [s for s, _, _ in answers] == [200]


def test_other_expectations_are_417():
    assert b"expectation-failed" in refused(b"GET / HTTP/1.1\r\nhost: a\r\nexpect: 100-continue, x\r\n\r\n", 417)
    refused(b"GET / HTTP/1.1\r\nhost: a\r\nexpect: 200-ok\r\n\r\n", 417)


def test_must_http_1_0_expect_is_ignored_and_no_1xx_is_sent_to_it():
    c = client(App())
    c.send(b"POST /echo HTTP/1.0\r\nexpect: 100-continue\r\ncontent-length: 5\r\n\r\n")
    assert c.output() == b""  # no 100 Continue: the body is waited for as in any request
    c.send(b"hello")
    assert parse(c.output()) == [(200, parse(c.output())[0][1], b"echo:hello")]
    assert b" 100 " not in c.output()


# ---- Transfer-Encoding and Content-Length (RFC 9112 6.1, 6.3) -------------------------------------------------


@pytest.mark.parametrize(
    "framing",
    [
        b"content-length: 3\r\ntransfer-encoding: chunked",  # both
        b"transfer-encoding: chunked, gzip",  # chunked not last
        b"transfer-encoding: gzip",
        b"transfer-encoding: chunked\r\ntransfer-encoding: chunked",
        b"content-length: 3\r\ncontent-length: 4",
        b"content-length: 3, 3",
        b"content-length: +3",
        b"content-length: -1",
    ],
)
def test_must_unreliable_framing_is_400_and_closed(framing):
    assert b"malformed-request" in refused(b"POST / HTTP/1.1\r\nhost: a\r\n" + framing + b"\r\n\r\n0\r\n\r\n")


def test_must_transfer_encoding_in_http_1_0_is_faulty_framing():
    refused(b"POST / HTTP/1.0\r\ntransfer-encoding: chunked\r\n\r\n0\r\n\r\n")


@pytest.mark.parametrize(
    "head",
    [
        b"GET / HTTP/1.1\r\nhost: a\r\nx: a\r\n b\r\n\r\n",  # obs-fold (5.2)
        b"GET / HTTP/1.1\r\nhost : a\r\n\r\n",  # whitespace before the colon (5.1)
        b"GET / HTTP/1.1\r\nhost: a\rb\r\n\r\n",  # bare CR (2.2)
        b"GET / HTTP/1.1\r\n host: a\r\n\r\n",  # whitespace after the start line (2.2)
        b"GET / HTTP/1.1\r\nhost: a\x00\r\n\r\n",  # NUL in a value (RFC 9110 5.5)
    ],
)
def test_must_heads_a_parser_must_reject_are_400(head):
    refused(head)


def test_must_chunked_request_bodies_are_read():
    _, [(status, _, body)] = exchange(
        b"POST /echo HTTP/1.1\r\nhost: a\r\ntransfer-encoding: chunked\r\n\r\n"
        b"3\r\nabc\r\n2;x=y\r\nde\r\n0\r\nt: 1\r\n\r\n"
    )
    assert (status, body) == (200, b"echo:abcde")


# ---- persistence (RFC 9112 9.3, 9.6) --------------------------------------------------------------------------


def test_must_close_option_closes_after_the_response_and_no_further_request_is_processed():
    app = App()
    c = client(app)
    c.send(b"GET / HTTP/1.1\r\nhost: a\r\nconnection: close\r\n\r\nGET /echo HTTP/1.1\r\nhost: a\r\n\r\n")
    [(_, headers, _)] = parse(c.output())
    assert headers["connection"] == "close" and len(app.scopes) == 1 and c.transport.closed


def test_must_http_1_1_persists_and_http_1_0_only_when_asked():
    c, answers = exchange(b"GET / HTTP/1.1\r\nhost: a\r\n\r\n" * 2)
    assert len(answers) == 2 and not c.transport.closed
    c, answers = exchange(b"GET / HTTP/1.0\r\n\r\nGET / HTTP/1.0\r\n\r\n")
    assert len(answers) == 1 and c.transport.closed


def test_must_pipelined_responses_keep_the_order_of_the_requests():
    _, answers = exchange(b"GET /stream HTTP/1.1\r\nhost: a\r\n\r\nGET /host HTTP/1.1\r\nhost: b\r\n\r\n")
    assert [body for _, _, body in answers] == [b"onetwothree", b"b"]


# ---- responses (RFC 9110 6.6.1, 8.6, 9.3.2, 15; RFC 9112 6.1) -------------------------------------------------


def test_must_head_responses_have_no_body():
    c, [(status, headers, body)] = exchange(b"HEAD /big HTTP/1.1\r\nhost: a\r\n\r\n", ["HEAD"])
    assert (status, headers["content-length"], body) == (200, "100000", b"") and c.output().endswith(b"\r\n\r\n")


def test_must_no_length_or_body_on_204_and_no_body_on_304():
    c, [(status, headers, _)] = exchange(b"GET /nocontent HTTP/1.1\r\nhost: a\r\n\r\n")
    assert status == 204 and "content-length" not in headers and b"hello" not in c.output()
    c, [(status, _, _)] = exchange(b"GET /notmodified HTTP/1.1\r\nhost: a\r\n\r\n")
    assert status == 304 and b"0123" not in c.output()


def test_must_no_transfer_encoding_to_http_1_0():
    _c, [(_, headers, body)] = exchange(b"GET /stream HTTP/1.0\r\n\r\n")
    assert "transfer-encoding" not in headers and body == b"onetwothree"


def test_must_date_on_every_answer():
    _, answers = exchange(b"GET / HTTP/1.1\r\nhost: a\r\n\r\nGET /raise HTTP/1.1\r\nhost: a\r\n\r\n")
    assert [(s, "date" in h) for s, h, _ in answers] == [(200, True), (500, True)]
    _, [(_, headers, _)] = exchange(b"BAD\r\n\r\n")
    assert "date" in headers


def test_must_field_values_with_cr_lf_or_nul_from_the_app_are_500_never_a_split_response():
    for path in (b"/crlf-value", b"/lf-value", b"/cr-value", b"/nul-value", b"/bad-name"):
        c, [(status, _, _)] = exchange(b"GET " + path + b" HTTP/1.1\r\nhost: a\r\n\r\n")
        assert status == 500 and c.output().count(b"HTTP/1.1 ") == 1


def test_one_head_writer():
    """Every status line of the layer is made in heads.py: no other module of the service writes one."""
    service = pathlib.Path(__file__).parents[2] / "service" / "ppj_service"
    writers = sorted(p.name for p in service.glob("*.py") if b'b"HTTP/1.1 ' in p.read_bytes())
    assert writers == ["heads.py"]
