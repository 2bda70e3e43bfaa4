# Sourced by the scripts that need a generated dataset (run.sh, bench-peers.sh).

# ensure_dataset TORSOBENCH PRESET DATASET_DIR: generates the preset (seed 1) into DATASET_DIR
# unless a complete one by the same generator is already there. The marker names the
# generator's version (the git tree of ground_truth/), so a dataset left by an older generator is
# made again.
ensure_dataset() {
  local tb="$1" preset="$2" dataset="$3" root generator marker
  root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
  generator=$(git -C "$root" rev-parse --short HEAD:ground_truth 2>/dev/null || echo unknown)
  marker="$dataset/.complete-$preset-$generator"
  if [ -f "$marker" ]; then
    echo "reusing $dataset (delete it to regenerate)"
  else
    rm -rf "$dataset"
    "$tb" synth --preset "$preset" --seed 1 --out "$dataset"
    touch "$marker"
  fi
}
