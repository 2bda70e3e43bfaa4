#!/usr/bin/env bash
# Renders a report.html in headless Chromium (Debian's `chromium`, installed when missing) and
# fails (exit 1) when the page does not load or any image in it does not: prints how many loaded.
# Usage: scripts/check-report.sh RUN/report.html
set -euo pipefail
report="${1:?usage: check-report.sh REPORT.html}"
[ -f "$report" ] || { echo "check-report: $report: no such file" >&2; exit 1; }
# Exit 3 when no headless chromium can be had here (test.sh then says it skipped the check).
if ! command -v chromium >/dev/null 2>&1; then
  "$(dirname "${BASH_SOURCE[0]}")/install-deps.sh" chromium || true
fi
chrome=(chromium --headless --no-sandbox --disable-gpu --allow-file-access-from-files)
if ! command -v chromium >/dev/null 2>&1 ||
  ! timeout 120 "${chrome[@]}" --dump-dom about:blank 2>/dev/null | grep -q "<html"; then
  echo "check-report: no working headless chromium (Debian's chromium): not checked" >&2
  exit 3
fi
dir="$(cd "$(dirname "$report")" && pwd)"
name="$(basename "$report")"
wrapper="$dir/.check-report.html"
trap 'rm -f "$wrapper"' EXIT
# A page beside the report loads it in a frame (same folder: --allow-file-access-from-files lets
# the script read the frame) and writes what it finds into its own DOM, which --dump-dom prints.
cat > "$wrapper" <<HTML
<html><body><iframe id="f" src="$name"></iframe><script>
document.getElementById('f').onload = function () {
  const doc = this.contentDocument;
  const images = Array.from(doc.images);
  const broken = images.filter(i => !i.complete || i.naturalWidth === 0).map(i => i.getAttribute('src'));
  const out = document.createElement('pre');
  out.id = 'result';
  out.textContent = 'RES' + 'ULT tables=' + doc.querySelectorAll('table').length + ' images=' +
      images.length + ' broken=' + broken.length + (broken.length ? ' ' + broken.join(' ') : '');
  document.body.appendChild(out);
};
</script></body></html>
HTML
dom="$(timeout 120 "${chrome[@]}" --virtual-time-budget=15000 --dump-dom "file://$wrapper" \
  2>/dev/null || true)"
result="$(printf '%s\n' "$dom" | sed -n 's/.*\(RESULT [^<]*\).*/\1/p' | head -n 1)"
if [ -z "$result" ]; then
  echo "check-report: $report did not render in headless chromium" >&2
  exit 1
fi
echo "check-report: $report: ${result#RESULT }"
case "$result" in
  *" broken=0"*) exit 0 ;;
  *) exit 1 ;;
esac
