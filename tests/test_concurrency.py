"""Real processes saving the same schedule at once: no save may replace a version it did not read."""

from __future__ import annotations

import subprocess
import sys
import textwrap

from tvo_core.schedules.checking import load_schedule

from .console_helpers import site_copy

WRITER = textwrap.dedent("""\
    import sys, time
    from tvo_core.errors import ConflictError
    from tvo_core.maps.geometry import Rect
    from tvo_core.schedules.closure import Closure
    from tvo_core.schedules.document import ScheduleDocument
    from tvo_core.schedules.windows import AlwaysWindow
    path, name, count = sys.argv[1], sys.argv[2], int(sys.argv[3])
    if name == "slow":  # a slow disk: time passes between "is it as I read it?" and the rename
        import tvo_core.safe_write as sw
        replace = sw._replace
        sw._replace = lambda *a, **k: (time.sleep(0.03), replace(*a, **k))[1]
    saved = conflicts = 0
    deadline = time.monotonic() + 60
    for i in range(count):
        while time.monotonic() < deadline:
            doc = ScheduleDocument.open(path)
            doc.put(Closure(f"{name}-{i}", Rect(i, 0, i + 1, 1), windows=(AlwaysWindow(),)))
            try:
                doc.save()
            except ConflictError:
                conflicts += 1
                continue
            print(f"{name}-{i}", flush=True)
            saved += 1
            break
    print("conflicts", conflicts, file=sys.stderr)
""")


SAVES = 15  # each writer's: enough to meet the other's saves many times


def test_two_processes_saving_at_once_lose_no_edit(tmp_path):
    schedule = site_copy(tmp_path)
    writers = [
        subprocess.Popen(
            [sys.executable, "-c", WRITER, str(schedule), name, str(SAVES)],
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            text=True,
        )
        for name in ("slow", "quick")
    ]
    reported: list[str] = []
    for proc in writers:
        out, err = proc.communicate(timeout=120)
        assert proc.returncode == 0, err
        reported += out.split()
    assert len(reported) == 2 * SAVES, "every writer got all its saves in (re-reading on a conflict)"
    final = {c.id for c in load_schedule(schedule).closures}
    lost = sorted(set(reported) - final)
    assert lost == [], f"{len(lost)} reported saves were overwritten: {lost[:5]}"
    assert "cafeteria" in final, "nobody's save dropped what was there before"
