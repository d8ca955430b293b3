"""The HTTP layer's connection (protocol.py) driven in-process over a fake transport and a fake clock: heads split at
every byte, pipelining with its pause and resume, half-close, each timer, the head bound, HTTP/1.0, framing,
refusals, disconnects at each stage. No socket and no real sleep: a timeout of seconds runs in no time."""

from __future__ import annotations

import pytest

from ppj_service.fakenet import Client, FakeClockLoop, FakeTransport
from ppj_service.protocol import LINGER, MAX_QUEUED, HttpConnection, Limits, ServerState

from .httpkit import REFUSALS, App, _shut_loops, client, parse  # noqa: F401

GET = b"GET / HTTP/1.1\r\nhost: x\r\n\r\n"


def undated(data: bytes) -> list[tuple[int, dict[str, str], bytes]]:
    """The answers in `data` without their Date (which moves on with the real clock)."""
    return [(s, {k: v for k, v in h.items() if k != "date"}, b) for s, h, b in parse(data, closed=False)]


def statuses(c: Client, methods: list[str] | None = None) -> list[int]:
    return [status for status, _, _ in parse(c.output(), methods, closed=c.transport.closed)]


def test_a_request_is_answered_and_the_connection_kept():
    c = client()
    c.send(GET)
    [(status, headers, body)] = parse(c.output(), closed=False)
    assert (status, body, headers["content-length"]) == (200, b"ok", "2")
    assert "connection" not in headers and "date" in headers
    assert not c.transport.closed
    assert c.counted == []  # the app's answers are counted by the app; the layer counts its own


@pytest.mark.parametrize("request_bytes", [GET, b"GET /echo HTTP/1.1\r\nhost: x\r\ncontent-length: 5\r\n\r\nhello"])
def test_a_head_split_at_every_offset_gives_the_same_answer(request_bytes):
    whole = client()
    whole.send(request_bytes)
    expected = undated(whole.output())
    assert expected[0][0] == 200
    for cut in range(1, len(request_bytes)):
        c = client()
        c.send_pieces(request_bytes, [cut])
        assert undated(c.output()) == expected, cut
    c = client()
    c.send_pieces(request_bytes, range(1, len(request_bytes)))  # one byte a read
    assert undated(c.output()) == expected


def test_pipelined_requests_are_answered_in_order():
    c = client()
    c.send(b"GET /stream HTTP/1.1\r\nhost: x\r\n\r\n" + GET + b"GET /length HTTP/1.1\r\nhost: x\r\n\r\n")
    answers = parse(c.output(), closed=False)
    assert [body for _, _, body in answers] == [b"onetwothree", b"ok", b"abcdef"]
    assert answers[0][1]["transfer-encoding"] == "chunked"


def test_a_pipelining_client_that_reads_nothing_pauses_reading_and_is_resumed():
    app = App()
    c = client(app)
    n = 3 * MAX_QUEUED
    padded = b"GET / HTTP/1.1\r\nhost: x\r\nx-pad: " + b"p" * 1000 + b"\r\n\r\n"
    c.send(b"GET /hold HTTP/1.1\r\nhost: x\r\n\r\n" + padded * n)
    assert "pause_reading" in c.transport.calls and not c.transport.reading
    # parsing stops at the end of the piece (HEAD_PIECE bytes) in which the queue reached its bound
    assert MAX_QUEUED <= len(c.conn.queue) < 2 * MAX_QUEUED and c.conn._backlog is not None
    app.release.set()
    c.settle(400)
    assert statuses(c) == [200] * (n + 1)
    assert c.transport.reading and c.transport.calls[-1] == "resume_reading"


def test_a_backlog_that_ends_in_half_a_request_times_out_as_its_own():
    app = App()
    c = client(app, request_timeout=3.0)
    c.send(b"GET /hold HTTP/1.1\r\nhost: x\r\n\r\n" + GET * (MAX_QUEUED + 1) + b"GET / HT")
    app.release.set()
    c.settle(400)
    assert statuses(c) == [200] * (MAX_QUEUED + 2)
    c.advance(3.5)
    assert statuses(c)[-1] == 408 and c.transport.eof_written


