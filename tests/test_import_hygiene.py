"""tvo_core must be usable with no terminal at all: importing it loads no UI library."""

import subprocess
import sys


def test_core_imports_no_ui():
    code = (
        "import sys, pkgutil, importlib, tvo_core\n"
        "for m in pkgutil.iter_modules(tvo_core.__path__):\n"
        "    importlib.import_module('tvo_core.' + m.name)\n"
        "bad = sorted(n for n in sys.modules if n.split('.')[0] in ('textual', 'rich', 'tvo_tui'))\n"
        "print(','.join(bad))\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "", f"tvo_core pulled in UI modules: {out.stdout}"


def test_core_reads_no_wall_clock():
    import pathlib
    import re

    import tvo_core

    pattern = re.compile(r"datetime\.now\(|time\.time\(\)|date\.today\(")
    offenders = [
        str(p) for p in pathlib.Path(tvo_core.__path__[0]).rglob("*.py") if pattern.search(p.read_text())
    ]
    assert offenders == []
