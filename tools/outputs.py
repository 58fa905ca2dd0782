"""Every command's output on the bundled files (and the real maps when ``../shared`` is there),
recorded so a refactoring can show it changed nothing, byte for byte.

    python tools/outputs.py --write FILE     record stdout, stderr, exit code and written files
    python tools/outputs.py --compare FILE   run again and list every difference (exit 1 if any)

The commands run in this process through ``tvo_core.cli.main.main`` with a fixed "now"; figures
that measure this machine (milliseconds, seconds of compute) are masked, nothing else. The test
``tests/test_outputs.py`` compares them with ``tests/fixtures/outputs-bundled.json`` and
``outputs-real.json`` (``--only bundled`` / ``--only real`` writes each).
"""

from __future__ import annotations

import argparse
import contextlib
import hashlib
import io
import json
import os
import re
import sys
import tempfile
from datetime import datetime, timezone
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

#: The "now" every command is given (a Monday, before the lunch window of the bundled demo).
NOW = datetime(2026, 12, 14, 1, 0, tzinfo=timezone.utc)
#: What measures the machine, not the product: masked before comparing.
TIMINGS = re.compile(r'("?[a-z_]*_ms"?:\s*)[0-9.]+|(\bin )[0-9.]+( ?m?s\b)')

S, L, E1 = "schedules/lunch.yaml", "schedules/lunch-polygon.yaml", "schedules/experiment1.yaml"


def bundled() -> list[tuple[str, list[str]]]:
    """(name, argv) for every command on the shipped files; ``{out}`` is a fresh folder."""
    noon = "2026-12-14T12:00"
    return [
        ("check lunch", ["check", S]),
        ("check lunch json", ["check", S, "--json"]),
        ("check polygon", ["check", L]),
        ("check experiment1", ["check", E1]),
        ("check lunch impact", ["check", S, "--impact", "--json"]),
        ("timeline lunch", ["timeline", S, "--from", "2026-12-14T00:00", "--to", "2026-12-16T00:00"]),
        ("timeline lunch json", ["timeline", S, "--from", "2026-12-14T00:00", "--to", "2026-12-15T00:00", "--json"]),
        ("timeline experiment1", ["timeline", E1, "--from", "2026-12-14T08:00", "--to", "2026-12-14T10:00"]),
        ("plan lunch noon", ["plan", S, "--start", "S", "--goal", "G", "--at", noon]),
        (
            "plan lunch noon point json",
            ["plan", S, "--start", "S", "--goal", "G", "--at", noon, "--radius", "0", "--json"],
        ),
        (
            "plan lunch morning p3dx",
            ["plan", S, "--start", "S", "--goal", "G", "--at", "2026-12-14T09:00", "--robot", "p3dx"],
        ),
        ("plan polygon noon", ["plan", L, "--start", "S", "--goal", "G", "--at", noon, "--json"]),
        ("plan lab pixels", ["plan", "maps/lab.yaml", "--start", "64,435", "--goal", "66,240", "--radius", "0"]),
        (
            "forecast lunch",
            ["forecast", S, "--start", "S", "--goal", "G", "--from", "2026-12-14T10:00", "--to", "2026-12-14T15:00"],
        ),
        (
            "forecast experiment1 json",
            [
                "forecast",
                E1,
                "--start",
                "S",
                "--goal",
                "G",
                "--from",
                "2026-12-14T08:30",
                "--to",
                "2026-12-14T10:00",
                "--json",
            ],
        ),
        ("impact lunch", ["impact", S, "--from", "2026-12-14T10:00", "--to", "2026-12-14T15:00"]),
        ("impact lunch json", ["impact", S, "--from", "2026-12-14T10:00", "--to", "2026-12-14T15:00", "--json"]),
        (
            "impact experiment1 point",
            ["impact", E1, "--from", "2026-12-14T08:30", "--to", "2026-12-14T10:00", "--radius", "0"],
        ),
        ("export keepout", ["export", S, "--at", noon, "-o", "{out}/keepout"]),
        ("export effective", ["export", S, "--at", noon, "-o", "{out}/eff", "--effective"]),
        ("export grown", ["export", S, "--at", noon, "-o", "{out}/grown", "--grow", "turtlebot"]),
        ("export vector objects", ["export", L, "--at", noon, "-o", "{out}/vo", "--format", "nav2-vo"]),
        ("export humble", ["export", S, "--at", noon, "-o", "{out}/humble", "--nav2", "humble", "--json"]),
        ("simulate lunch", ["simulate", S, "--start", "S", "--goal", "G", "--at", noon, "--json"]),
        ("simulate experiment1", ["simulate", E1, "--start", "S", "--goal", "G", "--at", "2026-12-14T09:05"]),
        ("map info building", ["map", "info", "maps/building.yaml"]),
        ("map info lab json", ["map", "info", "maps/lab.yaml", "--json"]),
        ("nav2 params", ["nav2", "params", "--distro", "jazzy", "-o", "{out}/nav2.yaml"]),
        ("reproduce", ["reproduce", "--json"]),
        ("bad file", ["check", "schedules/missing.yaml"]),
        ("bad point", ["plan", S, "--start", "S", "--goal", "nowhere"]),
    ]