def test_a_half_close_after_a_request_still_gets_its_answer():
    app = App()
    c = client(app)
    c.send(b"GET /hold HTTP/1.1\r\nhost: x\r\n\r\n")
    c.shut()
    assert not c.transport.closed  # the answer is on its way
    app.release.set()
    c.settle()
    assert statuses(c) == [200] and c.transport.closed


def test_a_half_close_mid_request_or_idle_closes():
    for data in (b"GET / HTTP/1.1\r\nho", b"", GET):
        c = client()
        c.send(data)
        c.shut()
        assert c.transport.closed, data
    assert statuses(c) == [200]


def test_the_idle_timer_closes_a_kept_connection_after_keep_alive_timeout():
    c = client(keep_alive_timeout=5.0)
    c.send(GET)
    c.advance(4.5)
    assert not c.transport.closed
    c.send(GET)  # a new request restarts the period
    c.advance(4.5)
    assert not c.transport.closed
    c.advance(1.0)
    assert c.transport.closed and statuses(c) == [200, 200]


def test_a_request_begun_but_not_finished_is_answered_408_then_closed_after_the_linger():
    c = client(request_timeout=15.0)
    c.send(b"GET / HTTP/1.1\r\nhost: x\r\n")
    c.advance(14.5)
    assert c.output() == b""
    c.advance(1.0)
    [(status, headers, body)] = parse(c.output())
    assert status == 408 and headers["connection"] == "close" and b"request-timeout" in body
    assert c.transport.eof_written and not c.transport.closed
    c.send(b"more bytes are read and dropped")
    c.advance(LINGER + 0.5)
    assert c.transport.aborted and c.transport.after_close == []


def test_a_connection_that_never_sends_a_byte_or_only_line_ends_is_closed_at_the_request_timeout():
    for data in (b"", b"\r\n\r\n"):
        c = client(request_timeout=2.0)
        c.send(data)
        c.advance(1.5)
        assert not c.transport.closed
        c.advance(1.0)
        assert c.transport.closed and c.output() == b""


def test_a_body_that_stops_arriving_closes_without_an_answer():
    c = client(request_timeout=2.0)
    c.send(b"POST /echo HTTP/1.1\r\nhost: x\r\ncontent-length: 10\r\n\r\nabc")
    c.advance(2.5)
    assert c.transport.closed and c.output() == b""


def test_the_request_timer_waits_while_a_response_is_under_way():
    app = App()
    c = client(app, request_timeout=2.0)
    c.send(b"GET /hold HTTP/1.1\r\nhost: x\r\n\r\nGET / HTTP/1.1\r\n")
    c.advance(5.0)  # the held response is not cut, and the pipelined request is not timed while it waits
    assert c.output() == b"" and not c.transport.closed
    app.release.set()
    c.settle()
    assert statuses(c) == [200]
    c.advance(2.5)  # its own period starts once the connection is its own
    assert statuses(c) == [200, 408]


def test_a_head_over_the_bound_is_431_as_it_arrives():
    c = client(max_head_bytes=200)
    c.send(b"GET / HTTP/1.1\r\nhost: x\r\n")
    for _ in range(10):
        c.send(b"x-filler: " + b"y" * 40 + b"\r\n")
    [(status, _headers, body)] = parse(c.output())
    assert status == 431 and b"head-too-large" in body
    assert c.conn.head_bytes <= 200 + 52


def test_a_head_over_the_bound_in_one_read_is_431():
    c = client(max_head_bytes=100)
    c.send(b"GET / HTTP/1.1\r\nhost: x\r\nx-a: " + b"y" * 20_000 + b"\r\n\r\n")
    assert statuses(c) == [431]


def test_a_head_at_the_bound_is_served():
    head = b"GET / HTTP/1.1\r\nhost: x\r\nx-a: "
    c = client(max_head_bytes=len(head) + 50)
    c.send(head + b"y" * 40)
    c.send(b"\r\n\r\n")
    assert statuses(c) == [200]


