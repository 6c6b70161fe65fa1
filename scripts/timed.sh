# Sourced by the scripts: `timed NAME command...` runs the command and prints how long it took.
timed() {
  local name=$1 start rc
  shift
  start=$(date +%s)
  "$@" && rc=0 || rc=$?
  echo "mmh: ${name} took $(($(date +%s) - start)) s$([ "$rc" -ne 0 ] && echo " (failed, exit $rc)")"
  return "$rc"
}
