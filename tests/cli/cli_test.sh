#!/usr/bin/env bash
# The mmh command's contract: exit 0 success, 1 mission failed, 2 bad input with one clear line.
# Usage: cli_test.sh MMH_BINARY SOURCE_DIR
set -u
MMH=$1
SRC=$2
TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT
pass=0
fail=0

expect() {  # expect NAME CODE PATTERN -- command...
  local name=$1 code=$2 pattern=$3
  shift 4
  local out rc
  out=$("$@" 2>&1)
  rc=$?
  if [ "$rc" -ne "$code" ]; then
    echo "FAIL $name: exit $rc, expected $code; output: $out"
    fail=$((fail + 1))
  elif [ -n "$pattern" ] && ! grep -qE "$pattern" <<<"$out"; then
    echo "FAIL $name: output does not match /$pattern/: $out"
    fail=$((fail + 1))
  else
    echo "ok   $name"
    pass=$((pass + 1))
  fi
}

cp -r "$SRC/config" "$TMP/config"
S="$TMP/config/scenarios"

expect help 0 "run" -- "$MMH" --help
expect run_help 0 "scenario" -- "$MMH" run --help
expect perceive_help 0 "camera" -- "$MMH" perceive --help
expect no_subcommand 2 "" -- "$MMH"
expect missing_scenario 2 "nope.yaml: cannot open file" -- "$MMH" run "$TMP/nope.yaml" --out "$TMP/o"

printf 'name: x\nworld: [1, 2\n' >"$S/malformed.yaml"
expect malformed_yaml 2 "malformed.yaml:[0-9]+: invalid YAML" -- "$MMH" run "$S/malformed.yaml" --out "$TMP/o"

sed 's/^seed: 1/seed: 1\nsede: 2/' "$S/straight.yaml" >"$S/unknown_key.yaml"
expect unknown_key 2 "unknown_key.yaml:[0-9]+: sede: unknown key" -- "$MMH" run "$S/unknown_key.yaml" --out "$TMP/o"

sed 's/max_time_s: 90/max_time_s: ninety/' "$S/straight.yaml" >"$S/wrong_type.yaml"
expect wrong_type 2 "wrong_type.yaml:[0-9]+: task.max_time_s: expected a number" -- "$MMH" run "$S/wrong_type.yaml" --out "$TMP/o"

sed 's/v_max_mps: 0.40 /v_max_mps: 40.0 /' "$TMP/config/navigation.yaml" >"$TMP/config/nav_bad.yaml"
sed 's#navigation_file: ../navigation.yaml#navigation_file: ../nav_bad.yaml#' "$S/straight.yaml" >"$S/bad_nav.yaml"
expect out_of_range 2 "nav_bad.yaml:[0-9]+: path_following.v_max_mps: must be in" -- "$MMH" run "$S/bad_nav.yaml" --out "$TMP/o"
sed 's/dither_roll_deg: \[3.0, 9.0\]/dither_roll_deg: [9.0, 3.0]/' "$TMP/config/manipulation.yaml" >"$TMP/config/manip_bad.yaml"
sed 's#manipulation_file: ../manipulation_ibvs.yaml#manipulation_file: ../manip_bad.yaml#' "$S/pick_workpiece_ibvs.yaml" >"$S/bad_manip.yaml"
expect dither_range 2 "manip_bad.yaml:[0-9]+: pick.dither_roll_deg: needs \[min, max\] with min <= max" -- "$MMH" run "$S/bad_manip.yaml" --out "$TMP/o"

sed 's/  width_m: 0.60/  width_m: 0.30/' "$TMP/config/robot.yaml" >"$TMP/config/robot_narrow.yaml"
sed 's#^seed: 1#seed: 1\nrobot_file: ../robot_narrow.yaml#; /^robot_file: ..\/robot.yaml/d' "$S/straight.yaml" >"$S/narrow.yaml"
expect gaze_off_the_base 2 "navigation.yaml: gaze.max_yaw_deg: gaze: at -40.0 deg the camera or flange leaves the base's footprint" -- "$MMH" run "$S/narrow.yaml" --out "$TMP/o"
sed 's/^  enabled: true/  enabled: false/' "$TMP/config/navigation.yaml" >"$TMP/config/nav_fixed.yaml"
sed 's#^seed: 1#seed: 1\nnavigation_file: ../nav_fixed.yaml#; /^navigation_file: ..\/navigation.yaml/d' "$S/narrow.yaml" >"$S/narrow_fixed.yaml"
expect narrow_with_a_fixed_camera 0 "SUCCESS" -- "$MMH" run "$S/narrow_fixed.yaml" --quiet --out "$TMP/o_narrow"
expect missing_navigation_file 2 "navigation: File does not exist: .*nope.yaml" -- "$MMH" run "$S/straight.yaml" --navigation "$TMP/nope.yaml" --out "$TMP/o"

