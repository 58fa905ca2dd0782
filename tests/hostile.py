"""A hostile corpus, generated (nothing big is committed): maps, schedules and command lines that
once hung tvo, crashed it with a traceback, ran it out of memory, or were wrongly accepted.

``cases(folder)`` writes the files and returns ``(name, argv, expected)``: ``expected`` is the set
of exit codes a clean answer may have, and optionally a phrase the error must contain.
Run as a script (``hostile.py FOLDER MANY [PART PARTS]``), it runs its share of the cases in this
one process, each under a CPU-time limit, and prints one JSON line per case: the exit code,
whether a traceback escaped, the CPU seconds taken.
"""

from __future__ import annotations

import contextlib
import io
import json
import os
import resource
import signal
import sys
import time
import traceback
from collections.abc import Callable
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
BUILDING = ROOT / "maps" / "building.yaml"
LUNCH = ROOT / "schedules" / "lunch.yaml"
MAP_YAML = (
    "image: {image}\nresolution: {res}\norigin: [0.0, 0.0, 0.0]\nnegate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n"
)
SCHEDULE = "version: 1\ntimezone: UTC\nmap: {map}\nclosures:\n{closures}"
ALIAS_BOMB = "\n".join(
    ["a: &a [lol, lol, lol, lol, lol, lol, lol, lol, lol]"]
    + [f"{chr(98 + i)}: &{chr(98 + i)} [" + ", ".join([f"*{chr(97 + i)}"] * 9) + "]" for i in range(8)]
)
CLEAN = {0, 1, 2}
BAD = {2}


def _pgm(path: Path, width: int = 20, height: int = 10) -> Path:
    path.write_bytes(f"P5\n{width} {height}\n255\n".encode() + bytes([254]) * (width * height))
    return path


def _map(folder: Path, name: str, **fields: str) -> Path:
    image = fields.pop("image", None)
    if image is None:
        image = _pgm(folder / f"{name}.pgm").name
    text = MAP_YAML.format(image=image, res=fields.pop("res", "0.05"))
    for key, value in fields.items():
        text = (
            text.replace(f"{key}: ", f"{key}: {value}  # was: ", 1)
            if f"{key}: " in text
            else text + f"{key}: {value}\n"
        )
    path = folder / f"{name}.yaml"
    path.write_text(text)
    return path


def _schedule(folder: Path, name: str, closures: str, map_path: Path | None = None) -> Path:
    path = folder / f"{name}.schedule.yaml"
    path.write_text(SCHEDULE.format(map=map_path or BUILDING, closures=closures))
    return path


def _closure(window: str, rect: str = "[0, 0, 4, 4]", ident: str = "a") -> str:
    return f"  - id: {ident}\n    rect: {rect}\n    windows:\n      - {window}\n"


Case = tuple[str, list[str], set[int], str, float]


