# A ring site for a robot that serves a fleet: the loop site's closed circuit of marks, driven
# anticlockwise, with stations A, B and C beside it and no junction (the loop's junction and spur,
# with its merge, are left out: the robot comes round again and again). The ring codes, mark
# geometry and docking layout are config/site.yaml's; edges are one-way mark paths ring to ring.
ring_code_tolerance_m: 0.02
# The site's map (VDA 5050 mapId) and each ring's centre on it: a fleet manager's node positions
# are checked against them (mmh serve). The robot never localises by them.
map_id: ring
marks:
  strip_length_m: 0.30
  strip_width_m: 0.05
  ring_inner_ratio: 0.5
stations:
  - {name: station_a, ring_outer_radius_m: 0.17, xy_m: [2.600, 0.000]}
  - {name: station_b, ring_outer_radius_m: 0.12, xy_m: [6.800, 4.000]}
  - {name: station_c, ring_outer_radius_m: 0.22, xy_m: [1.000, 7.000]}
edges:
  - {from: station_a, to: station_b, length_m: 7.857}
  - {from: station_b, to: station_c, length_m: 8.457}
  - {from: station_c, to: station_a, length_m: 15.514}
docking:
  ring_ahead_m: 1.00
  mark_xy_m: [0.15, -0.50]
  mark_size_m: [0.16, 0.10]
  pick_top_xyz_m: [0.15, -0.85, 1.30]
