// The Lottie export played by lottie-web (npm) in headless Chromium, with both of its renderers:
// no console error, and frame k (canvas pixels; the SVG renderer's element screenshot) matches
// librsvg's rendering of view k's SVG (alpha IoU >= 0.95, mean CIEDE2000 <= 2 where both are
// opaque). Usage: node lottie_test.mjs FAMILY_DIR LOTTIE_JSON REFERENCE_DIR SHOT_DIR
// (REFERENCE_DIR/STEM.png: rsvg-convert's rendering of views/STEM.svg at the family's size).
import { chromium } from "playwright-core";
import { readFileSync, mkdirSync, writeFileSync } from "node:fs";
import { resolve, basename, dirname } from "node:path";
import { fileURLToPath } from "node:url";

const [familyDir, lottiePath, referenceDir, shotDir] = process.argv.slice(2).map((p) => resolve(p));
mkdirSync(shotDir, { recursive: true });
const here = dirname(fileURLToPath(import.meta.url));
const player = resolve(here, "node_modules/lottie-web/build/player/lottie.min.js");
let passed = 0, failed = 0;
function check(ok, what) { if (ok) passed++; else { failed++; console.log("FAIL: " + what); } }

const manifest = JSON.parse(readFileSync(familyDir + "/manifest.json", "utf8"));
const animation = JSON.parse(readFileSync(lottiePath, "utf8"));
// The pitch-0 ring in yaw order, as svg360 writes the frames.
const ring = manifest.views.filter((v) => Math.abs(v.pitch) < 1e-9)
  .map((v) => ({ v, yaw: ((v.yaw % 360) + 360) % 360 })).sort((a, b) => a.yaw - b.yaw).map((e) => e.v);
for (const key of ["v", "fr", "ip", "op", "w", "h", "layers"]) check(key in animation, "the file has '" + key + "'");
check(animation.op === ring.length, `one frame per ring view (${animation.op} vs ${ring.length})`);
const size = animation.w;
const png = (path) => "data:image/png;base64," + readFileSync(path).toString("base64");

const browser = await chromium.launch({
  executablePath: "/usr/bin/chromium",
  args: ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
         "--disable-background-networking", "--disable-component-update", "--disable-sync"],
});
try {
  const page = await browser.newPage({ viewport: { width: size * 2 + 40, height: size + 40 } });
  const errors = [];
  page.on("pageerror", (e) => errors.push(String(e)));
  page.on("console", (m) => { if (m.type() === "error") errors.push(m.text()); });
  await page.setContent(`<!doctype html><body style="margin:0;background:transparent">
    <div id="canvas" style="position:absolute;left:0;top:0;width:${size}px;height:${size}px"></div>
    <div id="svg" style="position:absolute;left:${size + 20}px;top:0;width:${size}px;height:${size}px"></div></body>`);
  await page.addScriptTag({ path: player });
  await page.evaluate(`(${pageHelpers.toString()})()`);
  await page.evaluate((data) => {
    const common = { loop: false, autoplay: false, animationData: data };
    window.canvasPlayer = lottie.loadAnimation({ ...common, container: document.getElementById("canvas"), renderer: "canvas",
      rendererSettings: { clearCanvas: true, dpr: 1 } });
    window.svgPlayer = lottie.loadAnimation({ ...common, container: document.getElementById("svg"), renderer: "svg" });
  }, animation);
  let worstIou = 1, worstDeltaE = 0;
  for (let k = 0; k < ring.length; ++k) {
    const stem = basename(ring[k].file, ".svg");
    const reference = png(referenceDir + "/" + stem + ".png");
    const canvasMatch = await page.evaluate(async ([k, reference]) => {
      canvasPlayer.goToAndStop(k, true);
      const c = document.querySelector("#canvas canvas");
      return compare(c.getContext("2d").getImageData(0, 0, c.width, c.height).data, await pixels(reference, c.width));
    }, [k, reference]);
    await page.evaluate((k) => svgPlayer.goToAndStop(k, true), k);
    const shot = await page.locator("#svg").screenshot({ omitBackground: true });
    if (k === 0) writeFileSync(shotDir + "/lottie-web-svg-frame0.png", shot);
    const svgMatch = await page.evaluate(async ([shot, reference, size]) =>
      compare(await pixels(shot, size), await pixels(reference, size)), ["data:image/png;base64," + shot.toString("base64"), reference, size]);
    for (const [renderer, m] of [["canvas", canvasMatch], ["svg", svgMatch]]) {
      check(m.iou >= 0.95, `${renderer} frame ${k} (${stem}): alpha IoU ${m.iou.toFixed(4)} >= 0.95`);
      check(m.deltaE <= 2, `${renderer} frame ${k} (${stem}): mean dE00 ${m.deltaE.toFixed(3)} <= 2`);
      worstIou = Math.min(worstIou, m.iou);
      worstDeltaE = Math.max(worstDeltaE, m.deltaE);
    }
  }
  check(errors.length === 0, "no console error: " + errors.join(" | "));
  console.log(`lottie-web: ${ring.length} frames x 2 renderers of ${basename(lottiePath)}; worst alpha IoU ${worstIou.toFixed(4)}, ` +
              `worst mean dE00 ${worstDeltaE.toFixed(3)}`);
} finally {
  await browser.close();
}
console.log(`lottie-web test: ${passed} passed, ${failed} failed`);
process.exit(failed ? 1 : 0);

