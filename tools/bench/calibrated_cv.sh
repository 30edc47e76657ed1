#!/usr/bin/env bash
# calibrated_cv.sh: issue 14's cross-validated end-to-end figures on the fit set (NIST half A):
# each fold's spectra go RGB -> invert -> forward through a table baked from a model (constants
# and skin prior) that `calibrate` fitted without that fold, so no figure is in-sample.
#
#   tools/bench/calibrated_cv.sh BUILD_DIR MEASURED_DIR WORK_DIR [WALKS=20000] [STEP_NM=10]
#
# MEASURED_DIR holds nist_skin_half_a.csv (../shared/data/measured). WORK_DIR gets the fold
# models (fold_F.toml), their bake configs and tables (fold_F.h5; the default grid, WALKS walks
# per wavelength, 380-1000 nm every STEP_NM nm: ~2 min each on 2 idle cores at the defaults;
# CALIBRATION.md shows such a small table gives the shipped table's figures within ~0.001 RMS).
# Prints measured_fidelity_tool's table with the "5-fold CV" row last.
set -euo pipefail
build=$1 data=$2 work=$3 walks=${4:-20000} step=${5:-10}
here=$(cd "$(dirname "$0")/../.." && pwd)
mkdir -p "$work"
"$build/skinspace" calibrate --spectra "$data/nist_skin_half_a.csv" -o "$work/all_folds.toml" \
    --fold-models "$work" --bootstrap 0 --no-effects -q > "$work/calibrate.txt"
tables=()
for f in 0 1 2 3 4; do
    # The default table's grid and seed (config/default.toml), the fold's model, fewer walks.
    sed -e "s|^model = .*|model = \"fold_$f.toml\"|" -e "s|^walks = .*|walks = $walks\nwavelengths = \"380:1000:$step\"|" \
        "$here/config/default.toml" > "$work/bake_fold_$f.toml"
    [ -f "$work/fold_$f.h5" ] || "$build/skinspace" bake --config "$work/bake_fold_$f.toml" -o "$work/fold_$f.h5" --quiet
    tables+=("$work/fold_$f.h5")
done
"$build/tools/bench/measured_fidelity_tool" --table "$work/fold_0.h5" --data "$data" --sets nist_skin_half_a.csv \
    --cv-tables "$(IFS=,; echo "${tables[*]}")"
