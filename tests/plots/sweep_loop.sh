#!/bin/sh
# A gain sweep written as users write one: a shell loop of `quadsim --set` runs,
# each added to the aggregate table by scripts/collect_runs.py. Short runs (0.5 s)
# of case 1 over controller.k1 x observer.alpha; the cell (4, 16) is a diverging
# scenario (a constant roll disturbance of 50 with no compensation) and the cell
# (0.5, 4) is left out, so the heat map has a diverged and a missing cell.
#
#   tests/plots/sweep_loop.sh QUADSIM SOURCE_DIR OUT_DIR   -> OUT_DIR/summary.csv
set -u
quadsim=$1
source_dir=$2
out=$3
mkdir -p "$out"
rm -f "$out/summary.csv"

for k1 in 0.5 1 2 4; do
  for alpha in 4 8 16; do
    scenario=$source_dir/configs/case1.yaml
    case "$k1 $alpha" in
      "0.5 4") continue ;;
      "4 16") scenario=$source_dir/tests/plots/unstable.yaml ;;
    esac
    "$quadsim" "$scenario" --set simulation.duration=0.5 \
      --set controller.k1=$k1 --set observer.alpha=$alpha \
      --no-trajectory -o "$out/run.h5" --format csv > "$out/run.csv" 2> "$out/run.err"
    status=$?
    /usr/bin/python3 "$source_dir/scripts/collect_runs.py" "$out/summary.csv" "$out/run.csv" \
      --exit-code $status --set controller.k1=$k1 --set observer.alpha=$alpha || exit 1
  done
done
