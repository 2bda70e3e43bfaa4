#!/usr/bin/env bash
# Cross-checks torsobench's distances against CloudCompare's (Debian's cloudcompare, headless
# under Xvfb): C2C (cloud to cloud) and C2M (cloud to mesh) from a noisy copy of a reference
# surface to the reference itself. Compares the mean and maximum of |distance|; fails when
# they differ by more than 1e-3 relative.
#
#   scripts/crosscheck-cloudcompare.sh [REFERENCE.ply] [NOISE_SIGMA_MM]
#
# Without REFERENCE.ply it uses the reference scan (3dMD-like, 224k vertices) of a synthetic
# patient of the `ci` preset.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build_dir="${BUILD_DIR:-$root/build}"
sigma="${2:-0.5}"
tolerance="1e-3"

need=()
command -v CloudCompare >/dev/null 2>&1 || need+=(cloudcompare)
command -v xvfb-run >/dev/null 2>&1 || need+=(xvfb xauth)
if [ ${#need[@]} -gt 0 ]; then
  sudo=""; [ "$(id -u)" -ne 0 ] && sudo="sudo"
  echo "crosscheck: installing ${need[*]}"
  $sudo apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "${need[@]}" >/dev/null
fi
"$root/scripts/build.sh" >/dev/null

work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
if [ $# -ge 1 ]; then
  source_ply="$1"
else
  "$build_dir/apps/torsobench" synth --preset ci --patients 1 --out "$work/dataset" >/dev/null
  source_ply="$work/dataset/CI_001/ground_truth/reference.ply"
fi
# CloudCompare reads our binary PLY too; ASCII keeps the comparison free of any reader doubt.
"$build_dir/tests/make_noisy_copy" "$source_ply" "$work/reference.ply" 0 1 --ascii
"$build_dir/tests/make_noisy_copy" "$source_ply" "$work/reference_cloud.ply" 0 1 --ascii --cloud
"$build_dir/tests/make_noisy_copy" "$source_ply" "$work/noisy.ply" "$sigma" 7 --ascii --cloud

cc() { xvfb-run -a CloudCompare -SILENT -AUTO_SAVE OFF -NO_TIMESTAMP -C_EXPORT_FMT ASC -PREC 12 "$@" >"$work/cc.log" 2>&1 || { cat "$work/cc.log"; exit 1; }; }
# The compared cloud is opened first, the reference second (a cloud for C2C, the mesh for C2M);
# the result holds the compared cloud's points with the distance as the last column.
cc -O "$work/noisy.ply" -O "$work/reference_cloud.ply" -C2C_DIST -SAVE_CLOUDS FILE "$work/c2c.asc $work/c2c_reference.asc"
cc -O "$work/noisy.ply" -O "$work/reference.ply" -C2M_DIST -SAVE_CLOUDS FILE "$work/c2m.asc"

cc_stats() {  # mean and max of |last column|
  awk '{ d = $NF; if (d < 0) d = -d; s += d; if (d > m) m = d; n++ } END { printf "%.9g %.9g %d\n", s / n, m, n }' "$1"
}
tb_stats() {  # mean_mm and max_mm of the model_to_reference row of torsobench's CSV
  awk -F, '$1 == "model_to_reference" { printf "%.9g %.9g %d\n", $3, $10, $2 }' "$1"
}

status=0
printf '%-4s %-12s %14s %14s %12s\n' kind statistic CloudCompare torsobench relative
for kind in c2c c2m; do
  target=cloud; ref="$work/reference_cloud.ply"
  # auto: the model-to-reference direction goes to the reference's triangles (C2M)
  [ "$kind" = c2m ] && { target=auto; ref="$work/reference.ply"; }
  "$build_dir/apps/torsobench" distance --reference "$ref" --model "$work/noisy.ply" \
    --align none --target "$target" --csv "$work/tb_$kind.csv" >/dev/null
  read -r cc_mean cc_max cc_n < <(cc_stats "$work/$kind.asc")
  read -r tb_mean tb_max tb_n < <(tb_stats "$work/tb_$kind.csv")
  if [ "$cc_n" != "$tb_n" ]; then echo "point counts differ: $cc_n vs $tb_n"; status=1; fi
  for stat in mean max; do
    a="cc_$stat"; b="tb_$stat"
    line=$(awk -v a="${!a}" -v b="${!b}" -v t="$tolerance" 'BEGIN {
      r = (a > b ? a - b : b - a) / (a > b ? a : b); printf "%.3e %s", r, (r <= t ? "ok" : "FAIL") }')
    printf '%-4s %-12s %14s %14s %12s\n' "$kind" "${stat}_mm" "${!a}" "${!b}" "$line"
    case "$line" in *FAIL) status=1 ;; esac
  done
done
echo "points: $cc_n compared, noise sigma $sigma mm, tolerance $tolerance relative"
[ $status -eq 0 ] && echo "crosscheck: OK" || echo "crosscheck: FAILED"
exit $status
