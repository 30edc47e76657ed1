#!/usr/bin/env bash
# Writes config/examples/model_skin_spectra.csv (to stdout) from the model itself.
set -e
S=${SKINSPACE:-$(dirname "$0")/../build/skinspace}
names=(); files=()
i=0
while read name m e b o t; do
  $S simulate --melanin $m --eumelanin-ratio $e --blood $b --oxygenation $o --thickness-um $t --walks 30000 --seed 3 --wavelengths 380:1000:10 > /tmp/ex_$i.csv
  names+=("$name"); files+=(/tmp/ex_$i.csv); i=$((i+1))
done <<'T'
very_light 0.01 0.75 0.02 0.75 80
light 0.04 0.75 0.03 0.75 100
medium 0.12 0.75 0.04 0.75 120
tan 0.2 0.7 0.05 0.7 120
dark 0.35 0.78 0.05 0.75 150
very_dark 0.45 0.78 0.06 0.8 180
T
{
echo "# Reflectance spectra simulated by skinspace itself (white Monte Carlo, 30000 walks per wavelength,"
echo "# seed 3, config/model.toml) for six tones, in the measured-spectra layout that 'skinspace color'"
echo "# and the reports read. Parameters (melanin, eumelanin_ratio, blood, oxygenation, thickness_um):"
echo "# very_light 0.01 0.75 0.02 0.75 80 | light 0.04 0.75 0.03 0.75 100 | medium 0.12 0.75 0.04 0.75 120"
echo "# tan 0.2 0.7 0.05 0.7 120 | dark 0.35 0.78 0.05 0.75 150 | very_dark 0.45 0.78 0.06 0.8 180"
echo "# Regenerate: bash tools/make_example_spectra.sh"
(IFS=,; echo "wavelength_nm,${names[*]}")
paste -d, ${files[@]} | tail -n +2 | awk -F, '{printf "%s", $1; for (i=2;i<=NF;i+=3) printf ",%.5f", $i; printf "\n"}'
}