def cases(folder: Path, *, many: int = 2000) -> list[Case]:
    folder.mkdir(parents=True, exist_ok=True)
    out: list[Case] = []

    def add(name: str, argv: list[str], expected: set[int] = BAD, phrase: str = "", cpu: float = 0.0) -> None:
        """``cpu``: the CPU seconds the case may take, where less than the corpus's limit: a cap
        that bounds work must refuse early, not after the work."""
        out.append((name, argv, expected, phrase, cpu or CPU_LIMIT_S))

    # -- maps -------------------------------------------------------------------------------------
    fifo = folder / "fifo.yaml"
    os.mkfifo(fifo)
    add("map: a FIFO as the YAML", ["map", "info", str(fifo)], BAD, "FIFO")
    os.mkfifo(folder / "fifo.pgm")
    add("map: a FIFO as the image", ["map", "info", str(_map(folder, "fifo-image", image="fifo.pgm"))], BAD, "FIFO")
    (folder / "zero.yaml").symlink_to("/dev/zero")
    add("map: /dev/zero through a symlink", ["map", "info", str(folder / "zero.yaml")], BAD, "device")
    (folder / "zero.pgm").symlink_to("/dev/zero")
    add(
        "map: /dev/zero as the image", ["map", "info", str(_map(folder, "zero-image", image="zero.pgm"))], BAD, "device"
    )
    add("map: a folder", ["map", "info", str(folder)], BAD, "folder")
    huge = folder / "huge.yaml"
    with open(huge, "wb") as handle:
        handle.truncate(150 << 20)  # sparse: 150 MB on paper, nothing on disk
    add("map: a 150 MB YAML", ["map", "info", str(huge)], BAD, "more than")
    comment = folder / "comment.pgm"
    with open(comment, "wb") as handle:
        handle.write(b"P5\n# ")
        handle.truncate(50 << 20)
    add(
        "map: a PGM with a 50 MB comment",
        ["map", "info", str(_map(folder, "comment", image="comment.pgm"))],
        BAD,
        "header",
    )
    bomb = folder / "bomb.yaml"
    bomb.write_text(
        ALIAS_BOMB
        + "\nimage: x.pgm\nresolution: 0.05\norigin: *i\nnegate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.2\n"
    )
    add("map: a billion laughs in origin", ["map", "info", str(bomb)], BAD, "origin")
    add("map: resolution 1e-320", ["map", "info", str(_map(folder, "tiny", res="1.0e-320"))], BAD, "resolution")
    add("map: resolution nan", ["map", "info", str(_map(folder, "nan", res=".nan"))], BAD, "resolution")
    add("map: resolution as text, as Nav2 reads it", ["map", "info", str(_map(folder, "quoted", res='"0.05"'))], {0})
    add("map: resolution 5e-2, as Nav2 reads it", ["map", "info", str(_map(folder, "exp", res="5e-2"))], {0})
    tab = _map(folder, "tab")
    tab.write_text(tab.read_text().replace("negate: 0\n", "negate: 0\t# a tab before a comment\n"))
    add("map: a tab before a comment, as Nav2 reads it", ["map", "info", str(tab)], {0})
    truncated = folder / "short.pgm"
    truncated.write_bytes(b"P5\n20 10\n255\n" + bytes(50))
    add("map: a truncated PGM", ["map", "info", str(_map(folder, "short", image="short.pgm"))], BAD, "")
    (folder / "junk.png").write_bytes(b"\x89PNG\r\n\x1a\n" + os.urandom(200))
    add("map: a broken PNG", ["map", "info", str(_map(folder, "junk", image="junk.png"))], BAD, "")
    (folder / "giant.pgm").write_bytes(b"P5 100000 100000 255\n" + bytes(10))
    add(
        "map: a header claiming 10 G cells",
        ["map", "info", str(_map(folder, "giant", image="giant.pgm"))],
        BAD,
        "refused before decoding",
    )
    (folder / "empty.yaml").write_text("")
    add("map: an empty YAML", ["map", "info", str(folder / "empty.yaml")], BAD, "")
    (folder / "binary.yaml").write_bytes(os.urandom(300))
    add("map: binary junk", ["map", "info", str(folder / "binary.yaml")], BAD, "")
    add(
        "map: the image given instead of the YAML",
        ["plan", str(ROOT / "maps" / "building.pgm"), "--start", "1,1", "--goal", "2,2"],
        BAD,
        "is an image",
    )
    # -- schedules --------------------------------------------------------------------------------
    os.mkfifo(folder / "fifo.schedule.yaml")
    add("schedule: a FIFO", ["check", str(folder / "fifo.schedule.yaml")], BAD, "FIFO")
    (folder / "zero.schedule.yaml").symlink_to("/dev/zero")
    add("schedule: /dev/zero", ["check", str(folder / "zero.schedule.yaml")], BAD, "device")
    laughs = folder / "laughs.schedule.yaml"
    laughs.write_text(
        ALIAS_BOMB + "\nversion: 1\ntimezone: UTC\nclosures:\n  - id: *i\n    rect: *i\n    windows: []\n"
    )
    add("schedule: a billion laughs in rect and id", ["check", str(laughs)], BAD, "")
    # Every other field whose message quotes its value (the third round): one bomb each.
    window_of = {
        "cron": '{cron: *i, duration: 1h}', "duration": '{cron: "0 9 * * *", duration: *i}',
        "between": '{between: *i}', "days": '{between: "09:00-10:00", days: *i}',
        "start": '{start: *i, duration: 1h}', "end": '{start: "2026-12-14T09:00", end: *i}',
    }  # fmt: skip
    # Each twice: as written, libyaml's reader refuses it by its count of values before any field
    # is looked at; with a merge key (which only ruamel reads) it reaches the field's own check.
    bombs = {
        field: f"\nversion: 1\ntimezone: UTC\nclosures:\n  - id: a\n    rect: [0, 0, 4, 4]\n    windows: [{window}]\n"
        for field, window in window_of.items()
    }
    bombs["version"] = "\nversion: *i\ntimezone: UTC\nclosures: []\n"
    bombs["timezone"] = "\nversion: 1\ntimezone: *i\nclosures: []\n"
    bombs["map"] = "\nversion: 1\ntimezone: UTC\nmap: *i\nclosures: []\n"
    for field, rest in bombs.items():
        path = folder / f"laughs-{field}.yaml"
        path.write_text(ALIAS_BOMB + rest)
        add(f"schedule: a billion laughs in {field}", ["check", str(path)], BAD, "1,000,000 values", cpu=5)
        path = folder / f"laughs-{field}-ruamel.yaml"
        path.write_text("ruamel: &r {x: 1}\nreads: {<<: *r}\n" + ALIAS_BOMB + rest)
        said = "must be ISO 8601" if field in ("start", "end") else f"{field} [[[["  # its own message, cut short
        add(f"schedule: a billion laughs in {field}, read by ruamel", ["check", str(path)], BAD, said)
    polygon = "  - id: p\n    polygon: {}\n    windows:\n      - always: true\n"
    add(
        "schedule: a polygon with 20,000 vertices",
        ["check", str(_schedule(folder, "many-vertices", polygon.format([[i, i % 3] for i in range(20_000)])))],
        BAD,
        "at most 10,000",
    )
    add(
        "schedule: a polygon a googol pixels wide",
        ["check", str(_schedule(folder, "googol", polygon.format("[[0, 0], [1e100, 0], [0, 1e100]]")))],
        BAD,
        "beyond any map",
    )
    add(
        "schedule: a polygon with an infinite vertex",
        ["check", str(_schedule(folder, "inf", polygon.format("[[0, 0], [.inf, 0], [0, 4]]")))],
        BAD,
        "pixel numbers",
    )
    add(
        "schedule: a polygon vertex that is a mapping",
        ["check", str(_schedule(folder, "nested", polygon.format("[[0, 0], {a: 1}, [0, 4]]")))],
        BAD,
        "polygon must be a list",
    )
    add(
        "schedule: cron with R",
        ["check", str(_schedule(folder, "random", _closure('cron: "R 12 * * *"\n        duration: 1h')))],
        BAD,
        "random",
    )
    add(
        "schedule: cron with seconds",
        ["check", str(_schedule(folder, "seconds", _closure('cron: "0 12 * * * 30"\n        duration: 1h')))],
        BAD,
        "seconds",
    )
    add(
        "schedule: cron with a year",
        ["check", str(_schedule(folder, "year", _closure('cron: "0 12 * * * * 2027"\n        duration: 1h')))],
        BAD,
        "year",
    )
    add(
        "schedule: a minutely cron lasting 366 days",
        ["check", str(_schedule(folder, "overlap", _closure('cron: "* * * * *"\n        duration: 366d')))],
        BAD,
        "overlaps itself",
    )
    minutely = _schedule(folder, "minutely", _closure('cron: "* * * * *"\n        duration: 1m'))
    add("schedule: minutely windows back to back, checked", ["check", str(minutely)], {0})
    for command, goal in (("plan", "760,1255"), ("simulate", "520,82")):
        add(
            f"schedule: minutely windows, {command}",
            [
                command,
                str(BUILDING),
                "--schedule",
                str(minutely),
                "--at",
                "2026-12-14T12:00",
                "--start",
                "499,82",
                "--goal",
                goal,
            ],
            {0},
        )
    add(
        "schedule: 20 years of minutely windows",
        ["timeline", str(minutely), "--from", "2026-01-01T00:00", "--to", "2046-01-01T00:00"],
        BAD,
        "shorter span",
        3,  # refused as the count passes, not after making a stretch of starts (13 s)
    )
    add(
        "schedule: the year 1",
        ["check", str(_schedule(folder, "year1", _closure("start: 0001-01-01T00:00\n        duration: 1h")))],
        BAD,
        "outside the years",
    )
    add(
        "schedule: the year 9999",
        ["check", str(_schedule(folder, "year9999", _closure("start: 9999-12-31T00:00\n        duration: 1h")))],
        BAD,
        "outside the years",
    )
    deep = folder / "deep.schedule.yaml"
    deep.write_text("version: 1\ntimezone: UTC\nclosures: " + "[" * 5000 + "]" * 5000 + "\n")
    add("schedule: nested 5000 deep", ["check", str(deep)], BAD, "nests lists and mappings", cpu=2)
    (folder / "nul.schedule.yaml").write_bytes(b"version: 1\x00\n")
    add("schedule: NUL bytes", ["check", str(folder / "nul.schedule.yaml")], BAD, "NUL")
    (folder / "latin.schedule.yaml").write_bytes("label: caf\xe9\n".encode("latin-1"))
    add("schedule: not UTF-8", ["check", str(folder / "latin.schedule.yaml")], BAD, "UTF-8")
    lots = "".join(
        _closure('between: "11:30-13:30"', f"[{i % 1000}, {i // 1000}, {i % 1000 + 2}, {i // 1000 + 2}]", f"c{i}")
        for i in range(many)
    )
    add(f"schedule: {many:,} closures", ["check", str(_schedule(folder, "many", lots))], {0})
    # -- command lines ----------------------------------------------------------------------------
    plan = ["plan", str(BUILDING)]
    for point, words in (
        ("1_0,1", "plain numbers"),
        ("\u0661,\u0662", "plain numbers"),
        ("nan,1", "plain numbers"),
        ("inf,1", "plain numbers"),
        ("1,2,3", "expected X,Y"),
    ):
        add(f"cli: the point {point!r}", [*plan, "--start", point, "--goal", "760,1255"], BAD, words)
    add("cli: --radius nan", [*plan, "--start", "499,82", "--goal", "760,1255", "--radius", "nan"], BAD, "--radius")
    add("cli: --radius -1", [*plan, "--start", "499,82", "--goal", "760,1255", "--radius", "-1"], BAD, "--radius")
    for at in ("0001-01-01T00:00", "9999-12-31T23:59", "2026-13-01T00:00", "yesterday"):
        add(f"cli: --at {at}", [*plan, "--schedule", str(LUNCH), "--at", at, "--start", "S", "--goal", "G"], BAD, "")
    add(
        "cli: timeline across all of time",
        ["timeline", str(LUNCH), "--from", "0001-01-01T00:00", "--to", "9999-12-31T00:00"],
        BAD,
        "outside the years",
    )
    for prefix in ("/dev/null/x", "/proc/x", f"{folder}/"):
        add(
            f"cli: export -o {prefix}",
            ["export", str(BUILDING), "--schedule", str(LUNCH), "--at", "2026-12-14T12:00", "-o", prefix],
            BAD,
            "",
        )
    add(
        "cli: map build -o /dev/null/b",
        ["map", "build", str(BUILDING), "--waypoints", "499,82", "520,82", "-o", "/dev/null/b"],
        BAD,
        "",
    )
    add(
        "cli: map build --seed -1",
        ["map", "build", str(BUILDING), "--waypoints", "499,82", "520,82", "-o", str(folder / "b"), "--seed", "-1"],
        BAD,
        "--seed",
    )
    add(
        "cli: simulate --rate 0",
        [
            "simulate",
            str(BUILDING),
            "--schedule",
            str(LUNCH),
            "--at",
            "2026-12-14T12:00",
            "--start",
            "S",
            "--goal",
            "G",
            "--rate",
            "0",
        ],
        BAD,
        "--rate",
    )
    add("cli: an unknown command", ["frobnicate"], BAD, "unknown command")
    add("cli: a negative metre point written with =", [*plan, "--start=-1.5m,2m", "--goal", "760,1255"], {1, 2})

    # -- numbers on their way to a cell index (third round) -----------------------------------------
    fine = _map(folder, "fine", res="0.0001")
    far = _map(folder, "far-origin", origin="[1.0e308, 0.0, 0.0]")
    corner = "  - id: p\n    polygon: {vertices}\n    windows: [{{always: true}}]\n"
    add(
        "schedule: a metre corner that is infinite in pixels",
        [
            "check",
            str(
                _schedule(
                    folder, "inf-corner", corner.format(vertices='[["1e305m", "0m"], ["1m", "0m"], ["1m", "1m"]]'), fine
                )
            ),
        ],
        BAD,
        "beyond any map",
    )
    add(
        "schedule: pixel corners near the int64 limit",
        [
            "check",
            str(
                _schedule(
                    folder,
                    "int64-corner",
                    corner.format(vertices="[[1.0e19, 0], [1.00000000000000041e19, 0], [1.0e19, 4096]]"),
                )
            ),
        ],
        BAD,
        "beyond any map",
    )
    add(
        "cli: a metre point that is infinite in pixels",
        ["plan", str(fine), "--start=1e305m,1m", "--goal", "2,2"],
        BAD,
        "beyond any map",
    )
    add(
        "cli: a metre point on a map whose origin is 1e308",
        ["plan", str(far), "--start=1m,1m", "--goal", "2,2"],
        BAD,
        "beyond any map",
    )
    _work_caps(folder, add)
    return out