// Defined in the page: decoding a PNG to RGBA, and comparing two RGBA buffers.
function pageHelpers() {
  window.pixels = async (url, size) => {
    const img = new Image();
    img.src = url;
    await img.decode();
    const c = document.createElement("canvas");
    c.width = c.height = size;
    const ctx = c.getContext("2d");
    ctx.drawImage(img, 0, 0, size, size);
    return ctx.getImageData(0, 0, size, size).data;
  };
  const toLab = (r, g, b) => {
    const lin = (c) => { c /= 255; return c <= 0.04045 ? c / 12.92 : Math.pow((c + 0.055) / 1.055, 2.4); };
    const [R, G, B] = [lin(r), lin(g), lin(b)];
    const f = (t) => t > 216 / 24389 ? Math.cbrt(t) : (24389 / 27 * t + 16) / 116;
    const x = f((0.4124 * R + 0.3576 * G + 0.1805 * B) / 0.95047), y = f(0.2126 * R + 0.7152 * G + 0.0722 * B),
          z = f((0.0193 * R + 0.1192 * G + 0.9505 * B) / 1.08883);
    return [116 * y - 16, 500 * (x - y), 200 * (y - z)];
  };
  // CIEDE2000 (Sharma, Wu and Dalal 2005).
  const deltaE2000 = ([L1, a1, b1], [L2, a2, b2]) => {
    const rad = Math.PI / 180, C1 = Math.hypot(a1, b1), C2 = Math.hypot(a2, b2), Cm = (C1 + C2) / 2;
    const G = 0.5 * (1 - Math.sqrt(Cm ** 7 / (Cm ** 7 + 25 ** 7)));
    const A1 = a1 * (1 + G), A2 = a2 * (1 + G), c1 = Math.hypot(A1, b1), c2 = Math.hypot(A2, b2);
    const hue = (b, a) => { const h = Math.atan2(b, a) / rad; return h < 0 ? h + 360 : h; };
    const h1 = hue(b1, A1), h2 = hue(b2, A2);
    let dh = c1 * c2 === 0 ? 0 : h2 - h1;
    if (dh > 180) dh -= 360; else if (dh < -180) dh += 360;
    const dL = L2 - L1, dC = c2 - c1, dH = 2 * Math.sqrt(c1 * c2) * Math.sin(dh * rad / 2);
    const Lm = (L1 + L2) / 2, cm = (c1 + c2) / 2;
    let hm = h1 + h2;
    if (c1 * c2 !== 0) hm = Math.abs(h1 - h2) <= 180 ? hm / 2 : (hm < 360 ? (hm + 360) / 2 : (hm - 360) / 2);
    const T = 1 - 0.17 * Math.cos((hm - 30) * rad) + 0.24 * Math.cos(2 * hm * rad) + 0.32 * Math.cos((3 * hm + 6) * rad) -
              0.2 * Math.cos((4 * hm - 63) * rad);
    const SL = 1 + 0.015 * (Lm - 50) ** 2 / Math.sqrt(20 + (Lm - 50) ** 2), SC = 1 + 0.045 * cm, SH = 1 + 0.015 * cm * T;
    const RT = -2 * Math.sqrt(cm ** 7 / (cm ** 7 + 25 ** 7)) * Math.sin(60 * Math.exp(-(((hm - 275) / 25) ** 2)) * rad);
    return Math.sqrt((dL / SL) ** 2 + (dC / SC) ** 2 + (dH / SH) ** 2 + RT * (dC / SC) * (dH / SH));
  };
  // Alpha IoU at 128, and the mean CIEDE2000 of the colours where both are opaque (alpha >= 128;
  // the canvas's premultiplied pixels come back straight).
  window.compare = (got, want) => {
    let both = 0, either = 0, sum = 0;
    const cache = new Map();
    for (let i = 0; i < got.length; i += 4) {
      const a = got[i + 3] >= 128, b = want[i + 3] >= 128;
      if (a || b) either++;
      if (!(a && b)) continue;
      both++;
      const key = got[i] * 2 ** 40 + got[i + 1] * 2 ** 32 + got[i + 2] * 2 ** 24 + want[i] * 65536 + want[i + 1] * 256 + want[i + 2];
      let d = cache.get(key);
      if (d === undefined) {
        d = deltaE2000(toLab(got[i], got[i + 1], got[i + 2]), toLab(want[i], want[i + 1], want[i + 2]));
        cache.set(key, d);
      }
      sum += d;
    }
    return { iou: either ? both / either : 1, deltaE: both ? sum / both : 0 };
  };
}
