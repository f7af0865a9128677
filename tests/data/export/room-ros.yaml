image: room.pgm
mode: trinary
resolution: 0.05
origin: [-4.55, -3.05, 0]
negate: 0
occupied_thresh: 0.65
free_thresh: 0.196
