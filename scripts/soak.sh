#!/usr/bin/env bash
# The serving robot's soak (README, "Joining a fleet"): one `mmh serve` robot on a local mosquitto
# takes N transport orders back to back on the ring world (config/scenarios/serve_ring.yaml):
# A -> C, then C -> B and B -> C in turn, each sent when the last one ended. Writes OUT/serve.json,
# OUT/orders/*.json (each with the simulator's ground truth and the RSS after it), OUT/memory.csv
# and OUT/memory.png (RSS after each order). Usage: scripts/soak.sh [N=200] [OUT=out/soak]
set -euo pipefail
cd "$(dirname "$0")/.."
N=${1:-200}
OUT=${2:-out/soak}
PORT=$((20000 + RANDOM % 20000))
MMH=${MMH:-./build/mmh}
SERIAL=soak-1
TOPIC=uagv/v2/mmh/$SERIAL/order
rm -rf "$OUT" && mkdir -p "$OUT"
printf "listener %d 127.0.0.1\nallow_anonymous true\npersistence false\n" "$PORT" > "$OUT/mosquitto.conf"
/usr/sbin/mosquitto -c "$OUT/mosquitto.conf" > "$OUT/mosquitto.log" 2>&1 &
BROKER=$!
trap 'kill $BROKER 2>/dev/null || true; kill $SERVE 2>/dev/null || true' EXIT
sleep 0.5
"$MMH" serve --broker "tcp://127.0.0.1:$PORT" --serial "$SERIAL" --sim config/scenarios/serve_ring.yaml \
  --out "$OUT" --max-orders "$N" > "$OUT/serve.log" 2>&1 &
SERVE=$!
until grep -q "site map" "$OUT/serve.log"; do sleep 0.5; done
order() {  # order ID FROM ACTION_FROM VIA TO: FROM (pick) [-> VIA] -> TO (drop)
  local id=$1 from=$2 via=$3 to=$4 nodes edges
  local act='"actions": []'
  nodes="{\"nodeId\": \"$from\", \"sequenceId\": 0, \"released\": true, \"actions\": [{\"actionType\": \"pick\", \"actionId\": \"$id-pick\", \"blockingType\": \"HARD\"}]}"
  if [ -n "$via" ]; then
    nodes="$nodes, {\"nodeId\": \"$via\", \"sequenceId\": 2, \"released\": true, $act}"
    edges="{\"edgeId\": \"$id-e1\", \"sequenceId\": 1, \"released\": true, \"startNodeId\": \"$from\", \"endNodeId\": \"$via\", $act},"
    edges="$edges {\"edgeId\": \"$id-e2\", \"sequenceId\": 3, \"released\": true, \"startNodeId\": \"$via\", \"endNodeId\": \"$to\", $act}"
    nodes="$nodes, {\"nodeId\": \"$to\", \"sequenceId\": 4, \"released\": true, \"actions\": [{\"actionType\": \"drop\", \"actionId\": \"$id-drop\", \"blockingType\": \"HARD\"}]}"
  else
    edges="{\"edgeId\": \"$id-e1\", \"sequenceId\": 1, \"released\": true, \"startNodeId\": \"$from\", \"endNodeId\": \"$to\", $act}"
    nodes="$nodes, {\"nodeId\": \"$to\", \"sequenceId\": 2, \"released\": true, \"actions\": [{\"actionType\": \"drop\", \"actionId\": \"$id-drop\", \"blockingType\": \"HARD\"}]}"
  fi
  echo "{\"headerId\": ${id#t}, \"timestamp\": \"$(date -u +%Y-%m-%dT%H:%M:%S.000Z)\", \"version\": \"2.0.0\", \"manufacturer\": \"mmh\", \"serialNumber\": \"$SERIAL\", \"orderId\": \"$id\", \"orderUpdateId\": 0, \"nodes\": [$nodes], \"edges\": [$edges]}"
}
start=$(date +%s)
for i in $(seq 1 "$N"); do
  id=t$i
  if [ "$i" -eq 1 ]; then msg=$(order "$id" station_a station_b station_c)
  elif [ $((i % 2)) -eq 0 ]; then msg=$(order "$id" station_c station_a station_b)
  else msg=$(order "$id" station_b "" station_c); fi
  mosquitto_pub -h 127.0.0.1 -p "$PORT" -q 1 -t "$TOPIC" -m "$msg"
  until grep -qE "order $id (finished|cancelled|[a-z_]+) " "$OUT/serve.log"; do
    kill -0 $SERVE 2>/dev/null || { echo "soak: mmh serve died"; exit 1; }
    sleep 1
  done
  line=$(grep -E "order $id " "$OUT/serve.log" | tail -1)
  echo "soak: $i/$N $(tail -1 "$OUT/memory.csv") ($(( $(date +%s) - start )) s)"
  case "$line" in *finished*) ;; *) echo "soak: $line"; exit 1 ;; esac
done
wait $SERVE
echo "soak: $N orders in $(( $(date +%s) - start )) s; $OUT/memory.csv, $OUT/memory.png"
