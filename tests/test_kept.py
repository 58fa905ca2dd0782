"""tvo_core.kept: a few values by key, the least recently used forgotten first, from any thread."""

from __future__ import annotations

import threading

from tvo_core.kept import Kept


def test_the_least_recently_used_goes_first_and_a_lookup_counts_as_a_use():
    kept: Kept[str, int] = Kept(2)
    assert kept.get("a", lambda: 1) == 1 and kept.get("b", lambda: 2) == 2
    assert kept.find("a") == 1  # "a" used again: "b" is now the oldest
    assert kept.get("c", lambda: 3) == 3
    assert kept.find("b") is None and list(kept.values()) == [1, 3] and len(kept) == 2
    assert kept.get("a", lambda: 99) == 1, "kept, not made again"
    assert kept.find("x") is None


def test_threads_asking_at_once_for_a_new_key_are_all_given_the_one_kept():
    kept: Kept[str, object] = Kept(4)
    ready = threading.Barrier(8)
    given: list[object] = []

    def ask() -> None:
        ready.wait()
        given.append(kept.get("k", object))

    threads = [threading.Thread(target=ask) for _ in range(8)]
    for thread in threads:
        thread.start()
    for thread in threads:
        thread.join()
    assert len(given) == 8 and all(value is given[0] for value in given) and len(kept) == 1
