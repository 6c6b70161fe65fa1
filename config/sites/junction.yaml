# A site with a junction: the marks run past station A to a junction's ring, where they branch
# straight on to station B and right (a 45 deg corner) to station C. The ring codes, mark
# geometry and docking layout are config/site.yaml's; this file adds the junction and the site
# graph. Edges are one-way mark paths in the direction they are driven, with their lengths; the
# edges that leave a junction name the branch they take there (left / straight / right, seen in
# the direction of travel), and the robot takes the branch its shortest route names.
ring_code_tolerance_m: 0.02
marks:
  strip_length_m: 0.30
  strip_width_m: 0.05
  ring_inner_ratio: 0.5
stations:
  - {name: station_a, ring_outer_radius_m: 0.17}
  - {name: station_b, ring_outer_radius_m: 0.12}
  - {name: station_c, ring_outer_radius_m: 0.22}
junctions:
  # Laid on the way in as the last mark before the split (a strip between would start a branch
  # of its own); its code apart from every station's.
  - {name: junction_1, ring_outer_radius_m: 0.27}
# A branch's strips are told apart by their direction against the way in: within this of it
# they go straight on, else left or right.
branch_split_deg: 20
edges:
  - {from: station_a, to: junction_1, length_m: 1.30}
  - {from: junction_1, to: station_b, length_m: 4.50, turn: straight}
  - {from: junction_1, to: station_c, length_m: 4.65, turn: right}
docking:
  ring_ahead_m: 1.00
  mark_xy_m: [0.15, -0.50]
  mark_size_m: [0.16, 0.10]
  pick_top_xyz_m: [0.15, -0.85, 1.30]
