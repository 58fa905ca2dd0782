"""Schedules: when closures apply (windows, cron, timelines) and the files that hold them."""
