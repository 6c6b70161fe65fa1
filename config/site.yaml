# The stations of the site. Each station's ring mark carries its code in its size: perception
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
