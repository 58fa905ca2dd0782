"""The cache of decoded maps: the same cells as decoding, never a damaged or stale entry, never an error."""

from __future__ import annotations

import os
import subprocess
import sys

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from tvo_core import disk_cache
from tvo_core.maps import mapio
from tvo_core.maps.mapio import load_map

from .helpers import ROOT
from .test_mapio import write_map


@pytest.fixture
def cache(tmp_path, monkeypatch):
    folder = tmp_path / "cache"
    monkeypatch.setenv("TVO_CACHE_DIR", str(folder))
    return folder


def entries(folder):
    where = folder / mapio.CELLS_KIND
    return sorted(where.iterdir()) if where.is_dir() else []


def counting_decodes(monkeypatch) -> list[int]:
    calls: list[int] = []
    real = mapio._decode_bytes

    def decode(meta, data, rules):
        calls.append(1)
        return real(meta, data, rules)

    monkeypatch.setattr(mapio, "_decode_bytes", decode)
    return calls


def test_a_second_load_reads_the_cells_kept_by_the_first(cache, tmp_path, monkeypatch):
    path = write_map(tmp_path, [[254, 205, 0], [0, 254, 254]])
    decodes = counting_decodes(monkeypatch)
    first = load_map(path)
    second = load_map(path)
    assert len(decodes) == 1 and len(entries(cache)) == 1
    assert np.array_equal(first.data, second.data) and second.data.dtype == np.int8


def test_an_edited_image_or_yaml_is_another_entry_never_the_old_cells(cache, tmp_path, monkeypatch):
    path = write_map(tmp_path, [[254, 0]])
    assert load_map(path).data.tolist() == [[0, 100]]
    write_map(tmp_path, [[0, 254]])  # same size, other pixels
    assert load_map(path).data.tolist() == [[100, 0]]
    write_map(tmp_path, [[0, 254]], negate=1)  # same pixels, read otherwise
    assert load_map(path).data.tolist() == [[0, 100]]
    assert len(entries(cache)) == 3


@pytest.mark.parametrize("damage", ["flip", "truncate", "empty", "garbage"])
def test_a_damaged_entry_is_decoded_again_not_used(cache, tmp_path, monkeypatch, damage):
    path = write_map(tmp_path, [[254] * 8, [0] * 8])
    want = load_map(path).data.copy()
    (entry,) = entries(cache)
    data = bytearray(entry.read_bytes())
    if damage == "flip":
        data[-3] ^= 0x01  # one cell: free would read as something else
    elif damage == "truncate":
        data = data[:-5]
    elif damage == "empty":
        data = bytearray()
    else:
        data = bytearray(b"not an entry at all" * 4)
    entry.write_bytes(bytes(data))
    decodes = counting_decodes(monkeypatch)
    assert np.array_equal(load_map(path).data, want)
    assert len(decodes) == 1
    assert disk_cache.load(mapio.CELLS_KIND, entry.name) is not None  # and the entry is whole again


def test_a_cache_that_cannot_be_written_costs_nothing_but_time(tmp_path, monkeypatch):
    blocker = tmp_path / "a-file"
    blocker.write_text("in the way")
    monkeypatch.setenv("TVO_CACHE_DIR", str(blocker / "cache"))  # a folder under a file: unwritable
    path = write_map(tmp_path, [[254, 0]])
    assert load_map(path).data.tolist() == [[0, 100]]
    assert load_map(path).data.tolist() == [[0, 100]]


def test_the_cache_can_be_turned_off(tmp_path, monkeypatch):
    monkeypatch.setenv("TVO_CACHE_DIR", "off")
    decodes = counting_decodes(monkeypatch)
    path = write_map(tmp_path, [[254, 0]])
    load_map(path)
    load_map(path)
    assert len(decodes) == 2 and disk_cache.folder() is None


def test_the_folder_follows_xdg(monkeypatch, tmp_path):
    monkeypatch.delenv("TVO_CACHE_DIR")
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path))
    assert disk_cache.folder() == tmp_path / "tvo"


def name(text: str) -> str:
    return disk_cache.key(text.encode())


def test_the_least_recently_used_go_once_a_kind_is_full(cache, monkeypatch):
    monkeypatch.setattr(disk_cache, "MAX_BYTES", 3 * (1000 + 200))
    for i in range(6):
        assert disk_cache.store("k", name(f"e{i}"), np.full((10, 100), i, np.int8))
        os.utime(cache / "k" / name(f"e{i}"), (1000 + i, 1000 + i))  # oldest first, whatever the clock
    assert disk_cache.load("k", name("e3")) is not None  # read now: the most recent
    assert disk_cache.store("k", name("e6"), np.zeros((10, 100), np.int8))
    kept = sorted(p.name for p in (cache / "k").iterdir())
    assert len(kept) == 3 and name("e3") in kept and name("e6") in kept and name("e0") not in kept


