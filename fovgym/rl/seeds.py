"""Episode seeds as text: ``0-9``, ``0,3,5`` or ``10000-10099`` (command lines and study
configs). Imports nothing heavy, so reading a study's config loads neither PyBullet nor torch."""

from __future__ import annotations


def parse_seeds(text: str) -> list[int]:
    """The seeds of ``text``: comma-separated integers and inclusive ranges ``lo-hi``.

    Raises:
        ValueError: a part that is not an integer or a range of two.
    """
    out: list[int] = []
    for part in text.split(","):
        lo, sep, hi = part.partition("-")
        out.extend(range(int(lo), int(hi) + 1) if sep else [int(lo)])
    return out
