# The paper's lunch closure drawn as a polygon: a slanted band across the cafeteria passage,
# wall to wall, the way an operator would follow the crowd's edge. Vertices are map pixels
# (x right, y down); metres work too, e.g. ["23.8m", "4.3m"], read through the map's origin.
version: 1
timezone: Asia/Tokyo
map: ../maps/building.yaml

places:
  S: [499, 82]
  G: [760, 1255]

closures:
  - id: cafeteria
    label: Cafeteria passage, lunch crowd
    polygon: [[570, 1158], [590, 1158], [604, 1214], [584, 1214]]
    windows:
      - between: "11:30-13:30"
