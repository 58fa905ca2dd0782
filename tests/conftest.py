"""Test settings: hypothesis is derandomized on CI so a landing never depends on luck.

Locally it explores afresh on each run; TVO_FUZZ=N runs N examples per fuzzed property.
"""

import os

from hypothesis import settings

settings.register_profile("ci", derandomize=True, deadline=None)
if os.environ.get("CI"):
    settings.load_profile("ci")