def test_http_1_0_is_closed_after_each_answer_unless_it_asks_for_keep_alive():
    c = client()
    c.send(b"GET / HTTP/1.0\r\n\r\n")
    [(status, headers, _)] = parse(c.output())
    assert status == 200 and headers["connection"] == "close" and c.transport.closed
    c = client()
    c.send(b"GET / HTTP/1.0\r\nconnection: keep-alive\r\n\r\nGET / HTTP/1.0\r\nconnection: keep-alive\r\n\r\n")
    answers = parse(c.output(), closed=False)
    assert [h["connection"] for _, h, _ in answers] == ["keep-alive", "keep-alive"] and not c.transport.closed


def test_http_1_0_streams_are_close_delimited_never_chunked():
    c = client()
    c.send(b"GET /stream HTTP/1.0\r\nconnection: keep-alive\r\n\r\n")
    data = c.output()
    assert b"transfer-encoding" not in data and b"content-length" not in data
    assert data.endswith(b"\r\n\r\nonetwothree") and c.transport.closed
    [(status, headers, body)] = parse(data)
    assert (status, headers["connection"], body) == (200, "close", b"onetwothree")


def test_a_request_with_connection_close_is_the_last_one_read():
    c = client()
    c.send(b"GET / HTTP/1.1\r\nhost: x\r\nconnection: close\r\n\r\n" + GET)
    [(_status, headers, _)] = parse(c.output())
    assert headers["connection"] == "close" and c.transport.closed


def test_malformed_bytes_are_refused_400_once_and_nothing_after():
    c = client()
    c.send(b"GET / HTTP/1.1\r\nhost: x\r\n\r\nBLAH\x00\r\n\r\n" + GET)
    assert statuses(c) == [200, 400]
    assert c.transport.after_close == [] and c.counted == [400]


def test_a_refusal_waits_for_the_responses_before_it():
    app = App()
    c = client(app)
    c.send(b"GET /hold HTTP/1.1\r\nhost: x\r\n\r\n" + GET + b"GET / HTTP/1.1\r\nhost x\r\n\r\n")
    assert c.output() == b""
    app.release.set()
    c.settle()
    assert statuses(c) == [200, 200, 400]


def test_a_head_refusal_has_no_body():
    c = client(max_head_bytes=60)
    c.send(b"HEAD / HTTP/1.1\r\nhost: x\r\n\r\n")
    c.send(b"HEAD / HTTP/1.1\r\nhost: x\r\ntransfer-encoding: chunked\r\n\r\nzz\r\n")
    [(a, _, _), (b, headers, body)] = parse(c.output(), ["HEAD", "HEAD"])
    assert (a, b, body) == (200, 400, b"") and int(headers["content-length"]) > 0


def test_a_websocket_handshake_is_refused_and_other_upgrades_ignored_then_closed():
    c = client()
    c.send(b"GET / HTTP/1.1\r\nhost: x\r\nconnection: upgrade\r\nupgrade: websocket\r\n\r\n")
    assert statuses(c) == [400] and b"websocket-refused" in c.output()
    c = client()
    c.send(b"GET / HTTP/1.1\r\nhost: x\r\nconnection: upgrade\r\nupgrade: h2c\r\n\r\n" + GET)
    [(status, headers, _)] = parse(c.output())
    assert status == 200 and headers["connection"] == "close"


def test_a_body_over_the_bound_is_413():
    c = client()
    c.send(b"POST /echo HTTP/1.1\r\nhost: x\r\ncontent-length: 70000\r\n\r\n")  # refused from its head
    assert statuses(c) == [413]
    c = client()
    chunk = b"%x\r\n" % 40_000 + b"z" * 40_000 + b"\r\n"
    c.send(b"POST /echo HTTP/1.1\r\nhost: x\r\ntransfer-encoding: chunked\r\n\r\n" + chunk * 2 + b"0\r\n\r\n")
    assert statuses(c) == [413]


