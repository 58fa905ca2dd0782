"""tvo_core must be usable with no terminal at all: importing it loads no UI library, and it
never reads the wall clock (the time is passed in)."""

import pathlib
import re
import subprocess
import sys

import pytest

import tvo_core

CORE = pathlib.Path(tvo_core.__path__[0])


def test_core_imports_no_ui():
    code = (
        "import sys, pkgutil, importlib, tvo_core\n"
        "for m in pkgutil.walk_packages(tvo_core.__path__, 'tvo_core.'):\n"
        "    importlib.import_module(m.name)\n"
        "bad = sorted(n for n in sys.modules if n.split('.')[0] in ('textual', 'rich', 'tvo_tui'))\n"
        "print(len([n for n in sys.modules if n.startswith('tvo_core')]), ','.join(bad))\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    count, bad = out.stdout.split(" ", 1)
    assert int(count) >= 30, "walk_packages did not reach the subpackages"
    assert bad.strip() == "", f"tvo_core pulled in UI modules: {bad}"


def test_the_console_and_the_light_commands_load_no_numba():
    """numba's import and kernel load cost about half a second: the console loads them in a
    worker while its first frame is drawn, and commands that plan nothing never do."""
    code = (
        "import sys, tvo_tui.app, tvo_core.cli.main\n"
        "from tvo_core.cli.main import main\n"
        "main(['check', sys.argv[1]])\n"
        "print(sorted(n for n in sys.modules if n.split('.')[0] in ('numba', 'llvmlite')))\n"
    )
    from tvo_core.data import SCHEDULES

    out = subprocess.run(
        [sys.executable, "-c", code, str(SCHEDULES / "lunch.yaml")], capture_output=True, text=True, check=True
    )
    assert out.stdout.strip().splitlines()[-1] == "[]"


@pytest.mark.parametrize(
    "command, shown",
    [
        (
            [
                "plan",
                "{map}",
                "--schedule",
                "{schedule}",
                "--start",
                "S",
                "--goal",
                "G",
                "--at",
                "12:00",
                "--radius",
                "0",
            ],
            "2451",
        ),
        (["impact", "{schedule}", "--from", "11:00", "--to", "14:00", "--radius", "0"], "S to G +20.3 %"),
    ],
)
def test_plans_and_site_impact_in_a_fresh_process_load_no_numba_when_the_install_compiled_them(command, shown):
    from tvo_core.data import MAPS, SCHEDULES
    from tvo_core.planning import _compiled

    if _compiled.load() is None:
        pytest.skip("the install did not compile the kernels ahead of time")
    files = {"map": str(MAPS / "building.yaml"), "schedule": str(SCHEDULES / "lunch.yaml")}
    code = (
        "import sys\nfrom tvo_core.cli.main import main\nmain(sys.argv[1:])\n"
        "print(sorted(n for n in sys.modules if n.split('.')[0] in ('numba', 'llvmlite')))\n"
    )
    argv = [word.format(**files) for word in command]
    out = subprocess.run([sys.executable, "-c", code, *argv], capture_output=True, text=True, check=True)
    assert shown in out.stdout and out.stdout.strip().splitlines()[-1] == "[]"


#: Reading a clock to tell the time is forbidden in the core; timing how long work takes is not.
WALL_CLOCK = re.compile(r"datetime\.now\(|datetime\.utcnow\(|time\.time\(\)|date\.today\(|time\.localtime\(")
ALLOWED_TIMERS = re.compile(r"time\.perf_counter\(|time\.monotonic\(")


#: The command line's edge: the clocks handed to long-running commands (``tvo serve``).
CLOCK_EDGE = {"cli/clocks.py"}


def test_core_reads_no_wall_clock():
    readers = {str(p.relative_to(CORE)) for p in CORE.rglob("*.py") if WALL_CLOCK.search(p.read_text())}
    assert readers == CLOCK_EDGE


def test_only_duration_timers_are_used():
    """Every use of the ``time`` module in the core is a duration timer, listed explicitly."""
    uses = re.compile(r"\btime\.(\w+)\(")
    found = {
        (str(p.relative_to(CORE)), name)
        for p in CORE.rglob("*.py")
        for name in uses.findall(p.read_text())
        if name not in ("perf_counter", "monotonic", "sleep")
    }
    assert found == set()