def _work_caps(folder: Path, add: Callable[..., None]) -> None:
    """Caps on work, not bytes (third round): each refused early with the cap named, or done
    within a bounded CPU time. The CPU budgets are generous (a refusal takes well under a
    second here), so only work that is not bounded at all fails them."""
    head = f"version: 1\ntimezone: UTC\nmap: {BUILDING}\n"
    # The vertices repeat every 1,200 (37 and 91 are prime to 300 and 400): one round written
    # out, then repeated, as formatting a million vertices one by one took most of a second.
    round_trip = [f"[{500 + (i * 37) % 300}, {600 + (i * 91) % 400}]" for i in range(1200)]

    def polygon(count: int) -> str:
        whole, rest = divmod(count, len(round_trip))
        return "[" + ", ".join(round_trip * whole + round_trip[:rest]) + "]"

    big = folder / "vertices-100k.yaml"
    big.write_text(head + f"closures:\n  - id: p\n    polygon: {polygon(100_000)}\n    windows: [{{always: true}}]\n")
    add("caps: a polygon of 100,000 vertices", ["check", str(big)], BAD, "at most 10,000 vertices", cpu=8)
    many_polygons = folder / "polygons-110x10k.yaml"
    with many_polygons.open("w") as f:
        f.write(head + "closures:\n")
        ring = polygon(9_999)
        for k in range(110):
            f.write(f"  - id: p{k}\n    polygon: {ring}\n    windows: [{{always: true}}]\n")
    add("caps: 110 polygons of 9,999 vertices", ["check", str(many_polygons)], BAD, "100,000 vertices in all", cpu=15)
    triangle = "[[0, 0], [8190, 0], [0, 8190]]"
    aliased = folder / "aliased-triangle.yaml"
    aliased.write_text(
        head
        + f"closures:\n  - id: t0\n    polygon: &tri {triangle}\n    windows: [{{always: true}}]\n"
        + "".join(f"  - id: t{k}\n    polygon: *tri\n    windows: [{{always: true}}]\n" for k in range(1, 20))
    )
    add("caps: 20 closures sharing one 8190-pixel triangle", ["check", str(aliased)], {0}, "", cpu=15)
    distinct = folder / "distinct-triangles.yaml"
    distinct.write_text(
        head
        + "closures:\n"
        + "".join(
            f"  - id: t{k}\n    polygon: [[{k}, 0], [{8190 + k}, 0], [{k}, 8190]]\n    windows: [{{always: true}}]\n"
            for k in range(20)
        )
    )
    add("caps: 20 distinct 8190-pixel triangles", ["check", str(distinct)], BAD, "span at most", cpu=15)
    places = folder / "places-500.yaml"
    places.write_text(
        head
        + "places:\n"
        + "".join(f"  p{k}: [{499 + (k % 20)}, {82 + k // 20}]\n" for k in range(500))
        + "closures:\n"
        + _closure('between: "00:00-23:59"', "[576, 1161, 596, 1214]")
    )
    add("caps: tvo impact on 500 places", ["impact", str(places)], BAD, "pairs, more than", cpu=8)
    ten_thousand = folder / "closures-10k.yaml"
    ten_thousand.write_text(
        head
        + "closures:\n"
        + "".join(
            _closure(
                f'between: "{k % 24:02d}:00-{k % 24:02d}:30"',
                f"[{k % 1000}, {k % 1200}, {k % 1000 + 9}, {k % 1200 + 9}]",
                f"c{k}",
            )
            for k in range(10_000)
        )
    )
    add("caps: tvo check on 10,000 closures", ["check", str(ten_thousand)], {0}, "", cpu=20)
    add(
        "caps: tvo timeline on 10,000 closures",
        ["timeline", str(ten_thousand), "--from", "2026-12-14T00:00", "--to", "2026-12-15T00:00"],
        {0},
        "",
        cpu=20,
    )
    too_many = folder / "closures-20001.yaml"
    too_many.write_text(
        head + "closures:\n" + "".join(_closure('between: "11:30-13:30"', ident=f"c{k}") for k in range(20_001))
    )
    add("caps: 20,001 closures", ["check", str(too_many)], BAD, "at most 20,000 closures", cpu=10)
    broken = folder / "broken-2mb.yaml"
    broken.write_text(
        head
        + "closures:\n"
        + "".join(_closure('between: "11:30-13:30"', ident=f"c{k}") for k in range(15_000))
        + "  - id: [\n"
    )
    add("caps: a 2 MB schedule broken at its end", ["check", str(broken)], BAD, "does not parse", cpu=10)
    bomb = folder / "alias-bomb-in-a-schedule.yaml"
    bomb.write_text(ALIAS_BOMB + "\n" + head + "closures: []\n")
    add("caps: an alias bomb beside a valid schedule", ["check", str(bomb)], BAD, "values", cpu=5)


