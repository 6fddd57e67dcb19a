#!/usr/bin/env bash
# Records the outputs to compare before/after: reproduce --all --seeds 2 and, per preset,
# summary.json + timeseries.npz of `snnctrl run PRESET --methods <all five>`.
set -u
PY=${1:?python with snnctrl installed}
OUT=${2:?output folder}
mkdir -p "$OUT"
for p in $($PY -m snnctrl scenarios | awk '{print $1}'); do
  $PY -m snnctrl run "$p" --methods lqg,lqr-msif,snn-lqr-msif,snn-msif+lqr,lqr-sif --out "$OUT/run-$p" --no-figures --quiet > "$OUT/run-$p.log" 2>&1
  echo "$p rc=$?"
done
$PY -m snnctrl reproduce --all --seeds 2 --out "$OUT/reproduce" > "$OUT/reproduce.log" 2>&1
echo "reproduce rc=$?"
