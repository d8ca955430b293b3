"""ppj.integers: the one grammar of integers as text (the command line's, the HTTP service's)."""

from __future__ import annotations

import pytest

from ppj.integers import IntegerError, parse_decimal

MAX_SEED = (1 << 64) - 1
REFUSED = ["", "0x10", "0X10", "0b10000", "0o20", "1_6", "+16", "-16", "-0", " 16", "16 ", "\t16", "1e3", "16.0"]
REFUSED += ["١٦", "\uff11\uff16", "²", "16\n", "sixteen", "0x", "--1"]


@pytest.mark.parametrize(("text", "value"), [("0", 0), ("16", 16), ("007", 7), ("0" * 100 + "5", 5)])
def test_accepted(text, value) -> None:
    assert parse_decimal(text, "seed", MAX_SEED) == value


def test_limits() -> None:
    assert parse_decimal(str(MAX_SEED), "seed", MAX_SEED) == MAX_SEED
    assert parse_decimal("1", "count", 8, low=1) == 1
    with pytest.raises(IntegerError, match=r"^seed must be an integer in 0\.\.18446744073709551615, got 18446744073"):
        parse_decimal(str(MAX_SEED + 1), "seed", MAX_SEED)
    with pytest.raises(IntegerError, match=r"^count must be an integer in 1\.\.8, got 0$"):
        parse_decimal("0", "count", 8, low=1)


@pytest.mark.parametrize("text", REFUSED)
def test_refused(text) -> None:
    with pytest.raises(IntegerError) as info:
        parse_decimal(text, "seed", MAX_SEED)
    error = info.value
    assert str(error) == f"seed must be an integer in 0..{MAX_SEED} (decimal digits only), got {text!r}"
    assert (error.name, error.text, error.allowed) == ("seed", text, f"an integer in 0..{MAX_SEED}")
    assert isinstance(error, ValueError)


def test_huge_texts_are_out_of_range_and_cut_in_the_message() -> None:
    text = "9" * 100_000  # more digits than int() converts by default: never converted
    with pytest.raises(IntegerError) as info:
        parse_decimal(text, "count", 16)
    assert str(info.value) == f"count must be an integer in 0..16, got {'9' * 64}... (100000 characters)"


def test_allowed_in_words() -> None:
    with pytest.raises(IntegerError, match=r"^port must be a TCP port, 1\.\.65535 \(decimal digits only\), got 'x'$"):
        parse_decimal("x", "port", 65535, low=1, allowed="a TCP port, 1..65535")


def test_the_http_service_reads_integers_the_same_way() -> None:
    # Until the service imports ppj.integers itself, its answers must agree with it, message for message.
    pytest.importorskip("starlette")
    from urllib.parse import quote

    from starlette.testclient import TestClient

    from ppj_service import Settings, create_app

    with TestClient(create_app(Settings(cache_bytes=0)), base_url="http://127.0.0.1") as client:
        for text in [*REFUSED, "16", "007", str(MAX_SEED), str(MAX_SEED + 1)]:
            response = client.get(f"/v1/samples?count=4&dtype=uint32&seed={quote(text)}")
            try:
                expected: int | tuple[str, str] = parse_decimal(text, "seed", MAX_SEED)
            except IntegerError as error:
                expected = (str(error), error.allowed)
            if isinstance(expected, int):
                assert response.status_code == 200, text
                assert response.json()["seed"] == expected
            else:
                assert response.status_code == 400, text
                assert (response.json()["detail"], response.json()["allowed"]) == expected, text
