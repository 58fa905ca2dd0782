# Experiment 2 of the paper: the engineering building of Hokkaido University.
# Students crowd the cafeteria passage (n1-n2) at lunch; close it from 11:30 to 13:30 daily
# so the robots go round by n4 and n3 instead.
version: 1
timezone: Asia/Tokyo
map: ../maps/building.yaml

places:            # named points, in map pixels [x, y]
  S: [499, 82]     # the robot's start: the east end of the service corridor
  G: [760, 1255]   # the goal: the room below n2
  n1: [152, 1187]
  n2: [760, 1187]
  n3: [1001, 1187]
  n4: [1001, 402]
  n5: [152, 402]

# People, for 'tvo crowd': the lunch crowd in the passage, and a few on the detour.
crowds:
  - id: lunch-crowd
    label: Students to and from the cafeteria
    between: [n1, n2]
    rate: 30           # people per minute, each way
    windows:
      - between: "11:30-13:30"
  - id: detour-walkers
    label: Staff on the east corridor
    between: [n3, n4]
    rate: 4
    windows:
      - between: "11:30-13:30"

closures:
  - id: cafeteria
    label: Cafeteria passage, lunch crowd
    rect: [576, 1161, 596, 1214]   # the paper's virtual obstacle, 20 x 53 pixels
    windows:
      - between: "11:30-13:30"
