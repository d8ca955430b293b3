"""The one grammar of integers given as text (command-line arguments, HTTP query parameters).

An integer is one or more ASCII decimal digits, and nothing else: no sign, no ``0x``/``0o``/``0b`` prefix, no
underscores, no exponent, no spaces (leading zeros are fine). ``parse_decimal("16", "seed", 2**64 - 1) == 16``;
``"0x10"``, ``"+16"``, ``"1_6"``, ``" 16"``, ``"1e3"``, ``"-1"`` and ``"١٦"`` are refused. docs/HTTP.md documents it.
"""

from __future__ import annotations

__all__ = ["IntegerError", "parse_decimal"]


class IntegerError(ValueError):
    """Text that is not an integer of the grammar, or one out of range; ``str()`` is the one-line message.

    ``name`` is the parameter, ``text`` what was given, ``allowed`` the allowed values in words (as in the message);
    ``out_of_range`` tells an integer outside ``low..high`` from text that is not one.
    """

    def __init__(self, message: str, name: str, text: str, allowed: str, out_of_range: bool = False) -> None:
        super().__init__(message)
        self.name = name
        self.text = text
        self.allowed = allowed
        self.out_of_range = out_of_range


def parse_decimal(text: str, name: str, high: int, low: int = 0, allowed: str | None = None) -> int:
    """The integer ``text`` spells in decimal digits, checked to be in ``low..high``.

    Raises IntegerError naming ``name`` and the allowed range (``allowed``, default ``"an integer in low..high"``):
    ``"seed must be an integer in 0..18446744073709551615 (decimal digits only), got '0x10'"``.
    """
    allowed = allowed or f"an integer in {low}..{high}"
    if not (text.isascii() and text.isdigit()):
        raise IntegerError(f"{name} must be {allowed} (decimal digits only), got {_shown(text)!r}", name, text, allowed)
    digits = text.lstrip("0") or "0"
    # More digits than `high` has is out of range, without converting a huge string.
    value = int(digits) if len(digits) <= len(str(high)) else high + 1
    if not low <= value <= high:
        raise IntegerError(f"{name} must be {allowed}, got {_shown(text)}", name, text, allowed, out_of_range=True)
    return value


def _shown(text: str, limit: int = 64) -> str:
    """The text for a message: a long one cut, with its length."""
    return text if len(text) <= limit else f"{text[:limit]}... ({len(text)} characters)"