# The plant: a missing plant file and a misspelt plant key are input errors naming them.
sed 's#^plant_file: ../plant.yaml#plant_file: ../nope_plant.yaml#' "$S/turn90.yaml" >"$S/bad_plant_file.yaml"
expect plant_file_missing 2 "nope_plant.yaml: cannot open file" -- "$MMH" run "$S/bad_plant_file.yaml" --out "$TMP/o_plant"
sed 's/^    backlash_deg: 0.02/    backlash_dg: 0.02/' "$S/turn90.yaml" >"$S/bad_plant_key.yaml"
expect plant_key_unknown 2 "bad_plant_key.yaml:[0-9]+: plant.arm.backlash_dg: unknown key" -- "$MMH" run "$S/bad_plant_key.yaml" --out "$TMP/o_plant"
sed 's/^    deadband_mps: 0.002/    deadband_mps: 2.0/' "$S/turn90.yaml" >"$S/bad_plant_value.yaml"
expect plant_value_out_of_range 2 "bad_plant_value.yaml:[0-9]+: plant.base.deadband_mps: must be in" -- "$MMH" run "$S/bad_plant_value.yaml" --out "$TMP/o_plant"
[ ! -e "$TMP/o_plant" ] && echo "ok   plant_bad_input_writes_nothing" && pass=$((pass + 1)) || { echo "FAIL plant_bad_input_writes_nothing"; fail=$((fail + 1)); }

# Docking: a station whose docking mark or pose is missing or disagrees with site.yaml's layout.
sed '/        mark: {xy: \[6.55, -0.50\]/d' "$S/dock_straight.yaml" >"$S/dock_no_mark.yaml"
expect dock_mark_missing 2 "dock_no_mark.yaml:[0-9]+: world.stations\[0\].dock.mark: missing required key" -- "$MMH" run "$S/dock_no_mark.yaml" --out "$TMP/o_dock"
sed 's/mark: {xy: \[6.55, -0.50\]/mark: {xy: [6.55, -0.53]/' "$S/dock_straight.yaml" >"$S/dock_bad_mark.yaml"
expect dock_mark_inconsistent 2 "dock_bad_mark.yaml:[0-9]+: world.stations\[0\].dock.mark: lies at .* docking.mark_xy_m" -- "$MMH" run "$S/dock_bad_mark.yaml" --out "$TMP/o_dock"
sed 's/pose: {xy: \[6.40, 0.00\], yaw_deg: 0.0}/pose: {xy: [6.40, 0.00], yaw_deg: 5.0}/' "$S/dock_straight.yaml" >"$S/dock_bad_pose.yaml"
expect dock_pose_inconsistent 2 "dock_bad_pose.yaml:[0-9]+: world.stations\[0\].dock" -- "$MMH" run "$S/dock_bad_pose.yaml" --out "$TMP/o_dock"
[ ! -e "$TMP/o_dock" ] && echo "ok   dock_bad_input_writes_nothing" && pass=$((pass + 1)) || { echo "FAIL dock_bad_input_writes_nothing"; fail=$((fail + 1)); }

# The shipped URDF passes urdfdom's own check.
expect check_urdf 0 "Successfully Parsed XML" -- check_urdf "$SRC/config/robot.urdf"

# The version and the commit; a word that is no subcommand names the ones there are.
expect version 0 "^mmh [0-9]+\.[0-9]+\.[0-9]+ \(commit [0-9a-f]+(-dirty)?\), config " -- "$MMH" --version
expect unknown_subcommand 2 "unknown subcommand 'frob'; the subcommands are: run, campaign, .*teach" -- "$MMH" frob