def test_connections_beyond_the_bound_are_answered_503():
    loop = FakeClockLoop()
    state = ServerState(App(), Limits(max_connections=1), REFUSALS)
    first = Client(loop, None, REFUSALS, state=state)
    second = Client(loop, None, REFUSALS, state=state)
    second.send(b"OPTIONS * HTTP/1.1\r\nhost: x\r\n\r\n")
    first.send(GET)
    [(status, headers, _)] = parse(second.output())
    assert status == 503 and headers["retry-after"] == "1"
    assert statuses(first) == [200]
    first.reset()
    assert state.connections == {second.conn}


def test_a_client_that_reads_nothing_is_cut_off_after_send_timeout():
    app = App()
    c = client(app, send_timeout=3.0)
    c.send(b"GET /slow-stream HTTP/1.1\r\nhost: x\r\n\r\n")
    c.conn.pause_writing()
    app.release.set()
    c.advance(2.5)
    assert not c.transport.aborted
    c.advance(1.0)
    assert c.transport.aborted and isinstance(app.raised[-1], OSError)


def test_a_client_that_reads_again_gets_the_rest():
    app = App()
    c = client(app, send_timeout=3.0)
    c.send(b"GET /slow-stream HTTP/1.1\r\nhost: x\r\n\r\n")
    c.conn.pause_writing()
    app.release.set()
    c.advance(2.0)
    c.conn.resume_writing()
    c.settle()
    assert [body for _, _, body in parse(c.output(), closed=False)] == [b"x" * 40]


def test_a_reset_during_a_response_stops_the_app_and_its_queue():
    app = App()
    c = client(app)
    c.send(b"GET /slow-stream HTTP/1.1\r\nhost: x\r\n\r\n" + GET)
    c.conn.pause_writing()
    app.release.set()
    c.reset()
    assert isinstance(app.raised[-1], OSError) and len(app.scopes) == 1
    assert c.conn.gone and c.conn.queue == type(c.conn.queue)()


def test_a_reset_wakes_an_app_waiting_for_the_disconnect():
    app = App()
    c = client(app)
    c.send(b"GET /wait-disconnect HTTP/1.1\r\nhost: x\r\n\r\n")
    assert app.received == [{"type": "http.request", "body": b"", "more_body": False}]
    c.reset()
    assert app.received[-1] == {"type": "http.disconnect"}
    assert c.output() == b"" and isinstance(app.raised[-1], OSError)


def test_a_reset_at_each_stage_leaves_no_error():
    for data in (b"", b"GET / HT", GET, b"GET /hold HTTP/1.1\r\nhost: x\r\n\r\n", GET + b"GET / HTTP/1.1\r\n"):
        app = App()
        c = client(app)
        c.send(data)
        c.reset()
        app.release.set()
        c.advance(40.0)
        assert c.loop.errors == [] and c.conn.gone and c.transport.after_close == [], data


def test_shutdown_closes_an_idle_connection_and_a_busy_one_after_its_answer():
    c = client()
    c.send(GET)
    c.conn.shutdown()
    c.settle()
    assert c.transport.closed
    app = App()
    c = client(app)
    c.send(b"GET /hold HTTP/1.1\r\nhost: x\r\n\r\n" + GET)
    c.state.stopping = True
    c.conn.shutdown()
    c.send(GET)  # not read any more
    app.release.set()
    c.settle()
    [(status, headers, _)] = parse(c.output())
    assert status == 200 and headers["connection"] == "close" and c.transport.closed


def test_a_close_the_client_never_reads_is_aborted_after_send_timeout():
    c = client(send_timeout=4.0)
    c.transport.stuck = True
    c.send(b"GET /close HTTP/1.1\r\nhost: x\r\n\r\n")
    assert c.transport.closed and not c.conn.gone
    c.advance(3.5)
    assert not c.transport.aborted
    c.advance(1.0)
    assert c.transport.aborted and c.conn.gone


def test_a_transport_without_write_eof_closes_after_a_refusal():
    c = Client(FakeClockLoop(), App(), REFUSALS, can_eof=False)
    c.send(b"GARBAGE\r\n\r\n")
    assert statuses(c) == [400] and c.transport.closed and not c.transport.eof_written


