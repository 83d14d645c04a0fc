"""The one error type of the scene format."""

from __future__ import annotations

import difflib
from collections.abc import Iterable


class SceneError(Exception):
    """A scene that cannot be built: names the file, the key and what was expected."""

    def __init__(self, file: str, key: str, message: str) -> None:
        self.file = file
        self.key = key
        self.message = message
        location = f"{file}: {key}" if key else file
        super().__init__(f"{location}: {message}")


def closest(word: str, candidates: Iterable[str]) -> str | None:
    """The candidate closest to word (difflib), or None when none is close."""
    matches = difflib.get_close_matches(word, list(candidates), n=1, cutoff=0.5)
    return matches[0] if matches else None


def did_you_mean(word: str, candidates: Iterable[str]) -> str:
    """' (did you mean 'x'?)' when a candidate is close to word, else ''."""
    match = closest(word, candidates)
    return f" (did you mean '{match}'?)" if match else ""