# Teaching: a view is taught from a scenario with a workpiece; a pick without one is refused.
expect teach 0 "taught the pick view of 'pick_workpiece'" -- "$MMH" teach "$S/pick_workpiece.yaml" --out "$TMP/reference.yaml"
grep -q "^version: 1" "$TMP/reference.yaml" && echo "ok   teach_writes_reference" && pass=$((pass + 1)) || { echo "FAIL teach_writes_reference"; fail=$((fail + 1)); }
sed '/^  workpieces:/,$d' "$S/pick_workpiece.yaml" >"$S/pick_nothing.yaml"
expect pick_without_workpiece 2 "pick_nothing.yaml:[0-9]+: task.pick: the world has no workpieces" -- "$MMH" teach "$S/pick_nothing.yaml" --out "$TMP/r2.yaml"
[ ! -e "$TMP/r2.yaml" ] && echo "ok   teach_bad_input_writes_nothing" && pass=$((pass + 1)) || { echo "FAIL teach_bad_input_writes_nothing"; fail=$((fail + 1)); }
# A job's views: the deck's, and the place station's (the first job's place by default).
sed 's/top_color_rgb: \[40, 80, 200\]/top_color_rgb: [40, 190, 60]/' "$S/pick_workpiece.yaml" >"$S/pick_green.yaml"
expect teach_face_of_another_colour 2 "pick_green.yaml: teach: no quadrangle of pick.face_color's colour \(hue .*\) is seen at the target location: is the workpiece's face of another colour" -- "$MMH" teach "$S/pick_green.yaml" --out "$TMP/green.yaml"
expect teach_deck 0 "taught the deck view of 'transfer_line'" -- "$MMH" teach "$S/transfer_line.yaml" --view deck --out "$TMP/deck.yaml"
expect teach_place 0 "taught the place view of 'transfer_line' at station_c" -- "$MMH" teach "$S/transfer_line.yaml" --view place --out "$TMP/place_c.yaml"
grep -q "^version: 1" "$TMP/deck.yaml" && grep -q "^version: 1" "$TMP/place_c.yaml" && echo "ok   teach_views_written" && pass=$((pass + 1)) || { echo "FAIL teach_views_written"; fail=$((fail + 1)); }
expect teach_place_no_fixture 2 "transfer_line.yaml: teach: the station 'station_a' has no fixture" -- "$MMH" teach "$S/transfer_line.yaml" --view place --station station_a --out "$TMP/place_a.yaml"
expect teach_bad_view 2 "view" -- "$MMH" teach "$S/transfer_line.yaml" --view shelf --out "$TMP/shelf.yaml"
expect teach_dock 0 "taught the docking's offset at 'station_b'" -- "$MMH" teach "$S/dock_straight.yaml" --view dock --out "$TMP/dock_offset.yaml"
grep -q "^offset_B_m: \[" "$TMP/dock_offset.yaml" && echo "ok   teach_dock_written" && pass=$((pass + 1)) || { echo "FAIL teach_dock_written"; fail=$((fail + 1)); }
expect teach_dock_no_dock 2 "teach: the station 'station_a' has no dock pose" -- "$MMH" teach "$S/dock_straight.yaml" --view dock --station station_a --out "$TMP/dock_a.yaml"
[ ! -e "$TMP/dock_a.yaml" ] && echo "ok   teach_dock_bad_input_writes_nothing" && pass=$((pass + 1)) || { echo "FAIL teach_dock_bad_input_writes_nothing"; fail=$((fail + 1)); }
[ ! -e "$TMP/place_a.yaml" ] && [ ! -e "$TMP/shelf.yaml" ] && echo "ok   teach_views_bad_input_writes_nothing" && pass=$((pass + 1)) || { echo "FAIL teach_views_bad_input_writes_nothing"; fail=$((fail + 1)); }
# A task naming a taught view for a station no job places at.
sed 's#^  max_time_s: 400#  max_time_s: 400\n  taught_views: {place: {station_b: '"$TMP"'/place_c.yaml}}#' "$S/transfer_line.yaml" >"$S/views_wrong_station.yaml"
expect taught_view_wrong_station 2 "views_wrong_station.yaml:[0-9]+: task.taught_views.place.station_b: no job places at 'station_b'" -- "$MMH" run "$S/views_wrong_station.yaml" --out "$TMP/vw"

sed 's/goal_station: station_b/goal_station: station_z/' "$S/straight.yaml" >"$S/bad_goal.yaml"
expect bad_goal 2 "straight.yaml|bad_goal.yaml:[0-9]+: task.goal_station: no station 'station_z' in the site" -- "$MMH" run "$S/bad_goal.yaml" --out "$TMP/o"
[ ! -e "$TMP/o/summary.json" ] && { echo "ok   no_output_on_bad_input"; pass=$((pass + 1)); } || { echo "FAIL no_output_on_bad_input"; fail=$((fail + 1)); }

sed 's/ring_outer_radius_m: 0.17/ring_outer_radius_m: 0.13/' "$TMP/config/site.yaml" >"$TMP/config/site_bad.yaml"
sed 's#^seed: 1#seed: 1\nsite_file: ../site_bad.yaml#' "$S/straight.yaml" >"$S/bad_site.yaml"
expect ambiguous_codes 2 "site_bad.yaml:[0-9]+: stations: rings of 'station_a' and 'station_b' are too close" -- "$MMH" run "$S/bad_site.yaml" --out "$TMP/o"
# The site graph: an edge to a node the site does not have; a leg the graph has no route for.
sed 's/to: station_c, length_m: 4.65/to: station_q, length_m: 4.65/' "$TMP/config/sites/junction.yaml" >"$TMP/config/sites/junction_bad.yaml"
sed 's#^site_file: ../sites/junction.yaml#site_file: ../sites/junction_bad.yaml#' "$S/transfer_junction.yaml" >"$S/bad_graph.yaml"
expect unknown_edge_node 2 "junction_bad.yaml:[0-9]+: edges: edge junction_1 -> station_q: no node 'station_q'" -- "$MMH" run "$S/bad_graph.yaml" --out "$TMP/o_graph"
sed 's/start_before: station_a/start_before: station_b/' "$S/transfer_junction.yaml" >"$S/no_route.yaml"
expect no_route 2 "no_route.yaml:[0-9]+: task.jobs: jobs\[0\]: no route from 'station_b' to 'station_a' in the site graph" -- "$MMH" run "$S/no_route.yaml" --out "$TMP/o_route"
[ ! -e "$TMP/o_graph" ] && [ ! -e "$TMP/o_route" ] && echo "ok   no_output_on_graph_errors" && pass=$((pass + 1)) || { echo "FAIL no_output_on_graph_errors"; fail=$((fail + 1)); }