def test_the_access_log_names_the_request(caplog):
    loop = FakeClockLoop()
    state = ServerState(App(), Limits(), REFUSALS, access_log=True, server=("127.0.0.1", 9))
    c = Client(loop, None, REFUSALS, state=state)
    with caplog.at_level("INFO", logger="ppj.access"):
        c.send(b"GET /?a=1 HTTP/1.1\r\nhost: x\r\n\r\nGET /%41 HTTP/1.1\r\nhost: x\r\n\r\n")
    assert '127.0.0.2:50000 - "GET /?a=1 HTTP/1.1" 200' in caplog.text
    assert '"GET /A HTTP/1.1" 200' in caplog.text
    assert c.conn.server == ("127.0.0.1", 9)


def test_a_transport_without_addresses_gives_none():
    class Anonymous(FakeTransport):
        def get_extra_info(self, name: str, default: object = None) -> object:
            return default

    loop = FakeClockLoop()
    state = ServerState(App(), Limits(), REFUSALS, access_log=True)
    c = Client(loop, None, REFUSALS, state=state)
    conn = HttpConnection.__new__(HttpConnection)

    async def make() -> None:
        conn.__init__(state)  # type: ignore[misc]

    loop.run_until_complete(make())
    transport = Anonymous(loop)
    transport.protocol = conn
    conn.connection_made(transport)
    assert conn.client is None and conn.server is None
    conn.data_received(GET)
    c.settle()
    assert b"200 OK" in b"".join(transport.chunks)


def test_a_reset_while_the_app_waits_to_write_wakes_it():
    app = App()
    c = client(app)
    c.send(b"GET /slow-stream HTTP/1.1\r\nhost: x\r\n\r\n")
    c.conn.pause_writing()
    app.release.set()
    c.settle()
    assert c.conn.drained is not None and not c.conn.drained.done()
    c.reset()
    assert isinstance(app.raised[-1], OSError) and c.loop.errors == []


def test_resume_writing_without_a_waiter_and_a_second_close_are_harmless():
    c = client()
    c.conn.resume_writing()
    c.transport.stuck = True
    c.conn.close()
    c.conn.close()
    assert c.transport.calls.count("close") == 1 and not c.conn.gone
    c.advance(31.0)
    assert c.transport.aborted and c.conn.gone


def test_a_target_the_url_parser_refuses_is_malformed():
    c = client()
    c.send(b"GET http://a:99999999/ HTTP/1.1\r\nhost: a\r\n\r\n")
    assert statuses(c) == [400] and b"malformed-request" in c.output()


def test_nothing_after_a_refusal_in_the_same_read_is_parsed():
    app = App()
    c = client(app)
    c.send(b"POST / HTTP/1.1\r\ncontent-length: 5\r\n\r\nhello" + GET)  # no Host: refused from its head
    assert statuses(c) == [400] and app.scopes == []
    c = client(app)
    c.send(b"GET / HTTP/1.1\r\nhost: x\r\nupgrade: websocket\r\nconnection: upgrade\r\n\r\n" + GET)
    assert statuses(c) == [400] and app.scopes == []


def test_the_body_of_a_request_answered_by_the_layer_is_not_kept():
    c = client()
    c.send(b"OPTIONS * HTTP/1.1\r\nhost: x\r\ncontent-length: 4\r\n\r\nbody" + GET)
    assert statuses(c) == [200, 200] and c.conn.queue == type(c.conn.queue)()


def test_a_short_backlog_is_read_and_reading_resumed_once_the_queue_is_free():
    app = App()
    c = client(app)
    padded = b"GET / HTTP/1.1\r\nhost: x\r\nx-pad: " + b"p" * 1000 + b"\r\n\r\n"
    c.send(b"GET /hold HTTP/1.1\r\nhost: x\r\n\r\n" + padded * (MAX_QUEUED + 1))
    assert not c.transport.reading
    app.release.set()
    c.settle(400)
    assert statuses(c) == [200] * (MAX_QUEUED + 2) and c.transport.reading


