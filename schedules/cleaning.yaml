# The cleaning rota kept by the facilities team in their shared calendar (cleaning.ics, exported
# from Outlook; a URL such as https://calendar.example/rota.ics works too and `tvo serve` follows
# it): each occurrence of an event whose summary says "floor" closes the east corridor (n3-n4).
# The calendar's own exceptions (EXDATE, a moved occurrence, all-day waxing days) are honoured.
version: 1
timezone: Asia/Tokyo
map: ../maps/building.yaml

places:
  S: [499, 82]
  G: [760, 1255]
  n3: [1001, 1187]
  n4: [1001, 402]

closures:
  - id: east-corridor
    label: East corridor, cleaning rota
    rect: [976, 690, 1027, 706]
    windows:
      - ical: cleaning.ics
        match: floor           # words of an event's summary, or one of its categories
        except:
          holidays: JP         # the contractors do not come on public holidays
