# A convoy: 6 cars in a line 3 m apart along the tangent, driving an S-curve of two opposite
# arcs of radius 15 m (59 m) at 1 m/s after docking at their first slots, then docking at
# the last. docs/controller.md, "Moving formations", has its figures.
/**:
  ros__parameters:
    num_robots: 6
    formation: line
    formation_spacing: 3.0
    formation_path: [0.0, 0.0, 21.64, 0.0, 28.47, 20.54, 50.11, 20.54]
    formation_speed: 1.0
    duration: 120.0
    settle_time: 2.0