def test_a_refusal_while_reading_is_paused_leaves_it_to_the_linger():
    app = App()
    c = client(app, max_head_bytes=9000)
    padded = b"GET / HTTP/1.1\r\nhost: x\r\nx-pad: " + b"p" * 1000 + b"\r\n\r\n"
    tail = b"GET / HTTP/1.1\r\nx: " + b"y" * 9000
    c.send(b"GET /hold HTTP/1.1\r\nhost: x\r\n\r\n" + padded * (MAX_QUEUED + 1) + tail)
    app.release.set()
    c.settle(400)
    assert statuses(c) == [200] * (MAX_QUEUED + 2) + [431] and c.transport.reading and c.transport.eof_written


def test_timers_of_a_closing_connection_do_nothing():
    c = client(request_timeout=2.0)
    c.transport.stuck = True
    c.send(b"GET / HT")
    c.conn.shutdown()
    c.advance(3.0)
    assert c.output() == b"" and not c.transport.aborted


def test_an_early_request_behind_a_response_whose_body_is_too_large_is_refused_in_its_turn():
    app = App()
    c = client(app)
    c.send(b"GET /hold HTTP/1.1\r\nhost: x\r\n\r\n")
    c.send(b"POST /echo HTTP/1.1\r\nhost: x\r\nexpect: 100-continue\r\ntransfer-encoding: chunked\r\n\r\n")
    c.send(b"%x\r\n" % 70_000 + b"z" * 70_000 + b"\r\n")
    app.release.set()
    c.settle()
    assert statuses(c) == [200, 413]


def test_an_early_request_answered_before_its_body_closes_when_the_body_is_too_large():
    app = App()
    c = client(app)
    c.send(b"POST /slow-stream HTTP/1.1\r\nhost: x\r\nexpect: 100-continue\r\ntransfer-encoding: chunked\r\n\r\n")
    c.send(b"%x\r\n" % 70_000 + b"z" * 70_000 + b"\r\n")
    app.release.set()
    c.settle()
    [(status, headers, body)] = parse(c.output())
    assert (status, headers["connection"], body) == (200, "close", b"x" * 40) and c.transport.eof_written


def test_a_half_close_with_a_request_incomplete_behind_a_response_under_way_gets_that_response():
    """Found by the fuzzer: the half-close closed the connection at once, cutting the response under way."""
    app = App()
    c = client(app)
    c.send(b"GET /hold HTTP/1.1\r\nhost: x\r\n\r\nGET /never HTTP/1.1\r\nho")
    c.shut()
    assert not c.transport.closed
    app.release.set()
    c.settle()
    assert statuses(c) == [200] and c.transport.closed and len(app.scopes) == 1


def test_a_refusal_owed_after_an_answer_that_closes_is_not_written():
    """Found by the fuzzer: a 500 (which closes) was followed by the 400 of a malformed request behind it."""
    for first in (b"GET /raise HTTP/1.1\r\nhost: x\r\n\r\n", b"GET /close HTTP/1.1\r\nhost: x\r\n\r\n"):
        c = client()
        c.send(first + b"GET /bad HTTP/1.1\r\r\n\r\n")
        [(status, headers, _)] = parse(c.output())
        assert headers["connection"] == "close" and status in (200, 500)
        assert c.transport.eof_written and c.transport.after_close == []


def test_a_head_refused_by_the_checks_and_then_by_the_parser_is_refused_once():
    """Found by the fuzzer: two Host lines (refused at the head's end) and a Transfer-Encoding the parser refuses
    right after it gave two 400s, the second after the close."""
    c = client()
    c.send(b"POST / HTTP/1.1\r\nhost: a\r\ntransfer-encoding: chu1.1\r\nhost: a\r\n\r\n" + GET)
    assert statuses(c) == [400] and c.transport.after_close == []


def test_a_half_close_before_the_body_the_app_waits_for_closes_at_once():
    app = App()
    c = client(app)
    c.send(b"POST /wait-disconnect HTTP/1.1\r\nhost: x\r\nexpect: 100-continue\r\ncontent-length: 9\r\n\r\nabc")
    c.shut()
    assert c.transport.closed and app.received == [{"type": "http.disconnect"}] * 2
    assert c.output() == b"HTTP/1.1 100 Continue\r\n\r\n" and c.transport.after_close == []