#: CPU seconds a case may take: counted on the process's own clock (``ITIMER_PROF``), so a busy
#: machine, which slows the wall clock's view of a case, never fails one.
CPU_LIMIT_S = 30


class TooSlow(BaseException):
    """Raised by the CPU timer: a BaseException, so no ``except Exception`` (or ``OSError``, as
    ``TimeoutError`` would be) in the code under test can swallow it."""


def run_all(folder: Path, many: int, part: int = 0, parts: int = 1) -> None:
    """Run every ``parts``-th case from ``part`` on, in this one process, each under the CPU limit."""
    from tvo_core.cli.main import main

    resource.setrlimit(resource.RLIMIT_AS, (3 << 30, 3 << 30))

    def too_slow(signum: int, frame: object) -> None:
        raise TooSlow("took more CPU time than its limit")

    signal.signal(signal.SIGPROF, too_slow)
    for index, (name, argv, expected, phrase, cpu) in enumerate(cases(folder, many=many)):
        if index % parts != part:
            continue
        stdout, stderr = io.StringIO(), io.StringIO()
        t0 = time.process_time()
        escaped = None
        signal.setitimer(signal.ITIMER_PROF, cpu)
        try:
            with contextlib.redirect_stdout(stdout), contextlib.redirect_stderr(stderr):
                code = main(argv)
        except SystemExit as exc:  # argparse's own refusals
            code = exc.code if isinstance(exc.code, int) else 2
        except BaseException:  # noqa: BLE001 - the point is to catch what escapes
            code = None
            escaped = traceback.format_exc(limit=3)
        finally:
            signal.setitimer(signal.ITIMER_PROF, 0)
        print(
            json.dumps(
                {
                    "name": name,
                    "code": code,
                    "expected": sorted(expected),
                    "phrase": phrase,
                    "stderr": stderr.getvalue()[-400:],
                    "escaped": escaped,
                    "cpu_seconds": round(time.process_time() - t0, 2),
                }
            ),
            flush=True,
        )


if __name__ == "__main__":
    args = sys.argv[1:]
    run_all(Path(args[0]), int(args[1]) if len(args) > 1 else 2000, *(int(a) for a in args[2:4]))
