"""Every command's output stays what it was, byte for byte (``tools/outputs.py``): a refactoring
that changes an answer, a message or a written file fails here, naming the command."""

from __future__ import annotations

import json
from pathlib import Path

from tools import outputs

from .helpers import needs_real_maps

FIXTURES = Path(__file__).parent / "fixtures"


def _same_as_recorded(commands: list[tuple[str, list[str]]], fixture: str) -> None:
    before = json.loads((FIXTURES / fixture).read_text())
    found = outputs.differences(before, outputs.record(commands))
    assert not found, "\n".join(found) + "\n(if the change is meant: python tools/outputs.py --only ... --write ...)"


def test_every_command_on_the_shipped_files_says_what_it_said():
    _same_as_recorded(outputs.bundled(), "outputs-bundled.json")


@needs_real_maps
def test_map_info_and_exports_on_the_real_maps_are_unchanged():
    _same_as_recorded(outputs.real_maps(), "outputs-real.json")


def test_the_comparison_notices_a_changed_answer():
    before = outputs.record(
        [("timeline", ["timeline", "schedules/lunch.yaml", "--from", "2026-12-14T00:00", "--to", "2026-12-15T00:00"])]
    )
    changed = json.loads(json.dumps(before))
    changed["timeline"]["stdout"] = changed["timeline"]["stdout"].replace("13:30", "13:31")
    assert outputs.differences(changed, before) == ["timeline: stdout differs"]
    assert "13:30" in before["timeline"]["stdout"]
