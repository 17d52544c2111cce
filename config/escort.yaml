# An escort: the paper's 8 robots on a polygon of radius 5 m round a centre driving a closed
# loop (a 40 m square with corners of radius 20 m, 134 m) at 0.8 m/s, docking at their first
# slots before, and at the last (the start again) after. docs/controller.md, "Moving
# formations", has its figures.
/**:
  ros__parameters:
    formation_radius: 5.0
    formation_path: [0.0, 0.0, 40.0, 0.0, 40.0, 40.0, 0.0, 40.0, 0.0, 0.0]
    formation_speed: 0.8
    duration: 210.0
    settle_time: 2.0
