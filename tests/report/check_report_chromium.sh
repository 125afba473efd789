#!/usr/bin/env bash
# The HTML report as a reader sees it: build it from short runs, open
# OUT/index.html in headless Chromium, check that every <img> loaded
# (naturalWidth > 0) and that a screenshot of the page is not blank.
#
#   tests/report/check_report_chromium.sh [--no-install] QUADSIM SOURCE_DIR WORK_DIR
#
# Without Chromium: installs Debian's `chromium` with apt-get when run as root,
# else (or with --no-install, as ctest runs it) skips with exit code 77.
# The image check runs on a copy of index.html in the same folder with one inline
# script appended, which writes what it found into the DOM that --dump-dom prints;
# a second copy with one image pointing at a missing file must fail the same
# check, so the check is shown to catch a broken image.
set -euo pipefail

install=1
if [[ "${1:-}" == "--no-install" ]]; then
  install=0
  shift
fi
if [[ $# -ne 3 ]]; then
  sed -n '2,13p' "$0" >&2
  exit 2
fi
quadsim=$(realpath "$1")
source_dir=$(realpath "$2")
work=$(realpath -m "$3")  # absolute: the pages are opened as file:// URLs
python=/usr/bin/python3  # Debian's, with numpy, h5py and matplotlib

if ! command -v chromium >/dev/null; then
  if [[ $install -eq 1 && $(id -u) -eq 0 ]] && command -v apt-get >/dev/null; then
    echo "check_report_chromium: installing chromium (apt-get)"
    export DEBIAN_FRONTEND=noninteractive
    apt-get install -y --no-install-recommends chromium >/dev/null ||
      { apt-get update >/dev/null && apt-get install -y --no-install-recommends chromium >/dev/null; }
  else
    echo "check_report_chromium: chromium is not installed; skipped"
    exit 77
  fi
fi

start=$(date +%s)
rm -rf "$work"
mkdir -p "$work/beyond"
export MPLCONFIGDIR="$work/mplconfig"

# The report of the four cases shortened to 1 s, with a diverged result as a
# beyond-the-paper section (its figures end at the failure).
"$quadsim" "$source_dir/tests/plots/unstable.yaml" -o "$work/beyond/unstable.h5" --quiet ||
  [[ $? -eq 3 ]]
"$python" "$source_dir/scripts/report.py" --run --quadsim "$quadsim" \
  --configs "$source_dir/configs" --results "$work/results" -o "$work/report" \
  --set simulation.duration=1.0 --beyond "$work/beyond" >/dev/null
report="$work/report"
built=$(date +%s)
echo "check_report_chromium: report built in $((built - start)) s"
images=$(grep -o '<img ' "$report/index.html" | wc -l)
[[ $images -gt 0 ]] || { echo "FAIL: the report has no <img>"; exit 1; }

# One throw-away profile, and nothing that reaches the network.
chromium_run() {
  local profile
  profile=$(mktemp -d "$work/profile.XXXXXX")
  timeout 120 chromium --headless --no-sandbox --disable-gpu --disable-quic --no-first-run \
    --disable-background-networking --disable-component-update --disable-sync \
    --disable-dev-shm-usage --user-data-dir="$profile" "$@" 2>"$profile.stderr"
}

readonly check_script='<script>
window.addEventListener("load", function () {
  var images = Array.prototype.slice.call(document.images);
  var broken = images.filter(function (image) {
    return !image.complete || image.naturalWidth === 0;
  }).map(function (image) { return image.getAttribute("src"); });
  var result = document.createElement("pre");
  result.id = "quadsim-image-check";
  result.textContent = "images=" + images.length + " broken=" + broken.length + " [" +
                       broken.join(" ") + "]";
  document.body.appendChild(result);
});
</script>'

# Prints the check's line from the page at $1 (a copy of index.html beside it).
image_check() {
  chromium_run --virtual-time-budget=20000 --dump-dom "file://$1" |
    grep -o 'images=[0-9]* broken=[0-9]* \[[^]]*\]' || true
}

with_check() {  # $1 source HTML, $2 copy to write (the script has no "&" for sed)
  sed "s#</body>#${check_script//$'\n'/ }</body>#" "$1" >"$2"
}

with_check "$report/index.html" "$report/check.html"
got=$(image_check "$report/check.html")
echo "check_report_chromium: $got (of $images <img> in index.html)"
[[ "$got" == "images=$images broken=0 []" ]] || { echo "FAIL: not every image loaded"; exit 1; }

# The same check must see a missing image.
first_src=$(grep -o '<img src="[^"]*"' "$report/index.html" | head -1 | sed 's/<img src="//; s/"$//')
sed "0,/<img src=\"${first_src//\//\\/}\"/s//<img src=\"missing.png\"/" "$report/index.html" \
  >"$report/broken.html"
with_check "$report/broken.html" "$report/broken_check.html"
got=$(image_check "$report/broken_check.html")
echo "check_report_chromium: with one image missing: $got"
[[ "$got" == "images=$images broken=1 [missing.png]" ]] ||
  { echo "FAIL: the check did not see the missing image"; exit 1; }

# What a reader sees first: the page's top 1320 x 2000 pixels, not blank.
chromium_run --window-size=1320,2000 --hide-scrollbars --virtual-time-budget=20000 \
  --screenshot="$work/screenshot.png" "file://$report/index.html" >/dev/null
"$python" "$source_dir/tests/report/check_screenshot.py" "$work/screenshot.png" 1320 2000
# ... and the same check refuses a blank page.
chromium_run --window-size=1320,2000 --screenshot="$work/blank.png" "data:text/html,<p></p>" \
  >/dev/null
if "$python" "$source_dir/tests/report/check_screenshot.py" "$work/blank.png" 1320 2000 >/dev/null
then
  echo "FAIL: the screenshot check passed a blank page"
  exit 1
fi

echo "check_report_chromium: ok in $(($(date +%s) - start)) s ($(($(date +%s) - built)) s in Chromium)"
