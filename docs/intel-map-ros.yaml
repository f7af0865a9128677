image: intel-map-ros.pgm
mode: trinary
resolution: 0.05
origin: [-14.1, -25.65, 0]
negate: 0
occupied_thresh: 0.65
free_thresh: 0.196
