# The paper's scenario with obstacles (a nav2 / map_server map): four round pillars of radius
# 0.5 m centred on the radius-5 circle at 45, 135, 225 and 315 degrees, and a 4 m wall,
# 0.2 m thick, from (-2, 6) to (2, 6), across robot 0's straight route from the start disc
# to its goal (0, 10). 480 x 480 cells of 5 cm from (-12, -12).
image: pillars.pgm
resolution: 0.05
origin: [-12.0, -12.0, 0.0]
occupied_thresh: 0.65
free_thresh: 0.196
negate: 0
mode: trinary