sed 's/length_m: 0.30, width_m: 0.05}/length_m: 0.40, width_m: 0.05}/' "$S/straight.yaml" >"$S/long_strips.yaml"
expect strip_size_mismatch 2 "long_strips.yaml:[0-9]+: world.marks: a strip of 0.400000 x 0.050000 m, but .*site.yaml \(marks.strip_length_m, strip_width_m\) says 0.300000 x 0.050000 m" -- "$MMH" run "$S/long_strips.yaml" --out "$TMP/o"

# No strip marks to follow: the robot searches, gives up, and the command says the mission failed.
grep -v "type: strip" "$S/straight.yaml" >"$S/no_marks.yaml"
expect mission_failed 1 "FAILED \(lost\)" -- "$MMH" run "$S/no_marks.yaml" --out "$TMP/lost" --quiet
if grep -q '"success": false' "$TMP/lost/summary.json"; then echo "ok   failed_summary"; pass=$((pass + 1)); else echo "FAIL failed_summary"; fail=$((fail + 1)); fi

# A campaign: the failed runs' reports are kept, each with the command that re-runs it.
sed 's/max_time_s: 90/max_time_s: 2/' "$S/straight.yaml" >"$S/too_short.yaml"  # fails quickly: timeout
expect campaign_failed 1 "0/2" -- "$MMH" campaign "$S/too_short.yaml" --seeds 2 --jobs 2 --out "$TMP/camp"
if [ -s "$TMP/camp/campaign.json" ] && grep -q '"success": false' "$TMP/camp/campaign.json" &&
  [ -s "$TMP/camp/failed/straight_seed1/summary.json" ] &&
  grep -q -- "--seed 2 --varied --out out/rerun/straight_seed2\` (report kept in failed/straight_seed2)" "$TMP/camp/campaign.md" &&
  grep -q '"wall_time_s"' "$TMP/camp/timing.json" && ! grep -q '"wall_time_s"' "$TMP/camp/campaign.json" &&
  grep -q '"missions_per_cpu_hour"' "$TMP/camp/timing.json" && ! grep -q '"cpu_time_s"' "$TMP/camp/campaign.json" &&
  [ -s "$TMP/camp/campaign.png" ] && grep -q '"stop_m": 0.05' "$TMP/camp/campaign.json"; then
  echo "ok   campaign_failed_reports"; pass=$((pass + 1))
else
  echo "FAIL campaign_failed_reports"; fail=$((fail + 1))
fi
# Sharded over GNU parallel (4 shards), then merged: the same campaign.json, campaign.md and
# campaign.png, byte for byte, as the campaign run in one piece; the shards' CPU time summed.
"$MMH" campaign "$S/too_short.yaml" --seeds 6 --jobs 2 --out "$TMP/whole" >/dev/null 2>&1 || true
parallel --will-cite -j 2 "$MMH" campaign "$S/too_short.yaml" --seeds 6 --jobs 2 --shard {}/4 \
  --out "$TMP/shard{}" ::: 0 1 2 3 >/dev/null 2>&1 || true
expect campaign_merge 1 "0/6" -- "$MMH" campaign merge "$TMP/shard0" "$TMP/shard1" "$TMP/shard2" "$TMP/shard3" --out "$TMP/merged"
if cmp -s "$TMP/whole/campaign.json" "$TMP/merged/campaign.json" &&
  cmp -s "$TMP/whole/campaign.md" "$TMP/merged/campaign.md" &&
  cmp -s "$TMP/whole/campaign.png" "$TMP/merged/campaign.png" &&
  grep -q '"missions": 6' "$TMP/merged/timing.json" &&
  [ -s "$TMP/merged/failed/straight_seed6/summary.json" ] && grep -q '"count": 4' "$TMP/shard1/campaign.json"; then
  echo "ok   campaign_shards_merge_byte_for_byte"; pass=$((pass + 1))
else
  echo "FAIL campaign_shards_merge_byte_for_byte"; fail=$((fail + 1))
