# The stations of the site. Each station's ring mark carries its code in its size: perception
# measures the ring's outer radius on the floor, and the robot stops only at the ring of the
# station its task names. Codes must lie more than two tolerances apart.
ring_code_tolerance_m: 0.02
# The marks' geometry: perception accepts a blob as a mark only when its size on the floor fits,
# and the simulator draws a scenario's marks with it (a scenario that draws them otherwise is
# refused).
marks:
  strip_length_m: 0.30
  strip_width_m: 0.05
  ring_inner_ratio: 0.5   # inner radius / outer radius of a station's ring
stations:
  - {name: station_a, ring_outer_radius_m: 0.17}
  - {name: station_b, ring_outer_radius_m: 0.12}
  - {name: station_c, ring_outer_radius_m: 0.22}
# Every station lays out its positioning and docking marks alike (the paper's Fig. 5), relative to
# the designated pose of the base when docked (x along the station, the station on the right):
# the ring's centre on the base's centreline ring_ahead_m ahead of B, the positioning strip on the
# centreline at B, and the docking mark on the floor between the base and the station, where the
# look-down camera sees it. The docking mark is one orange rectangle, its long side along the
# station: its centroid fixes the base's position along and across the station, its long axis
# the base's angle, so one look-down image fixes all three. At 16 x 10 cm it is too short and too
# wide to pass for a strip, and it has no hole.
docking:
  ring_ahead_m: 1.00          # = the robot's front edge (0.40) + station_approach.stop_distance_m
  mark_xy_m: [0.15, -0.50]    # the docking mark's centre in B when docked
  mark_size_m: [0.16, 0.10]   # length along the station, width
  # The pick's top location: the camera here (in B, docked), looking down at where the workpiece
  # lies on the station's top (0.90 m), about 40 cm above it.
  pick_top_xyz_m: [0.15, -0.85, 1.30]