SHARED = Path(os.environ.get("TVO_SHARED", ROOT.parent / "shared")).resolve()
#: Where the real maps' schedules are written (named ``{site}`` in what is recorded).
SITE = Path(tempfile.mkdtemp(prefix="tvo-outputs-"))


def real_maps() -> list[tuple[str, list[str]]]:
    """``map info`` on each real map, and the mask and merged map of a closure over its middle."""
    shared = SHARED / "maps-real"
    if not shared.is_dir():
        return []
    from PIL import Image

    from tvo_core.maps.mapio import read_map_yaml

    out = []
    for path in sorted(shared.glob("*/*.yaml")):
        name = f"{path.parent.name}/{path.name}"
        with Image.open(read_map_yaml(path).image) as image:
            w, h = image.size
        schedule = SITE / f"{path.parent.name}-{path.stem}.yaml"
        box = [w // 3, h // 3, w // 2, h // 2]
        schedule.write_text(
            f"version: 1\ntimezone: UTC\nmap: {path}\nclosures:\n  - id: middle\n    rect: {box}\n"
            "    windows:\n      - always: true\n"
        )
        out.append((f"map info {name}", ["map", "info", str(path), "--json"]))
        out.append((f"export {name}", ["export", str(schedule), "-o", "{out}/real", "--json"]))
        out.append((f"export effective {name}", ["export", str(schedule), "-o", "{out}/eff", "--effective"]))
    return out


def _digest(folder: Path) -> dict[str, str]:
    """Each file's sha256, the folders it names (this run's, the checkout's) put as words."""

    def named(data: bytes) -> bytes:
        try:
            return _named(data.decode("utf-8"), str(folder)).encode("utf-8")
        except UnicodeDecodeError:  # an image: no folder in it
            return data

    return {
        str(p.relative_to(folder)): hashlib.sha256(named(p.read_bytes())).hexdigest()
        for p in sorted(folder.rglob("*"))
        if p.is_file()
    }


def _named(text: str, out: str) -> str:
    """The folders that differ from run to run and clone to clone, put as words."""
    for folder, word in ((out, "{out}"), (str(SITE), "{site}"), (str(SHARED), "{shared}"), (str(ROOT), "{root}")):
        text = text.replace(folder, word)
    return text


def run_one(argv: list[str]) -> dict[str, object]:
    """Exit code, masked stdout and stderr, and the sha256 of every file the command wrote."""
    from tvo_core.cli.main import main

    with tempfile.TemporaryDirectory() as tmp:
        args = [a.replace("{out}", tmp) for a in argv]
        stdout, stderr = io.StringIO(), io.StringIO()
        here = os.getcwd()
        os.chdir(ROOT)
        try:
            with contextlib.redirect_stdout(stdout), contextlib.redirect_stderr(stderr):
                code = main(args, now=NOW)
        except SystemExit as exc:  # argparse's usage errors
            code = exc.code if isinstance(exc.code, int) else 2
        finally:
            os.chdir(here)

        def masked(text: str) -> str:
            return TIMINGS.sub(
                lambda m: (m.group(1) or m.group(2)) + "#" + (m.group(3) or ""),
                _named(text, tmp),
            )

        return {
            "exit": code,
            "stdout": masked(stdout.getvalue()),
            "stderr": masked(stderr.getvalue()),
            "files": _digest(Path(tmp)),
        }


def record(commands: list[tuple[str, list[str]]]) -> dict[str, dict[str, object]]:
    return {name: run_one(argv) for name, argv in commands}


def differences(before: dict[str, dict[str, object]], now: dict[str, dict[str, object]]) -> list[str]:
    out = []
    for name in sorted(set(before) | set(now)):
        if name not in now or name not in before:
            out.append(f"{name}: only {'before' if name in before else 'now'}")
            continue
        for key in ("exit", "stdout", "stderr", "files"):
            if before[name][key] != now[name][key]:
                out.append(f"{name}: {key} differs")
    return out


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    what = parser.add_mutually_exclusive_group(required=True)
    what.add_argument("--write", metavar="FILE")
    what.add_argument("--compare", metavar="FILE")
    parser.add_argument("--only", choices=("bundled", "real"), help="the shipped files, or the real maps")
    args = parser.parse_args()
    commands = (bundled() if args.only != "real" else []) + (real_maps() if args.only != "bundled" else [])
    now = record(commands)
    if args.write:
        Path(args.write).write_text(json.dumps(now, indent=1, sort_keys=True) + "\n")
        print(f"{len(now)} commands recorded in {args.write}")
        return 0
    before = json.loads(Path(args.compare).read_text())
    found = differences(before, now)
    print("\n".join(found) if found else f"{len(now)} commands, every output the same")
    return 1 if found else 0


if __name__ == "__main__":
    sys.exit(main())
