# Experiment 1 of the paper: the lab. A virtual obstacle closes the short way up the left
# corridor for 20 minutes from t = 0 (here 09:00); the robot leaves at t = 5 min.
version: 1
timezone: Asia/Tokyo
map: ../maps/lab.yaml

places:
  S: [64, 435]        # the robot's start (the paper's green mark)
  G: [66, 240]        # the goal (blue)
  left: [45, 336]     # the short way, up the left corridor
  right: [397, 336]   # the long way round, up the right corridor

closures:
  - id: left-corridor
    label: Left corridor, transient obstacle
    rect: [15, 328, 75, 345]       # the paper's 60 x 17 box
    windows:
      - start: 2026-12-14T09:00
        duration: 20m
