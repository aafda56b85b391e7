"""Episode seeds as text: ``0-9``, ``0,3,5`` or ``10000-10099`` (command lines and study
configs). Imports nothing heavy, so reading a study's config loads neither PyBullet nor torch."""

from __future__ import annotations

from fovgym.core.errors import ConfigError


def parse_seeds(text: str) -> list[int]:
    """The seeds of ``text``: comma-separated integers and inclusive ranges ``lo-hi``.

    Raises:
        ConfigError: naming ``--seeds`` and the forms allowed (a ValueError).
    """
    out: list[int] = []
    for part in str(text).split(","):
        lo, sep, hi = part.strip().partition("-")
        try:
            out.extend(range(int(lo), int(hi) + 1) if sep else [int(lo)])
        except ValueError:
            raise ConfigError("--seeds", str(text), "expected seeds as FIRST-LAST, a comma-separated list or both "
                              "(e.g. 0-9, 1,2,3 or 10000-10099)") from None
    if not out:
        raise ConfigError("--seeds", str(text), "no seeds in it (FIRST-LAST needs FIRST <= LAST)")
    return out
