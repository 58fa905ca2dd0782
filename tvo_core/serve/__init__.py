"""``tvo serve``: the schedule applied to running robots, unattended (loop, hook, watch, HTTP)."""
