"""``tvo serve``: keep the robots' keepout mask in step with the schedule, for days on end."""

from __future__ import annotations

import argparse
import json
import math
import os
import signal
import sys
from pathlib import Path

from ...errors import UsageError
from ...maps.mapio import load_map
from ...maps.nav2_rules import in_force
from ...schedules.checking import declared, load_schedule
from ...schedules.timeparse import iso, parse_when
from ...serve.audit import LOG_KEEP, MAX_LOG_BYTES
from ...serve.feeds import FEED_INTERVAL_S, FEEDS_FOLDER, calendar_files, kept_or_read
from ...serve.http import serve_http
from ...serve.service import MAX_BACKOFF_S, Applied, Clock, ServeOptions, Service
from ...serve.watch import Watcher
from ..clocks import ScaledClock, WallClock
from ..options import add_grow, add_json, add_nav2, grow_metres
from ..output import EXIT_OK, Outcome

#: The fastest simulated clock (a year in under a minute) and the longest a hook may run (a day):
#: beyond them the arithmetic of waiting overflows, and no trial or hook needs more.
MAX_CLOCK_SPEED = 1e6
LOOPBACK = ("127.0.0.1", "localhost", "::1")
MAX_HOOK_TIMEOUT_S = 86_400.0
MAX_EDIT_SETTLE_S = 3600.0


