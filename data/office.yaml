# LasMap demo world (drawn by data/make-office): an office floor
# with seven rooms off a corridor, doors, furniture, pillars and
# a slanted wall. ROS map_server convention.
image: office.pgm
resolution: 0.05
origin: [0.0, 0.0, 0.0]
negate: 0
occupied_thresh: 0.65
free_thresh: 0.196
mode: trinary
