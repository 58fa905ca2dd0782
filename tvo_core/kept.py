"""A few values kept by key, the least recently used forgotten first: the process's memos of work
that its inputs alone decide (a map's walking site, a robot's body on a map, a day's forecaster,
a calendar's weeks), asked from any thread."""

from __future__ import annotations

import threading
from collections import OrderedDict
from collections.abc import Callable, Hashable, Iterator
from typing import Generic, TypeVar

Key = TypeVar("Key", bound=Hashable)
Value = TypeVar("Value")


class Kept(Generic[Key, Value]):
    """Up to ``size`` values by key; safe to use from several threads at once."""

    def __init__(self, size: int) -> None:
        self.size = size
        self._values: OrderedDict[Key, Value] = OrderedDict()
        self._lock = threading.Lock()

    def find(self, key: Key) -> Value | None:
        """The value kept for ``key`` (now the most recently used), or None."""
        with self._lock:
            value = self._values.get(key)
            if value is not None:
                self._values.move_to_end(key)
            return value

    def put(self, key: Key, value: Value) -> Value:
        """Keep ``value`` for ``key`` unless another thread kept one first; the one kept."""
        with self._lock:
            value = self._values.setdefault(key, value)
            self._values.move_to_end(key)
            while len(self._values) > self.size:
                self._values.popitem(last=False)
            return value

    def get(self, key: Key, make: Callable[[], Value]) -> Value:
        """The value kept for ``key``, else ``make()``'s, kept. ``make`` runs outside the lock (it
        may take seconds, and other keys are asked meanwhile); two threads asking at once for a
        new key may both make it, and both are given the one kept."""
        found = self.find(key)
        return found if found is not None else self.put(key, make())

    def values(self) -> Iterator[Value]:
        """What is kept, least recently used first (a copy: safe while others add)."""
        with self._lock:
            return iter(list(self._values.values()))

    def __len__(self) -> int:
        return len(self._values)
