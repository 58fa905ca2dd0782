# Slow instead of closed: the lunch passage of lunch.yaml at 0.3 m/s rather than shut, and the
# service corridor at 0.2 m/s while the morning deliveries come in. The robots still drive
# through; tvo plans the route of least time, and 'tvo serve' hands Nav2 a speed mask beside
# the keepout mask. Compare with lunch.yaml: tvo crowd schedules/slow-zones.yaml --closure cafeteria-slow
version: 1
timezone: Asia/Tokyo
map: ../maps/building.yaml

places:
  S: [499, 82]
  G: [760, 1255]
  n1: [152, 1187]
  n2: [760, 1187]
  n3: [1001, 1187]
  n4: [1001, 402]
  n5: [152, 402]

crowds:
  - id: lunch-crowd
    label: Students to and from the cafeteria
    between: [n1, n2]
    rate: 30
    windows:
      - between: "11:30-13:30"

closures:
  - id: cafeteria-slow
    label: Cafeteria passage, slow at lunch
    rect: [576, 1161, 596, 1214]
    limit: 0.3          # m/s, wherever the robot's body overlaps it
    windows:
      - between: "11:30-13:30"
  - id: deliveries
    label: Service corridor, morning deliveries
    rect: [430, 60, 560, 110]
    limit: 0.2
    windows:
      - between: "08:00-09:00"
        days: weekdays
