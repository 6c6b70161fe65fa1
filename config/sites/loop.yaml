# A loop site: a closed circuit of marks, driven anticlockwise, with stations A, B and C beside it
# and one junction on its west side whose right branch is a spur past station D that merges with
# the loop again before A. Every station is reached from every other by driving on. The ring
# codes, mark geometry and docking layout are config/site.yaml's (D's ring is its own code);
# edges are one-way mark paths in the direction they are driven, ring to ring, with their lengths.
ring_code_tolerance_m: 0.02
# The site's map (VDA 5050 mapId) and each ring's centre on it (xy_m, optional): a fleet manager's
# node positions are checked against them (mmh serve). The robot never localises by them.
map_id: loop
marks:
  strip_length_m: 0.30
  strip_width_m: 0.05
  ring_inner_ratio: 0.5
stations:
  - {name: station_a, ring_outer_radius_m: 0.17, xy_m: [2.600, 0.000]}
  - {name: station_b, ring_outer_radius_m: 0.12, xy_m: [6.800, 4.000]}
  - {name: station_c, ring_outer_radius_m: 0.22, xy_m: [1.000, 7.000]}
  - {name: station_d, ring_outer_radius_m: 0.07, xy_m: [-3.507, 2.000]}
junctions:
  # The last mark before the split; its code apart from every station's.
  - {name: junction_1, ring_outer_radius_m: 0.27, xy_m: [-2.800, 5.600]}
branch_split_deg: 20
edges:
  - {from: station_a, to: station_b, length_m: 7.857}
  - {from: station_b, to: station_c, length_m: 8.457}
  - {from: station_c, to: junction_1, length_m: 4.857}
  - {from: junction_1, to: station_a, length_m: 10.657, turn: straight}
  - {from: junction_1, to: station_d, length_m: 3.893, turn: right}
  # Out of the spur, merging with the loop (a merge has no ring: the loop's marks lead on).
  - {from: station_d, to: station_a, length_m: 7.350, merge: true}
docking:
  ring_ahead_m: 1.00
  mark_xy_m: [0.15, -0.50]
  mark_size_m: [0.16, 0.10]
  pick_top_xyz_m: [0.15, -0.85, 1.30]
