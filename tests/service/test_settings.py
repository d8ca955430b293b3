"""Settings: flags over environment over defaults, every value checked, one-line messages."""

from __future__ import annotations

import dataclasses

import pytest

from ppj_service import Settings, SettingsError, load_settings
from ppj_service.settings import check_backend


def test_defaults():
    s = load_settings([], {})
    assert s == Settings()
    assert (s.host, s.port, s.backend, s.cache_bytes, s.max_count) == ("127.0.0.1", 8000, "auto", 512 << 20, 1 << 24)


def test_environment_and_flags():
    env = {
        "PPJ_HOST": "0.0.0.0",
        "PPJ_PORT": "9000",
        "PPJ_BACKEND": "cpu",
        "PPJ_CACHE_BYTES": "1GiB",
        "PPJ_MAX_COUNT": "1000",
    }
    s = load_settings([], env)
    assert (s.host, s.port, s.backend, s.cache_bytes, s.max_count) == ("0.0.0.0", 9000, "cpu", 1 << 30, 1000)
    s = load_settings(["--port", "9001", "--cache-bytes", "64M", "--max-count", "5", "--no-access-log"], env)
    assert (s.port, s.cache_bytes, s.max_count, s.access_log) == (9001, 64 << 20, 5, False)


@pytest.mark.parametrize(
    ("text", "value"),
    [("0", 0), ("1234", 1234), ("8K", 8192), ("8 KiB", 8192), ("3mib", 3 << 20), ("2G", 2 << 30), ("5B", 5)],
)
def test_byte_counts(text, value):
    assert load_settings(["--cache-bytes", text], {}).cache_bytes == value


@pytest.mark.parametrize(
    ("argv", "env", "piece"),
    [
        (["--port", "0"], {}, "--port='0': out of range; allowed: 1..65535"),
        (["--port", "80.5"], {}, "--port='80.5': not an integer"),
        ([], {"PPJ_PORT": "65536"}, "PPJ_PORT='65536'"),
        ([], {"PPJ_CACHE_BYTES": "-1"}, "PPJ_CACHE_BYTES='-1'"),
        ([], {"PPJ_CACHE_BYTES": "1TB"}, "PPJ_CACHE_BYTES='1TB'"),
        ([], {"PPJ_CACHE_BYTES": "9" * 40}, "out of range"),
        ([], {"PPJ_MAX_COUNT": "0"}, "PPJ_MAX_COUNT='0': out of range; allowed: 1..4294967296"),
        ([], {"PPJ_MAX_COUNT": "1e6"}, "not an integer"),
        # The one integer grammar (ppj.integers): decimal digits and nothing else.
        ([], {"PPJ_PORT": " 16"}, "PPJ_PORT=' 16': not an integer; allowed: 1..65535"),
        ([], {"PPJ_MAX_STREAMS": "+16"}, "PPJ_MAX_STREAMS='+16': not an integer; allowed: 1..4096"),
        (["--rate-limit", "1_000"], {}, "--rate-limit='1_000': not an integer; allowed: 0..1000000"),
        (["--send-timeout", "0x10"], {}, "--send-timeout='0x10': not an integer"),
        ([], {"PPJ_LOG_LEVEL": "loud"}, "PPJ_LOG_LEVEL"),
        ([], {"PPJ_ACCESS_LOG": "maybe"}, "PPJ_ACCESS_LOG"),
        (["--host", ""], {}, "--host"),
    ],
)
def test_bad_values_name_the_setting_and_range(argv, env, piece):
    with pytest.raises(SettingsError) as info:
        load_settings(argv, env)
    message = str(info.value)
    assert piece in message
    assert "\n" not in message


def test_the_object_checks_itself():
    with pytest.raises(SettingsError, match="port"):
        Settings(port=70000)
    with pytest.raises(SettingsError, match="max_count"):
        Settings(max_count=2**32 + 1)
    with pytest.raises(SettingsError, match="max_count"):
        Settings(max_count=True)


def test_backend_must_exist_and_be_available(monkeypatch):
    import ppj

    check_backend(Settings(backend="auto"))
    check_backend(Settings(backend="cpu"))
    with pytest.raises(SettingsError, match="unknown; allowed: auto"):
        check_backend(Settings(backend="quantum"))
    real = ppj.backends()
    no_vulkan = [dict(b, available=False, reason="no Vulkan driver") if b["name"] == "vulkan" else b for b in real]
    monkeypatch.setattr(ppj, "backends", lambda: no_vulkan)
    with pytest.raises(SettingsError, match="'vulkan': no Vulkan driver; available: auto"):
        check_backend(Settings(backend="vulkan"))
    monkeypatch.setattr(ppj, "backends", lambda: [dict(b, available=False) for b in real])
    with pytest.raises(SettingsError, match="no backend is available"):
        check_backend(Settings(backend="auto"))


def test_leading_zeros_are_decimal_digits_too():
    assert load_settings(["--port", "08000"], {}).port == 8000


def test_every_option_has_its_flag_variable_and_row_in_the_docs():
    from pathlib import Path

    from ppj_service.settings import OPTIONS

    table = (Path(__file__).resolve().parents[2] / "docs" / "HTTP.md").read_text()
    fields = {f.name for f in dataclasses.fields(Settings)}
    assert {o.field for o in OPTIONS} == fields
    for option in OPTIONS:
        assert f"`{option.variable}`" in table, option.variable
        flag = "--[no-]" + option.flag[2:] if option.kind == "switch" else option.flag
        assert f"`{flag}" in table, flag