@given(
    st.sampled_from([np.int8, np.uint8, np.int16, np.float64]),
    st.integers(1, 9),
    st.integers(1, 9),
    st.integers(0, 2**32 - 1),
)
def test_any_2d_array_comes_back_as_it_went_in(tmp_path_factory, dtype, h, w, seed):
    folder = tmp_path_factory.mktemp("c")
    array = np.random.default_rng(seed).integers(-100, 100, (h, w)).astype(dtype)
    with pytest.MonkeyPatch.context() as mp:
        mp.setenv("TVO_CACHE_DIR", str(folder))
        assert disk_cache.store("k", name("x"), array)
        back = disk_cache.load("k", name("x"))
    assert back is not None and back.dtype == array.dtype and np.array_equal(back, array)
    back[0, 0] = 1  # writable


def test_a_fresh_process_that_finds_the_map_cached_does_not_import_pillow(cache):
    code = (
        "import sys; from tvo_core.maps.mapio import load_map; g = load_map('maps/building.yaml'); "
        "print(int((g.data == 100).sum()), 'PIL.Image' in sys.modules)"
    )
    env = {**os.environ, "TVO_CACHE_DIR": str(cache)}
    runs = [
        subprocess.run([sys.executable, "-c", code], cwd=ROOT, env=env, capture_output=True, text=True) for _ in "12"
    ]
    (first_count, first_pil), (second_count, second_pil) = (r.stdout.split() for r in runs)
    assert first_count == second_count and first_pil == "True" and second_pil == "False"


def test_threads_storing_the_same_entry_at_once_leave_it_whole(cache):
    from concurrent.futures import ThreadPoolExecutor

    array = np.arange(200_000, dtype=np.int8).reshape(400, 500)
    with ThreadPoolExecutor(4) as pool:
        assert all(pool.map(lambda _: disk_cache.store("k", name("same"), array), range(16)))
    back = disk_cache.load("k", name("same"))
    assert back is not None and np.array_equal(back, array)
    assert [p.name for p in (cache / "k").iterdir()] == [name("same")]  # no temporary file left behind


def test_a_folder_someone_else_may_write_is_not_used(tmp_path, monkeypatch):
    """An entry planted where another user can write: consistent with itself, its name and its
    hash, and wrong (a wall opened). A folder not this user's alone is never read from."""
    shared = tmp_path / "shared"
    shared.mkdir()
    path = write_map(tmp_path, [[254, 0, 254]])
    monkeypatch.setenv("TVO_CACHE_DIR", str(shared))
    monkeypatch.setattr(disk_cache, "_trusted", {})
    shared.chmod(0o700)
    truth = load_map(path).data.copy()  # stored: the folder is private
    (entry,) = entries(shared)
    forged = bytearray(entry.read_bytes())
    cells = np.frombuffer(bytes(forged[disk_cache._HEAD :]), np.int8).copy()
    cells[cells == 100] = 0  # the wall opened
    forged[disk_cache._HEAD :] = cells.tobytes()
    digest_at = disk_cache._HEAD - disk_cache._DIGEST
    forged[digest_at : disk_cache._HEAD] = disk_cache._digest(cells.tobytes())
    entry.write_bytes(bytes(forged))
    shared.chmod(0o777)  # now anyone may have written it
    monkeypatch.setattr(disk_cache, "_trusted", {})
    assert np.array_equal(load_map(path).data, truth), "the planted cells are not used"
    if hasattr(os, "geteuid") and os.geteuid() == 0:  # another owner, even with a strict mode
        shared.chmod(0o700)
        os.chown(shared, 23456, 23456)
        monkeypatch.setattr(disk_cache, "_trusted", {})
        assert np.array_equal(load_map(path).data, truth)
    link = tmp_path / "link"
    link.symlink_to(shared)
    monkeypatch.setenv("TVO_CACHE_DIR", str(link))
    monkeypatch.setattr(disk_cache, "_trusted", {})
    assert disk_cache.load(mapio.CELLS_KIND, entry.name) is None


def test_an_entry_under_another_name_or_of_objects_is_refused_without_a_traceback(cache):
    a, b = name("a"), name("b")
    assert disk_cache.store("k", a, np.zeros((2, 2), np.int8))
    (cache / "k" / a).rename(cache / "k" / b)  # a whole, self-consistent entry, moved
    assert disk_cache.load("k", b) is None
    assert not disk_cache.store("k", a, np.array([[object()]], dtype=object))
    assert disk_cache.store("k", a, np.zeros((1, 1), np.int8))
    data = bytearray((cache / "k" / a).read_bytes())
    at = len(disk_cache.MAGIC) + 64
    data[at : at + 8] = b"|O".ljust(8, b"\0")  # the header claims objects (numpy would unpickle)
    (cache / "k" / a).write_bytes(bytes(data))
    assert disk_cache.load("k", a) is None
