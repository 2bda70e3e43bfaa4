// The annotation page (reports/annotation_page.hpp): HTML, CSS and JavaScript in one file, the
// patient's data substituted for @DATA@. No network, no server: it runs from file://.
namespace tb::reports {
extern const char* const kAnnotationPageTemplate;
const char* const kAnnotationPageTemplate = R"TBPAGE(<!doctype html>
<html lang="en"><head><meta charset="utf-8">
<title>torsobench annotate</title>
<style>
body { font: 14px sans-serif; margin: 12px 18px; color: #222; }
h1 { font-size: 20px; margin: 4px 0; }
.help { color: #444; max-width: 1100px; }
#curve { border: 1px solid #bbb; cursor: crosshair; display: block; width: 1000px; height: 180px; }
#browse .row { display: flex; gap: 14px; align-items: center; margin: 8px 0; flex-wrap: wrap; }
#thumb { width: 160px; border: 1px solid #bbb; }
#mask { border: 1px solid #bbb; cursor: crosshair; display: block; width: 640px; height: 480px; }
.pick-L { color: #1a8f2c; } .pick-F { color: #d2691e; } .pick-R { color: #7b3fb4; }
.warn { color: #b00020; }
button { padding: 4px 10px; }
table.picks td { padding: 1px 10px 1px 0; }
</style></head>
<body>
<h1>torsobench annotate: <span id="patient"></span></h1>
<p class="help">Click the curve (or press &larr; / &rarr;) to browse the frames, and make the
shown frame a pose with its button. Choose a mask, then paint (or erase) it with the mouse over
the depth map of its frame. <b>Save</b> downloads <code>poses.yaml</code> (for
<code>annotations/</code>) and the four masks (for <code>annotations/masks/</code>).</p>
<section id="browse">
<canvas id="curve" width="1000" height="180"></canvas>
<div class="row">
  <img id="thumb" alt="colour frame">
  <div><div id="frameinfo"></div>
    <button id="pick-left" class="pick-L">Left pose = this frame</button>
    <button id="pick-frontal" class="pick-F">Frontal pose = this frame</button>
    <button id="pick-right" class="pick-R">Right pose = this frame</button>
    <div><label>Interval half-width (frame ids) <input id="halfwidth" type="number" min="0"
      style="width: 5em"></label></div></div>
  <table class="picks" id="picks"></table>
</div>
</section>
<section id="edit">
<div class="row">
  Mask: <span id="masknames"></span>
  &nbsp; Tool: <label><input type="radio" name="tool" value="paint" checked> paint</label>
  <label><input type="radio" name="tool" value="erase"> erase</label>
  &nbsp; <label>Brush radius <input id="brush" type="range" min="1" max="60" value="12"></label>
  <span id="brushpx"></span>
  <button id="reset-mask">Undo this mask's edits</button>
</div>
<div id="maskinfo"></div>
<canvas id="mask"></canvas>
</section>
<p><button id="save">Save poses.yaml and the four masks</button> <span id="status"></span></p>
<script type="application/json" id="data">@DATA@</script>
<script>
'use strict';
const D = JSON.parse(document.getElementById('data').textContent);
const VIEWS = ['left', 'frontal', 'right'], LETTERS = ['L', 'F', 'R'];
const COLOURS = ['#1a8f2c', '#d2691e', '#7b3fb4'];
const MASKS = ['wPC_F', 'rPC_F', 'rPC_R', 'rPC_L'];
const MASK_VIEW = {wPC_F: 1, rPC_F: 1, rPC_R: 2, rPC_L: 0};
const W = D.width, H = D.height, N = D.frames.length;
const state = {
  current: 0, picks: D.picks.slice(), intervals: D.intervals.map(x => x.slice()),
  halfWidth: D.half_width, mask: 'rPC_F', masks: {}, loaded: {}, madeOn: {}, edited: {},
};
const indexOf = id => D.frames.findIndex(f => f.id === id);
const $ = id => document.getElementById(id);

// --- the curve and the frame browser ------------------------------------------------------
const curve = $('curve'), cctx = curve.getContext('2d');
const MARGIN = 30;
const frameX = i => MARGIN + (N > 1 ? i / (N - 1) : 0.5) * (curve.width - 2 * MARGIN);
function drawCurve() {
  cctx.clearRect(0, 0, curve.width, curve.height);
  const series = [D.curve.raw, D.curve.smoothed].filter(s => s && s.length === N);
  const all = series.flat().filter(v => v !== null);
  const lo = Math.min(...all), hi = Math.max(...all, lo + 1);
  const y = v => curve.height - 20 - (v - lo) / (hi - lo) * (curve.height - 40);
  const line = (s, colour, width, dash) => {
    cctx.beginPath(); cctx.strokeStyle = colour; cctx.lineWidth = width; cctx.setLineDash(dash || []);
    let started = false;
    s.forEach((v, i) => { if (v === null) return; if (started) cctx.lineTo(frameX(i), y(v));
      else { cctx.moveTo(frameX(i), y(v)); started = true; } });
    cctx.stroke(); cctx.setLineDash([]);
  };
  if (D.curve.raw.length === N) line(D.curve.raw, '#bbb', 1);
  if (D.curve.smoothed.length === N) line(D.curve.smoothed, '#1f5fbf', 2);
  if (D.curve.level !== null) line(new Array(N).fill(D.curve.level), '#0a8cff', 1, [5, 4]);
  if (D.automatic) D.automatic.forEach(id => { const i = indexOf(id); if (i < 0) return;
    cctx.fillStyle = '#888'; cctx.beginPath(); cctx.moveTo(frameX(i), curve.height - 14);
    cctx.lineTo(frameX(i) - 5, curve.height - 4); cctx.lineTo(frameX(i) + 5, curve.height - 4); cctx.fill(); });
  state.picks.forEach((id, v) => { const i = indexOf(id); if (i < 0) return;
    cctx.fillStyle = COLOURS[v]; cctx.fillRect(frameX(i) - 1.5, 0, 3, curve.height - 16);
    cctx.fillText(LETTERS[v], frameX(i) + 3, 12); });
  cctx.fillStyle = '#000'; cctx.fillRect(frameX(state.current) - 0.5, 0, 1, curve.height);
  cctx.fillStyle = '#555';
  cctx.fillText(D.curve.what + (D.automatic ? ' (grey marks: the automatic picks)' : ''), MARGIN, curve.height - 4);
}
function showFrame(i) {
  state.current = Math.max(0, Math.min(N - 1, i));
  const f = D.frames[state.current];
  $('thumb').src = f.thumb;
  $('frameinfo').textContent = `frame ${state.current + 1} of ${N}: depth id ${f.id}, ${f.t} ms`;
  drawCurve();
}
curve.addEventListener('mousedown', e => {
  const r = curve.getBoundingClientRect();
  const x = (e.clientX - r.left) * curve.width / r.width;
  showFrame(Math.round((x - MARGIN) / (curve.width - 2 * MARGIN) * (N - 1)));
});
document.addEventListener('keydown', e => {
  if (e.target.tagName === 'INPUT' && e.target.type === 'number') return;
  if (e.key === 'ArrowLeft') showFrame(state.current - 1);
  if (e.key === 'ArrowRight') showFrame(state.current + 1);
});
function showPicks() {
  $('picks').innerHTML = '';
  VIEWS.forEach((name, v) => {
    const tr = document.createElement('tr');
    const iv = state.intervals[v];
    tr.innerHTML = `<td class="pick-${LETTERS[v]}">${name}</td><td>frame ${state.picks[v]}</td>` +
        `<td>interval [${iv[0]}, ${iv[1]}]</td>`;
    $('picks').appendChild(tr);
  });
}
function pick(v) {
  const id = D.frames[state.current].id;
  state.picks[v] = id;
  state.intervals[v] = [id - state.halfWidth, id + state.halfWidth];
  showPicks(); drawCurve(); drawMask();
}
VIEWS.forEach((name, v) => $('pick-' + name).addEventListener('click', () => pick(v)));
$('halfwidth').value = state.halfWidth;
$('halfwidth').addEventListener('change', () => {
  const h = Math.max(0, Math.round(Number($('halfwidth').value) || 0));
  state.halfWidth = h; $('halfwidth').value = h;
  state.picks.forEach((id, v) => { state.intervals[v] = [id - h, id + h]; });
  showPicks();
});

// --- the mask editor ----------------------------------------------------------------------
const mcanvas = $('mask'), mctx = mcanvas.getContext('2d');
mcanvas.width = W; mcanvas.height = H;
const backgrounds = {};
function background(id) {
  if (!backgrounds[id]) {
    const img = new Image();
    img.onload = () => drawMask();
    img.src = D.frames[indexOf(id)].depth;
    backgrounds[id] = img;
  }
  return backgrounds[id];
}
function drawMask() {
  const name = state.mask, v = MASK_VIEW[name], id = state.picks[v];
  const img = background(id);
  mctx.fillStyle = '#000'; mctx.fillRect(0, 0, W, H);
  if (img.complete && img.naturalWidth) mctx.drawImage(img, 0, 0, W, H);
  const under = mctx.getImageData(0, 0, W, H), px = under.data, m = state.masks[name];
  for (let k = 0; k < W * H; ++k) {
    if (!m[k]) continue;
    px[4 * k] = Math.round(0.55 * px[4 * k] + 0.45 * 255);
    px[4 * k + 1] = Math.round(0.55 * px[4 * k + 1]);
    px[4 * k + 2] = Math.round(0.55 * px[4 * k + 2]);
  }
  mctx.putImageData(under, 0, 0);
  let text = `${name}: the ${VIEWS[v]} view's mask, shown over depth frame ${id}. `;
  if (state.madeOn[name] === null) text += 'No mask was given: it starts empty. ';
  else if (state.madeOn[name] !== id) text += `<span class="warn">It was made on frame ${state.madeOn[name]}: edit it to fit this frame.</span> `;
  if (state.edited[name]) text += '(edited)';
  $('maskinfo').innerHTML = text;
}
MASKS.forEach(name => {
  const label = document.createElement('label');
  label.innerHTML = `<input type="radio" name="maskname" value="${name}"> ${name} `;
  $('masknames').appendChild(label);
  const input = label.querySelector('input');
  input.checked = name === state.mask;
  input.addEventListener('change', () => { state.mask = name; drawMask(); });
});
const brush = () => Number($('brush').value);
$('brush').addEventListener('input', () => { $('brushpx').textContent = brush() + ' px'; });
$('brushpx').textContent = brush() + ' px';
function stamp(x, y, value) {
  const m = state.masks[state.mask], r = brush();
  for (let yy = Math.max(0, Math.floor(y - r)); yy <= Math.min(H - 1, Math.ceil(y + r)); ++yy)
    for (let xx = Math.max(0, Math.floor(x - r)); xx <= Math.min(W - 1, Math.ceil(x + r)); ++xx)
      if ((xx - x) * (xx - x) + (yy - y) * (yy - y) <= r * r) m[yy * W + xx] = value;
}
let stroke = null;
function maskPoint(e) {
  const r = mcanvas.getBoundingClientRect();
  return [(e.clientX - r.left) * W / r.width, (e.clientY - r.top) * H / r.height];
}
function strokeTo(p) {
  const value = document.querySelector('input[name=tool]:checked').value === 'paint' ? 255 : 0;
  const [x0, y0] = stroke, [x1, y1] = p;
  const steps = Math.max(1, Math.ceil(Math.hypot(x1 - x0, y1 - y0) / Math.max(1, brush() / 2)));
  for (let s = 1; s <= steps; ++s) stamp(x0 + (x1 - x0) * s / steps, y0 + (y1 - y0) * s / steps, value);
  stroke = p; state.edited[state.mask] = true; drawMask();
}
mcanvas.addEventListener('mousedown', e => { if (e.button !== 0) return; stroke = maskPoint(e); strokeTo(stroke); });
mcanvas.addEventListener('mousemove', e => { if (stroke && (e.buttons & 1)) strokeTo(maskPoint(e)); });
window.addEventListener('mouseup', () => { stroke = null; });
$('reset-mask').addEventListener('click', () => {
  state.masks[state.mask] = state.loaded[state.mask].slice(); state.edited[state.mask] = false; drawMask();
});
function loadMask(name) {
  return new Promise((resolve, reject) => {
    state.madeOn[name] = D.masks[name] ? D.picks[MASK_VIEW[name]] : null;
    if (!D.masks[name]) { state.loaded[name] = new Uint8Array(W * H); return resolve(); }
    const img = new Image();
    img.onload = () => {
      const c = document.createElement('canvas'); c.width = W; c.height = H;
      const ctx = c.getContext('2d'); ctx.drawImage(img, 0, 0);
      const px = ctx.getImageData(0, 0, W, H).data, m = new Uint8Array(W * H);
      for (let k = 0; k < W * H; ++k) m[k] = px[4 * k] > 127 ? 255 : 0;
      state.loaded[name] = m; resolve();
    };
    img.onerror = () => reject(new Error(name + ': the embedded mask does not decode'));
    img.src = D.masks[name];
  });
}

// --- saving: the dataset's own formats ----------------------------------------------------
const CRC = (() => { const t = new Uint32Array(256);
  for (let n = 0; n < 256; ++n) { let c = n; for (let k = 0; k < 8; ++k) c = c & 1 ? 0xedb88320 ^ (c >>> 1) : c >>> 1; t[n] = c >>> 0; }
  return t; })();
function crc32(bytes) { let c = 0xffffffff; for (const b of bytes) c = CRC[(c ^ b) & 255] ^ (c >>> 8); return (c ^ 0xffffffff) >>> 0; }
function chunk(type, body) {
  const out = new Uint8Array(12 + body.length), dv = new DataView(out.buffer);
  dv.setUint32(0, body.length);
  for (let k = 0; k < 4; ++k) out[4 + k] = type.charCodeAt(k);
  out.set(body, 8);
  dv.setUint32(8 + body.length, crc32(out.subarray(4, 8 + body.length)));
  return out;
}
// An 8-bit greyscale PNG (colour type 0), rows unfiltered, zlib from the browser's deflate.
async function greyPng(mask) {
  const raw = new Uint8Array((W + 1) * H);
  for (let y = 0; y < H; ++y) raw.set(mask.subarray(y * W, (y + 1) * W), y * (W + 1) + 1);
  const zlib = new Uint8Array(await new Response(
      new Blob([raw]).stream().pipeThrough(new CompressionStream('deflate'))).arrayBuffer());
  const ihdr = new Uint8Array(13), dv = new DataView(ihdr.buffer);
  dv.setUint32(0, W); dv.setUint32(4, H); ihdr[8] = 8; ihdr[9] = 0;
  return new Blob([new Uint8Array([137, 80, 78, 71, 13, 10, 26, 10]), chunk('IHDR', ihdr),
                   chunk('IDAT', zlib), chunk('IEND', new Uint8Array(0))], {type: 'image/png'});
}
function posesYaml() {
  let s = '# Depth frame ids. intervals: where each pose holds; manual: an annotator\'s picks.\n' +
      '# Written by the torsobench annotation page.\nintervals:\n';
  VIEWS.forEach((name, v) => { s += `  ${name}: [${state.intervals[v][0]}, ${state.intervals[v][1]}]\n`; });
  s += 'manual:\n';
  VIEWS.forEach((name, v) => { s += `  ${name}: ${state.picks[v]}\n`; });
  return s;
}
function download(name, blob) {
  const a = document.createElement('a');
  a.href = URL.createObjectURL(blob); a.download = name;
  document.body.appendChild(a); a.click(); a.remove();
  setTimeout(() => URL.revokeObjectURL(a.href), 60000);
}
$('save').addEventListener('click', async () => {
  try {
    download('poses.yaml', new Blob([posesYaml()], {type: 'text/yaml'}));
    for (const name of MASKS) download(name + '.png', await greyPng(state.masks[name]));
    $('status').textContent = 'Saved: poses.yaml goes to annotations/, the four PNGs to annotations/masks/ (then run torsobench inspect).';
  } catch (err) {
    $('status').innerHTML = '<span class="warn">Not saved: ' + err.message + '</span>';
  }
});

// --- start --------------------------------------------------------------------------------
$('patient').textContent = `${D.patient} (picks: ${D.picks_from})`;
window.tbPage = {ready: false, state, frameX, indexOf, frameId: i => D.frames[i].id, posesYaml};
Promise.all(MASKS.map(loadMask)).then(() => {
  MASKS.forEach(name => { state.masks[name] = state.loaded[name].slice(); state.edited[name] = false; });
  const f = indexOf(state.picks[1]);
  showFrame(f < 0 ? 0 : f); showPicks(); drawMask();
  window.tbPage.ready = true;
}, err => { $('status').innerHTML = '<span class="warn">' + err.message + '</span>'; });
</script>
</body></html>
)TBPAGE";
}  // namespace tb::reports
