image: m.png
resolution: 0.1
origin:
  - -1.5
  - 2
  - 0
mode: raw
negate: 1
