#!/usr/bin/env bash
# The main job: sets up, builds, generates the built-in sample animation, cooks it into a .cmp and
# plays it in a window (or, without a display, renders frames headless to out/sample-frames/).
# With ../shared/assets present, a real glTF character is cooked and played after it too.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$ROOT"
bash scripts/setup.sh
bash scripts/build.sh

BIN="$ROOT/build/cooker/tools"
OUT="$ROOT/out"
mkdir -p "$OUT"

echo "== generating the built-in sample (OBJ sequence)"
rm -rf "$OUT/sample-obj"
"$BIN/coddyac-make-sample" "$OUT/sample-obj"

echo "== cooking it"
"$BIN/coddyac-cook" "$OUT/sample-obj" -o "$OUT/sample.cmp" --stats "$OUT/sample.json"
"$BIN/coddyac-info" "$OUT/sample.cmp"
cat "$OUT/sample.json"; echo

PLAYLIST=("$OUT/sample.cmp")
ASSETS="${CODDYAC_ASSETS:-$ROOT/../shared/assets}"
if [[ -f "$ASSETS/gltf-CesiumMan/glTF-Binary/CesiumMan.glb" ]]; then
  echo "== cooking CesiumMan from $ASSETS"
  "$BIN/coddyac-cook" "$ASSETS/gltf-CesiumMan/glTF-Binary/CesiumMan.glb" -o "$OUT/CesiumMan.cmp" --quiet
  PLAYLIST+=("$OUT/CesiumMan.cmp")
fi

PLAYER="$ROOT/build/samples/player/coddyac-player"
if [[ -n "${DISPLAY:-}" && -z "${CI:-}" ]]; then
  echo "== playing (H for help)"
  "$PLAYER" "${PLAYLIST[@]}"
else
  echo "== no display: rendering headless to $OUT/sample-frames"
  export VK_ICD_FILENAMES="${VK_ICD_FILENAMES:-$(ls /usr/share/vulkan/icd.d/lvp_icd.*.json 2>/dev/null | head -n 1)}"
  "$PLAYER" --headless --frames 0:7 --size 640x480 --out "$OUT/sample-frames" "${PLAYLIST[@]}"
  "$PLAYER" --headless --size 320x240 --contact-sheet "$OUT/contact-sheet.png" "${PLAYLIST[@]}"
  echo "wrote $OUT/sample-frames and $OUT/contact-sheet.png"
fi
