"""Test settings: hypothesis is derandomized on CI so a landing never depends on luck.

Locally it explores afresh on each run; TVO_FUZZ=N runs N examples per fuzzed property.
"""

import os

from hypothesis import settings

# Tests never read or fill the user's cache of decoded maps; the cache's own tests point it at
# a folder of their own. Set here, so processes the tests start inherit it too.
os.environ["TVO_CACHE_DIR"] = "off"

settings.register_profile("ci", derandomize=True, deadline=None)
if os.environ.get("CI"):
    settings.load_profile("ci")
