#!/usr/bin/env bash
# The paper's tracking experiment (Section V) on the embedded default (the kinematic simulator): the paper's
# gains, our default (predictive mode selection), the hard-joint-limit variant and the default on the other reading
# of the paper's angles (the ring target), their figure panels and a side-by-side comparison. Does its own set-up. Output in ${1:-runs}/.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
out="${1:-runs}"
for name in tracking_paper tracking tracking_limits tracking_ring; do
  python3 -m snakecpp simulate "examples/$name.toml" --out "$out/$name"
  python3 -m snakecpp plot "$out/$name" >/dev/null
done
python3 -m snakecpp compare "$out/tracking_paper" "$out/tracking" "$out/tracking_limits" "$out/tracking_ring" \
  --labels "paper's gains" "default: predictive selection" "predictive + hard joint limits" \
           "default, heading reading (ring target)" \
  --out "$out/tracking_compare.png"
echo "figure panels in $out/*/figure.png, comparison in $out/tracking_compare.png"
