#!/bin/bash
# A simulated run through a ROS 1 bag and back: semloc sim records SCENARIO, semloc
# export rosbag writes the recording as a bag, semloc import rosbag reads it back, and
# both recordings are replayed with semloc run. Prints whether the re-imported dataset's
# files and the two replays' outputs (metrics.json without its timing fields,
# estimate.tum, errors.csv) are byte-identical, and exits 1 when they are not.
#   scripts/rosbag_roundtrip.sh OUT_DIR SCENARIO [semloc --set key=value ...]
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
semloc=${SEMLOC:-$root/build/bin/semloc}
out=${1:?usage: scripts/rosbag_roundtrip.sh OUT_DIR SCENARIO [--set key=value ...]}
scenario=${2:?usage: scripts/rosbag_roundtrip.sh OUT_DIR SCENARIO [--set key=value ...]}
shift 2
rm -rf "$out"
mkdir -p "$out"
"$semloc" sim "$scenario" "$@" -o "$out/recorded" > /dev/null
"$semloc" export rosbag "$out/recorded" -o "$out/run.bag"
"$semloc" import rosbag "$out/run.bag" -o "$out/reimported"
"$semloc" run "$scenario" "$@" --dataset "$out/recorded" -o "$out/replay_recorded" -q
"$semloc" run "$scenario" "$@" --dataset "$out/reimported" -o "$out/replay_reimported" -q
status=0
for f in meta.json frames.csv laser.csv odometry.csv groundtruth.tum; do
  if cmp -s "$out/recorded/$f" "$out/reimported/$f"; then echo "dataset $f: identical"; else echo "dataset $f: DIFFERS"; status=1; fi
done
for f in estimate.tum errors.csv estimate_covariance.csv; do
  if cmp -s "$out/replay_recorded/$f" "$out/replay_reimported/$f"; then echo "replay $f: identical"; else echo "replay $f: DIFFERS"; status=1; fi
done
if python3 - "$out" <<'PY'
import json, sys
d = sys.argv[1]
def untimed(p):
    m = json.load(open(p))
    for k in ("realtime_factor", "frames_per_second", "stages_ms"):
        m.pop(k, None)
    return m
a, b = untimed(d + "/replay_recorded/metrics.json"), untimed(d + "/replay_reimported/metrics.json")
print(f"replay metrics.json (timing fields aside): {'identical' if a == b else 'DIFFERS'}; {a['frames']} frames, "
      f"position error mean {a['position_error_m']['mean']}, lost {a['lost_frames']}")
sys.exit(0 if a == b else 1)
PY
then :; else status=1; fi
ls -l "$out/run.bag" | awk '{print "bag: " $5 " bytes"}'
exit $status