def register(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    serve = sub.add_parser(
        "serve",
        help="apply the schedule to running robots: publish the keepout mask at every change and run a hook",
    )
    serve.add_argument("schedule", metavar="SCHEDULE")
    serve.add_argument("--map", metavar="MAP.yaml", help="the map (default: the schedule's own)")
    serve.add_argument("--out", required=True, metavar="DIR", help="where keepout.yaml, state.json and the log go")
    serve.add_argument("--effective", action="store_true", help="also publish effective.yaml, the merged map")
    serve.add_argument(
        "--hook", metavar="EXECUTABLE", help="run after each change (no shell; TVO_* in its environment)"
    )
    serve.add_argument("--hook-timeout", type=float, default=30.0, metavar="S", help="seconds (default 30)")
    serve.add_argument(
        "--hook-retry",
        type=float,
        default=2.0,
        metavar="S",
        help="a failed hook is retried after S seconds, then twice as long each time (default 2)",
    )
    serve.add_argument(
        "--edit-settle",
        type=float,
        default=1.0,
        metavar="S",
        help="apply an edited schedule once it has stayed the same for S seconds (default 1)",
    )
    serve.add_argument(
        "--feed-interval",
        type=float,
        default=FEED_INTERVAL_S,
        metavar="S",
        help="read calendar feeds (ical: https://...) again every S seconds (default 900)",
    )
    serve.add_argument(
        "--log-max-bytes",
        type=int,
        default=MAX_LOG_BYTES,
        metavar="N",
        help=f"rotate applied.jsonl at N bytes, keeping the last {LOG_KEEP} (default 16 MiB)",
    )
    serve.add_argument("--http", metavar="HOST:PORT", help="serve read-only JSON: /state, /healthz, /timeline")
    serve.add_argument("--clock-start", metavar="ISO", help="run a simulated clock from this instant (trials, tests)")
    serve.add_argument("--clock-speed", type=float, default=1.0, metavar="X", help="simulated clock speed (default 1)")
    serve.add_argument("--until", metavar="ISO", help="stop cleanly when the clock reaches this instant")
    add_grow(serve)
    add_nav2(serve)
    add_json(serve)
    serve.set_defaults(run=run, long_running=True)


def parse_address(text: str) -> tuple[str, int]:
    """``HOST:PORT``, ``:PORT`` or ``PORT``; the host defaults to loopback."""
    host, _, port = text.rpartition(":")
    host = host.strip("[]") or "127.0.0.1"
    if not port.isdigit() or not 0 < int(port) < 65536:
        raise UsageError(f"--http {text!r}: expected HOST:PORT with a port from 1 to 65535 (e.g. 127.0.0.1:8765)")
    return host, int(port)


def _check_out(out: Path) -> None:
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise UsageError(f"--out {out}: cannot create the folder: {exc.strerror or exc}") from None
    if not out.is_dir() or not os.access(out, os.W_OK | os.X_OK):
        raise UsageError(f"--out {out}: not a writable folder")


def _check_hook(hook: Path) -> None:
    if not hook.is_file():
        raise UsageError(f"--hook {hook}: no such file")
    if not os.access(hook, os.X_OK):
        raise UsageError(f"--hook {hook}: not executable (chmod +x it; it is run without a shell)")


def run(args: argparse.Namespace) -> Outcome:
    schedule_path = Path(args.schedule)
    # The usual clean errors, with lines, before anything runs: checked against its map when it
    # names one (corners in metres need it), as the service will check it.
    said = declared(schedule_path)
    map_path = args.map or said.map_path
    grid = load_map(str(map_path), rules=in_force(args.nav2, said.nav2)) if map_path is not None else None
    calendars = kept_or_read(Path(args.out) / FEEDS_FOLDER)  # offline with a kept copy, as the service
    schedule = load_schedule(schedule_path, grid=grid, parsed=said.parsed, calendars=calendars)
    tz, now = schedule.tz, args.now
    if not (math.isfinite(args.clock_speed) and 0 < args.clock_speed <= MAX_CLOCK_SPEED):
        raise UsageError(
            f"--clock-speed must be a number above 0 and at most {MAX_CLOCK_SPEED:g}, got {args.clock_speed}"
        )
    for flag, value, low, high in (
        ("--hook-timeout", args.hook_timeout, 0.01, MAX_HOOK_TIMEOUT_S),
        ("--hook-retry", args.hook_retry, 0.01, MAX_BACKOFF_S),
        ("--edit-settle", args.edit_settle, 0.0, MAX_EDIT_SETTLE_S),
    ):
        if not (math.isfinite(value) and low <= value <= high):
            raise UsageError(f"{flag} must be from {low:g} to {high:g} seconds, got {value}")
    if not 1024 <= args.log_max_bytes <= 1 << 40:
        raise UsageError(f"--log-max-bytes must be from 1024 to {1 << 40}, got {args.log_max_bytes}")
    reference = now or WallClock().now()
    clock: Clock = (
        ScaledClock(parse_when(args.clock_start, tz, reference), args.clock_speed) if args.clock_start else WallClock()
    )
    until = parse_when(args.until, tz, clock.now()) if args.until else None
    if until is not None and until <= clock.now():
        raise UsageError(
            f"--until {args.until} is not after the clock's start ({iso(clock.now(), tz)}): nothing to serve"
        )
    out = Path(args.out)
    _check_out(out)
    hook = Path(args.hook).absolute() if args.hook else None  # ./hook.sh stays that file, whatever PATH says
    if hook is not None:
        _check_hook(hook)
    address = parse_address(args.http) if args.http else None
    if address is not None and address[0] not in LOOPBACK:
        print(
            f"tvo serve: --http on {address[0]}: anyone who can reach it can read the state and timeline",
            file=sys.stderr,
        )
    options = ServeOptions(
        schedule_path,
        out,
        Path(args.map) if args.map else None,
        args.effective,
        hook,
        args.hook_timeout,
        until,
        args.hook_retry,
        args.nav2,
        grow_metres(args.grow),
        args.edit_settle,
        args.log_max_bytes,
        args.feed_interval,
    )

    def log(text: str) -> None:
        print(f"tvo serve: {text}", file=sys.stderr, flush=True)

    def announce(applied: Applied) -> None:
        hook_text = ""
        if applied.hook is not None:
            h = applied.hook
            hook_text = f"; hook {'timed out' if h.timed_out else f'exit {h.exit}'} in {h.seconds:.2f} s"
        if args.json:
            print(
                json.dumps(
                    {
                        "at": iso(applied.at, tz),
                        "active": list(applied.active),
                        "reason": applied.reason,
                        "hook": applied.hook.as_json() if applied.hook else None,
                    }
                ),
                flush=True,
            )
        else:
            closed = ", ".join(applied.active) or "nothing"
            print(f"{iso(applied.at, tz)}  {applied.reason:<8} closed: {closed}{hook_text}", flush=True)

    service = Service(options, clock, log=log, on_apply=announce)
    watcher = Watcher(schedule_path, service.wake, lambda: calendar_files(service.loaded.schedule))
    watcher.start()  # before the first application, so an edit made meanwhile is not missed
    for sig in (signal.SIGTERM, signal.SIGINT):
        signal.signal(sig, lambda *_: service.stop())
    # Listen before the first application, so a port in use fails before anything is applied;
    # /healthz answers 503 until a state has been applied.
    server = serve_http(service, address) if address is not None else None
    where = f"; read-only JSON at http://{address[0]}:{address[1]}/state" if address else ""
    log(f"applying {schedule_path} to {out}{where}")
    try:
        service.run()
    finally:
        if server is not None:
            server.shutdown()
    log("stopped")
    return Outcome(code=EXIT_OK)