fi
expect campaign_merge_missing_shard 2 "shard0/campaign.json: shard.count: 4 shards, but 3 folders given" -- "$MMH" campaign merge "$TMP/shard0" "$TMP/shard1" "$TMP/shard2" --out "$TMP/merged3"
expect campaign_merge_twice 2 "shard.index: shard 1 given twice" -- "$MMH" campaign merge "$TMP/shard0" "$TMP/shard1" "$TMP/shard1" "$TMP/shard3" --out "$TMP/merged3"
expect campaign_bad_shard 2 "shard: '4/4' is not I/N" -- "$MMH" campaign "$S/too_short.yaml" --seeds 2 --shard 4/4 --out "$TMP/merged3"
[ ! -e "$TMP/merged3" ] && echo "ok   campaign_merge_bad_input_writes_nothing" && pass=$((pass + 1)) || { echo "FAIL campaign_merge_bad_input_writes_nothing"; fail=$((fail + 1)); }
expect rerun_failed 1 "FAILED \(timeout\)" -- "$MMH" run "$S/too_short.yaml" --seed 2 --varied --out "$TMP/rerun" --quiet
# One robot taught once for every seed: the re-run command says so, the file records it, and a
# shard of it does not merge with a shard of a campaign of robots taught per run.
expect teach_once_without_varied 2 "^mmh: error: --teach-once: only with --varied" -- "$MMH" run "$S/too_short.yaml" --teach-once --out "$TMP/t1" --quiet
[ ! -e "$TMP/t1/summary.json" ] && { echo "ok   teach_once_without_varied_writes_nothing"; pass=$((pass + 1)); } || { echo "FAIL teach_once_without_varied_writes_nothing"; fail=$((fail + 1)); }
expect campaign_teach_once 1 "one robot \(seed 0's mount and plant\), taught once" -- "$MMH" campaign "$S/too_short.yaml" --seeds 2 --jobs 2 --teach-once --shard 0/2 --out "$TMP/once0"
if grep -q -- "--seed 1 --varied --teach-once --out out/rerun/straight_seed1" "$TMP/once0/campaign.md" &&
  grep -q '"robot_seed": 0' "$TMP/once0/campaign.json"; then
  echo "ok   campaign_teach_once_rerun_command"; pass=$((pass + 1))
else
  echo "FAIL campaign_teach_once_rerun_command"; fail=$((fail + 1))
fi
"$MMH" campaign "$S/too_short.yaml" --seeds 2 --jobs 2 --shard 1/2 --out "$TMP/per_run1" >/dev/null 2>&1 || true
expect campaign_merge_teach_once_and_not 2 "per_run1/campaign.json: teach_once: differs" -- "$MMH" campaign merge "$TMP/once0" "$TMP/per_run1" --out "$TMP/merged4"
expect rerun_teach_once 1 "FAILED \(timeout\)" -- "$MMH" run "$S/too_short.yaml" --seed 1 --varied --teach-once --out "$TMP/rerun1" --quiet
expect campaign_bad_input 2 "nope.yaml: cannot open file" -- "$MMH" campaign "$S/straight.yaml" "$TMP/nope.yaml" --seeds 1 --out "$TMP/camp2"
[ ! -e "$TMP/camp2/campaign.json" ] && { echo "ok   no_campaign_on_bad_input"; pass=$((pass + 1)); } || { echo "FAIL no_campaign_on_bad_input"; fail=$((fail + 1)); }

# A real run, saving frames for perceive.
expect run_straight 0 "SUCCESS" -- "$MMH" run "$S/straight.yaml" --out "$TMP/run" --quiet --save-frames 100
for f in summary.json trajectory.csv trajectory.png; do
  if [ -s "$TMP/run/$f" ]; then echo "ok   wrote_$f"; pass=$((pass + 1)); else echo "FAIL wrote_$f"; fail=$((fail + 1)); fi
done
if grep -q '"success": true' "$TMP/run/summary.json" && ! ls "$TMP/run" | grep -q '\.tmp$'; then
  echo "ok   summary_success"; pass=$((pass + 1))
else
  echo "FAIL summary_success"; fail=$((fail + 1))
fi

