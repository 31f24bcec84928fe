"""Errors of the trace library; every message names the bag path (and topic) concerned."""

from __future__ import annotations

from pathlib import Path
from typing import Iterable

__all__ = ['BagError', 'BagExistsError', 'BagNotFoundError', 'BagCorruptError',
           'BagMissingTopicsError']


class BagError(Exception):
    """Base of the trace errors: a bag cannot be written, opened or analysed."""

    def __init__(self, path, message: str):
        self.path = Path(path)
        self.message = message
        super().__init__(f'{self.path}: {message}')


class BagExistsError(BagError, FileExistsError):
    """The output path exists already; nothing is ever overwritten."""

    def __init__(self, path, what: str = 'bag'):
        super().__init__(path, f'{what} path exists already, refusing to overwrite it')


class BagNotFoundError(BagError, FileNotFoundError):
    """The bag path does not exist."""

    def __init__(self, path):
        super().__init__(path, 'no such bag (path does not exist)')


class BagCorruptError(BagError):
    """Not a rosbag2 bag, unreadable metadata, truncated or corrupt storage file."""


class BagMissingTopicsError(BagError):
    """The bag lacks topics (or messages on them) that an analysis needs."""

    def __init__(self, path, topics: Iterable[str], detail: str = ''):
        self.topics = tuple(topics)
        text = f'bag lacks needed topic(s) {", ".join(self.topics)}'
        super().__init__(path, text + (f' ({detail})' if detail else ''))
