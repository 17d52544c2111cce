# The default car with a 0.6 x 0.3 m body from 0.15 m behind the rear axle to 0.45 m ahead
# of it, no acceleration limits: starts 1.1 m apart in a 2.5 m disc (bodies >= 0.1 m apart
# at any headings). docs/controller.md, "Bodies and brakes", has its figures.
/**:
  ros__parameters:
    footprint: "[[0.45, 0.15], [0.45, -0.15], [-0.15, -0.15], [-0.15, 0.15]]"
    init_radius: 2.5
    init_min_separation: 1.1