FRAME=$(ls "$TMP"/run/frames/*.png | head -n 1)
expect perceive_frame 0 "landmark" -- "$MMH" perceive "$FRAME" --camera "$TMP/config/perceive_camera.yaml" --perception "$TMP/config/perception.yaml" --out "$TMP/p"
if grep -q '"type": "strip"' "$TMP/p/detections.json" && grep -q '"length_m"' "$TMP/p/detections.json" &&
  grep -q '"rejected"' "$TMP/p/detections.json" && [ -s "$TMP/p/annotated.png" ] && [ -s "$TMP/p/mask.png" ]; then
  echo "ok   perceive_outputs"; pass=$((pass + 1))
else
  echo "FAIL perceive_outputs"; fail=$((fail + 1))
fi

expect missing_image 2 "missing.png: missing, unreadable or not an image" -- "$MMH" perceive "$TMP/missing.png" --camera "$TMP/config/perceive_camera.yaml" --out "$TMP/p2"
echo "not an image" >"$TMP/garbage.png"
expect unreadable_image 2 "garbage.png: missing, unreadable or not an image" -- "$MMH" perceive "$TMP/garbage.png" --camera "$TMP/config/perceive_camera.yaml" --out "$TMP/p2"
# A header claiming 2^21 rows: OpenCV throws on it; it must be an input error, not a crash.
cp "$SRC/tests/fuzz/corpus/perceive/huge_height.bmp" "$TMP/huge.bmp"
expect huge_image_header 2 "huge.bmp: not a readable image" -- "$MMH" perceive "$TMP/huge.bmp" --camera "$TMP/config/perceive_camera.yaml" --out "$TMP/p2"
[ ! -e "$TMP/p2/detections.json" ] && { echo "ok   no_detections_on_bad_image"; pass=$((pass + 1)); } || { echo "FAIL no_detections_on_bad_image"; fail=$((fail + 1)); }

expect replay_folder 0 "5 frame" -- "$MMH" replay "$TMP/run/frames" --camera "$TMP/config/perceive_camera.yaml" --perception "$TMP/config/perception.yaml" --out "$TMP/r" --annotate-every 2
if [ "$(wc -l <"$TMP/r/detections.jsonl")" -eq 5 ] && grep -q '"type":"strip"' "$TMP/r/detections.jsonl" && [ -s "$TMP/r/annotated_00002.png" ]; then
  echo "ok   replay_outputs"; pass=$((pass + 1))
else
  echo "FAIL replay_outputs"; fail=$((fail + 1))
fi
expect replay_missing 2 "nope.avi: no such video file" -- "$MMH" replay "$TMP/nope.avi" --camera "$TMP/config/perceive_camera.yaml" --out "$TMP/r2"
expect replay_undecodable 2 "huge.bmp: no frame could be read" -- "$MMH" replay "$TMP/huge.bmp" --camera "$TMP/config/perceive_camera.yaml" --out "$TMP/r3"
mkdir -p "$TMP/huge_frames" && cp "$TMP/huge.bmp" "$TMP/huge_frames/f0.bmp"
expect replay_huge_frame 2 "f0.bmp: not a readable image" -- "$MMH" replay "$TMP/huge_frames" --camera "$TMP/config/perceive_camera.yaml" --out "$TMP/r4"

sed 's/hfov_deg: 48.0/hfov_deg: 200.0/' "$TMP/config/perceive_camera.yaml" >"$TMP/config/cam_fov.yaml"
expect impossible_fov 2 "cam_fov.yaml:[0-9]+: camera.hfov_deg: impossible field of view" -- "$MMH" perceive "$FRAME" --camera "$TMP/config/cam_fov.yaml" --out "$TMP/p3"

# The intrinsics from a ROS camera_info file (as camera_calibration writes it).
cat >"$TMP/config/ost.yaml" <<'EOF2'
image_width: 640
image_height: 480
camera_name: eye_in_hand
camera_matrix: {rows: 3, cols: 3, data: [718.6, 0, 320, 0, 718.6, 240, 0, 0, 1]}
distortion_model: plumb_bob
distortion_coefficients: {rows: 1, cols: 5, data: [0, 0, 0, 0, 0]}
rectification_matrix: {rows: 3, cols: 3, data: [1, 0, 0, 0, 1, 0, 0, 0, 1]}
projection_matrix: {rows: 3, cols: 4, data: [718.6, 0, 320, 0, 0, 718.6, 240, 0, 0, 0, 1, 0]}
EOF2
printf 'camera:\n  camera_info: ost.yaml\npose_in_base: {xyz: [0.397897, 0.0, 1.785], rpy_deg: [0, 62, 0]}\n' >"$TMP/config/cam_ros.yaml"
expect perceive_camera_info 0 "landmark" -- "$MMH" perceive "$FRAME" --camera "$TMP/config/cam_ros.yaml" --perception "$TMP/config/perception.yaml" --out "$TMP/p4"
if grep -q '"type": "strip"' "$TMP/p4/detections.json"; then echo "ok   camera_info_detections"; pass=$((pass + 1)); else echo "FAIL camera_info_detections"; fail=$((fail + 1)); fi
sed 's/plumb_bob/fisheye/' "$TMP/config/ost.yaml" >"$TMP/config/ost_bad.yaml"
sed 's/ost.yaml/ost_bad.yaml/' "$TMP/config/cam_ros.yaml" >"$TMP/config/cam_ros_bad.yaml"
expect camera_info_bad 2 "ost_bad.yaml:[0-9]+: distortion_model: must be plumb_bob" -- "$MMH" perceive "$FRAME" --camera "$TMP/config/cam_ros_bad.yaml" --out "$TMP/p5"

# The obstacle map: written by run, read by mmh map in all three formats.
check() {  # check NAME -- test...
  local name=$1
  shift 2
  if "$@"; then echo "ok   $name"; pass=$((pass + 1)); else echo "FAIL $name"; fail=$((fail + 1)); fi
}
expect run_obstacles 0 "map \(frame odom\): [0-9]+ occupied" -- "$MMH" run "$S/obstacles_beside.yaml" --out "$TMP/ob" --quiet --map-every 200 --save-frames 90
for f in map.bt map.pcd map.pgm map.yaml maps/cycle_00200.bt maps/cycle_00400.yaml; do
  check "wrote_$f" -- test -s "$TMP/ob/$f"
done
check no_tmp_files -- bash -c "! ls '$TMP/ob' '$TMP/ob/maps' | grep -q '\.tmp\$'"
for f in map.bt map.pcd map.yaml map.pgm; do
  expect "map_info_$f" 0 "frame +odom" -- "$MMH" map info "$TMP/ob/$f"
done
expect map_info_json 0 '"occupied": [1-9]' -- "$MMH" map info "$TMP/ob/map.bt" --json
# The .bt and the map_server files hold the same slice.
check map_info_formats_agree -- bash -c "[ \"\$('$MMH' map info '$TMP/ob/map.bt' | grep cells)\" = \"\$('$MMH' map info '$TMP/ob/map.yaml' | grep cells)\" ]"
expect map_render 0 "wrote" -- "$MMH" map render "$TMP/ob/map.bt" --out "$TMP/ob/top.png" --trajectory "$TMP/ob/trajectory.csv"
check map_render_png -- test -s "$TMP/ob/top.png"
expect map_diff 0 "cells changed: [0-9]+ free->occupied" -- "$MMH" map diff "$TMP/ob/maps/cycle_00200.bt" "$TMP/ob/map.bt" --out "$TMP/ob/diff.png"
check map_diff_png -- test -s "$TMP/ob/diff.png"
expect map_diff_same 0 "^0 of [0-9]+ cells changed" -- "$MMH" map diff "$TMP/ob/map.bt" "$TMP/ob/map.yaml"
head -c 300 "$TMP/ob/map.bt" >"$TMP/cut.bt"
expect map_truncated_bt 2 "cut.bt: truncated OctoMap data" -- "$MMH" map info "$TMP/cut.bt"
head -c 200 "$TMP/ob/map.pcd" >"$TMP/cut.pcd"
expect map_truncated_pcd 2 "cut.pcd: (corrupt|truncated) (PCD|or truncated PCD)" -- "$MMH" map info "$TMP/cut.pcd"
echo "garbage" >"$TMP/garbage.bt"
expect map_corrupt_bt 2 "garbage.bt: not an OctoMap binary file" -- "$MMH" map info "$TMP/garbage.bt"
mkdir -p "$TMP/msv" && cp "$TMP/ob/map.yaml" "$TMP/msv/" && head -c 100 "$TMP/ob/map.pgm" >"$TMP/msv/map.pgm"
expect map_truncated_pgm 2 "map.pgm: truncated PGM image" -- "$MMH" map info "$TMP/msv/map.yaml"
cp "$TMP/ob/map.pgm" "$TMP/msv/map.pgm" && sed 's/^resolution:.*$/resolution: fine/' "$TMP/ob/map.yaml" >"$TMP/msv/map.yaml"
expect map_bad_yaml 2 "map.yaml:[0-9]+: resolution: expected a number" -- "$MMH" map info "$TMP/msv/map.yaml"
expect map_wrong_format 2 "trajectory.csv: unknown map format" -- "$MMH" map info "$TMP/ob/trajectory.csv"
expect map_missing 2 "nope.bt: no such map file" -- "$MMH" map info "$TMP/nope.bt"
cp "$TMP/ob/top.png" "$TMP/keep.png"
expect map_render_bad_input 2 "cut.bt: truncated" -- "$MMH" map render "$TMP/cut.bt" --out "$TMP/keep.png"
check render_keeps_old_png -- cmp -s "$TMP/ob/top.png" "$TMP/keep.png"
# The polar obstacle histogram of the dumped map at a pose facing the grey crate (2.0, 0.65).
expect map_poh 0 "occupied cells; free ahead [0-9.]+ m; [0-9]+ of 72 sectors open" -- "$MMH" map poh "$TMP/ob/map.bt" --pose 2.0,0.0,90 --out "$TMP/ob/poh.png"
check map_poh_png -- test -s "$TMP/ob/poh.png"
expect map_poh_bad_pose 2 "pose" -- "$MMH" map poh "$TMP/ob/map.bt" --pose 2.0,0.0 --out "$TMP/ob/poh2.png"
expect map_poh_missing_navigation 2 "nope.yaml: cannot open file" -- "$MMH" map poh "$TMP/ob/map.bt" --pose 2,0,0 --out "$TMP/ob/poh3.png" --navigation "$TMP/nope.yaml"
check map_poh_nothing_written -- bash -c "! test -e '$TMP/ob/poh2.png' && ! test -e '$TMP/ob/poh3.png'"
expect map_diff_bad_grid 2 "resolution .* differs" -- "$MMH" map diff "$TMP/ob/map.bt" "$TMP/ob/map.pcd" --cloud-resolution 0.1

# Obstacles in perceive: the mask, the per-column feet, the floor model; a saved model read back.
OBF=$(ls "$TMP"/ob/frames/*.png | sed -n 2p)
expect perceive_obstacles 0 "column\(s\) with an obstacle foot" -- "$MMH" perceive "$OBF" --camera "$TMP/config/perceive_camera.yaml" --out "$TMP/po" --save-floor-model "$TMP/floor.yaml"
check perceive_obstacle_files -- bash -c "[ -s '$TMP/po/obstacle_mask.png' ] && grep -q '\"foot_px\": \[' '$TMP/po/obstacles.json' && grep -q '\"floor_model\"' '$TMP/po/obstacles.json' && [ -s '$TMP/floor.yaml' ]"
expect perceive_floor_model 0 "obstacle foot" -- "$MMH" perceive "$OBF" --camera "$TMP/config/perceive_camera.yaml" --out "$TMP/po2" --floor-model "$TMP/floor.yaml"
check perceive_floor_model_source -- grep -q "floor.yaml" "$TMP/po2/obstacles.json"
sed 's/^version: 1/version: 9/' "$TMP/floor.yaml" >"$TMP/floor_v9.yaml"
expect floor_model_version 2 "floor_v9.yaml:[0-9]+: version: floor model version 9 is not supported" -- "$MMH" perceive "$OBF" --camera "$TMP/config/perceive_camera.yaml" --out "$TMP/po3" --floor-model "$TMP/floor_v9.yaml"
# A reference area too small to hold a floor to learn from.
sed 's/reference_area: {u: \[0.05, 0.95\], v: \[0.80, 1.00\], core_u: \[0.30, 0.70\]}/reference_area: {u: [0.50, 0.51], v: [0.99, 1.00], core_u: [0.50, 0.51]}/' "$TMP/config/perception.yaml" >"$TMP/config/perception_tiny_ref.yaml"
expect empty_reference_area 2 "the floor reference area .* holds [0-9]+ usable floor pixels, fewer than obstacles.min_reference_px" -- "$MMH" perceive "$OBF" --camera "$TMP/config/perceive_camera.yaml" --perception "$TMP/config/perception_tiny_ref.yaml" --out "$TMP/po4"
check no_outputs_on_empty_reference -- test ! -e "$TMP/po4/obstacles.json"

# mmh serve's bad input: neither (or both) of a simulator and a hardware file, a hardware file that
# is none, no broker, a site without a graph, a schema folder without the schemas: each exit 2
# naming what is wrong, nothing served.
expect serve_no_sim 2 "serve: give one of --sim SCENARIO .* and --hardware FILE" -- "$MMH" serve --out "$TMP/sv"
expect serve_sim_and_hardware 2 "serve: give one of --sim SCENARIO" -- "$MMH" serve --sim "$S/serve_ring.yaml" --hardware "$TMP/config/hardware/ros2.yaml" --out "$TMP/sv"
expect serve_hardware 2 "robot.yaml:[0-9]+: drivers: missing required key" -- "$MMH" serve --hardware "$TMP/config/robot.yaml" --out "$TMP/sv"
expect serve_no_broker 2 "error: --broker tcp://127.0.0.1:9: no MQTT broker answers there" -- "$MMH" serve --sim "$S/serve_ring.yaml" --broker tcp://127.0.0.1:9 --connect-timeout 1 --quiet --out "$TMP/sv"
expect serve_no_graph 2 "mmh serve needs a site graph" -- "$MMH" serve --sim "$S/turn90.yaml" --quiet --out "$TMP/sv"
expect serve_no_schemas 2 "nope/order.schema.json: cannot open" -- "$MMH" serve --sim "$S/serve_ring.yaml" --schemas "$TMP/nope" --quiet --out "$TMP/sv"
check serve_wrote_nothing -- test ! -e "$TMP/sv/serve.json"

# mmh drive's bad input: a hardware file with an unknown driver kind or key, no robot on the DDS
# domain (a 0.5 s timeout), a task for stations the site lacks: exit 2 naming it, no summary.
sed 's/kind: ros2_dds/kind: can_bus/' "$TMP/config/hardware/ros2.yaml" >"$TMP/config/hardware/bad_kind.yaml"
sed 's/  timeout_s: 5.0 .*/  timeout_s: 0.5\n  speed: 3/' "$TMP/config/hardware/ros2.yaml" >"$TMP/config/hardware/bad_key.yaml"
sed 's/  timeout_s: 5.0 .*/  timeout_s: 0.5/; s/domain_id: 0 /domain_id: 231/' "$TMP/config/hardware/ros2.yaml" >"$TMP/config/hardware/nobody.yaml"
printf 'task:\n  jobs:\n    - {pick: {station: station_a}, place: {station: station_c}}\n  max_time_s: 100\n' >"$TMP/task.yaml"
printf 'task:\n  jobs:\n    - {pick: {station: station_x}, place: {station: station_c}}\n  max_time_s: 100\n' >"$TMP/task_x.yaml"
expect drive_bad_kind 2 "bad_kind.yaml:[0-9]+: drivers.kind: unknown driver kind 'can_bus'" -- "$MMH" drive --hardware "$TMP/config/hardware/bad_kind.yaml" --task "$TMP/task.yaml" --out "$TMP/dv"
expect drive_bad_key 2 "bad_key.yaml:[0-9]+: drivers.speed" -- "$MMH" drive --hardware "$TMP/config/hardware/bad_key.yaml" --task "$TMP/task.yaml" --out "$TMP/dv"
expect drive_unknown_station 2 "task_x.yaml:[0-9]+: task.jobs.*station_x" -- "$MMH" drive --hardware "$TMP/config/hardware/nobody.yaml" --task "$TMP/task_x.yaml" --out "$TMP/dv"
expect drive_no_robot 2 "nobody.yaml: drivers: no robot answers on DDS domain 231 within 0.5" -- "$MMH" drive --hardware "$TMP/config/hardware/nobody.yaml" --task "$TMP/task.yaml" --out "$TMP/dv"
check drive_wrote_nothing -- test ! -e "$TMP/dv/summary.json"

echo "$pass passed, $fail failed"
[ "$fail" -eq 0 ]
