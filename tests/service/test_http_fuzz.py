"""The short fuzz run of the HTTP layer (the long one: `ppj bench --fuzz-http`, bench/http/fuzz.py): the seeded
mutator of ppj_service.fuzzing over its corpus, a few seconds, every promise checked on every input. Each finding of
the fuzzer so far is a regression test in test_http_unit.py (marked "Found by the fuzzer")."""

from __future__ import annotations

import pytest

from ppj_service import fuzzing
from ppj_service.fakenet import FakeClockLoop


def test_the_corpus_and_a_seeded_mutation_run_break_no_promise():
    inputs, answered = fuzzing.random_run(600, seed=23)
    assert inputs == 600 and answered > 200  # many inputs are still requests a server answers


@pytest.mark.parametrize(
    "data",
    [
        fuzzing.encode(b"GET / HTTP/1.1\r\n\r\n"),
        fuzzing.encode(b"GET /raise HTTP/1.1\r\nhost: a\r\n\r\nGET /bad HTTP/1.1\r\r\n\r\n", 2),
        fuzzing.encode(b"POST / HTTP/1.1\r\nhost: a\r\ntransfer-encoding: chu1.1\r\nhost: a\r\n\r\n"),
        fuzzing.encode(b"\r\n\r\nGET /slow HTTP/1.1\r\nhost: a\r\n\r\nGET / HTTP/1.1\r\nx: y", 2),
        b"",
        b"\x1f",
    ],
)
def test_the_findings_so_far_and_the_degenerate_inputs(data):
    loop = FakeClockLoop()
    try:
        fuzzing.check(loop, data)
    finally:
        loop.shut()


def test_the_checks_can_fail():
    """The harness itself: a layer that writes after its close, or a response h11 refuses, is a finding."""
    with pytest.raises(fuzzing.Finding, match="h11 refuses"):
        fuzzing._parse(b"HTTP/1.1 200 OK\r\ncontent-length: 2\r\ncontent-length: 3\r\n\r\nok", ["GET"])
    with pytest.raises(fuzzing.Finding, match="after a response that closes"):
        fuzzing._parse(b"HTTP/1.1 200 OK\r\nconnection: close\r\ncontent-length: 2\r\n\r\nokHTTP/1.1 200 OK\r\n", [])
    with pytest.raises(fuzzing.Finding, match="expected 5"):
        fuzzing._parse(b"HTTP/1.1 200 OK\r\ncontent-length: 5\r\n\r\nok", [])
    assert fuzzing._parse(b"HTTP/1.1 100 Continue\r\n\r\nHTTP/1.1 204 No Content\r\n\r\n", ["POST"]) == 1
    assert fuzzing.decode(fuzzing.encode(b"abc", 5, (1, 2))) == (5, [1, 2], b"abc")
