"""tvo_core: maps, closures on a schedule, planning and a simulated robot, with no UI.

Everything here takes the time as an argument and never reads the wall clock, so a ROS node,
a script or a test can drive it with any clock it likes.
"""

__version__ = "0.1.0"
