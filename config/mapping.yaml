# The obstacle map (mapping module): obstacle feet and the free floor seen between, in the
# odometry frame O, as an OctoMap layer on the floor, a PCL cloud of the feet and a 2D slice.
obstacle_map:
  frame_id: odom          # the frame named in the dumps (.bt, .pcd, map.yaml)
  resolution_m: 0.05      # OctoMap leaf size
  prob_hit: 0.7           # sensor model: a foot in the cell
  prob_miss: 0.4          # the cell's floor seen free
  clamping: [0.1192, 0.971]
  cloud_voxel_m: 0.02     # the feet cloud keeps one point per voxel
  slice_z_m: [0.0, 0.5]   # height band of the 2D slice
