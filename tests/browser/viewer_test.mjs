// The turntable page as a user meets it, in headless Chromium (Debian's /usr/bin/chromium):
// turning with keys, sliders and drag, the paths toggle, recolouring and hiding a part in every
// view, and downloading the edited family as a zip. Usage: node viewer_test.mjs OUT_DIR SHOT_DIR
import { chromium } from "playwright-core";
import { readFileSync, mkdirSync } from "node:fs";
import { resolve } from "node:path";

const [outDir, shotDir] = process.argv.slice(2).map((p) => resolve(p));
mkdirSync(shotDir, { recursive: true });
let passed = 0, failed = 0;
function check(ok, what) { if (ok) passed++; else { failed++; console.log("FAIL: " + what); } }

const browser = await chromium.launch({
  executablePath: "/usr/bin/chromium",
  args: ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
         "--disable-background-networking", "--disable-component-update", "--disable-sync"],
});
try {
  const page = await browser.newPage({ viewport: { width: 1280, height: 800 } });
  const errors = [];
  page.on("pageerror", (e) => errors.push(String(e)));
  page.on("console", (m) => { if (m.type() === "error") errors.push(m.text()); });
  await page.goto("file://" + outDir + "/index.html");
  const manifest = JSON.parse(readFileSync(outDir + "/manifest.json", "utf8"));
  const stats = () => page.textContent("#stats");
  // Page-side helper: rasterize a view SVG (as the page holds it) into RGBA pixels.
  await page.evaluate(() => {
    window.rasterize = async (svg) => {
      const img = new Image();
      img.src = "data:image/svg+xml;charset=utf-8," + encodeURIComponent(new XMLSerializer().serializeToString(svg));
      await img.decode();
      const c = document.createElement("canvas");
      c.width = c.height = manifest.size;
      const ctx = c.getContext("2d");
      ctx.drawImage(img, 0, 0, c.width, c.height);
      return ctx.getImageData(0, 0, c.width, c.height).data;
    };
  });
  check((await stats()).startsWith("view 0:"), "starts on view 0");
  check(await page.locator("#view svg path").count() === manifest.views[0].paths, "view 0 shows its paths");
  const drawn = await page.evaluate(async () => {
    const px = await rasterize(document.querySelector("#view svg"));
    let n = 0;
    for (let k = 3; k < px.length; k += 4) n += px[k] > 0;
    return n;
  });
  check(drawn > 1000, "the first view draws non-blank pixels (" + drawn + ")");
  await page.screenshot({ path: shotDir + "/viewer.png" });

  await page.keyboard.press("ArrowRight");
  check((await stats()).includes("yaw 15°"), "ArrowRight turns to yaw 15: " + (await stats()));
  await page.keyboard.press("ArrowUp");
  check((await stats()).includes("pitch 45°"), "ArrowUp goes to pitch 45: " + (await stats()));
  await page.fill("#pitch", "0");
  await page.dispatchEvent("#pitch", "input");
  await page.fill("#yaw", "90");
  await page.dispatchEvent("#yaw", "input");
  check((await stats()).includes("yaw 90°, pitch 0°"), "sliders choose yaw 90 / pitch 0: " + (await stats()));

  const box = await page.locator("#view").boundingBox();
  await page.mouse.move(box.x + box.width / 2, box.y + box.height / 2);
  await page.mouse.down();
  await page.mouse.move(box.x + box.width / 2 - 45, box.y + box.height / 2, { steps: 5 });
  await page.mouse.up();
  check((await stats()).includes("yaw 135°"), "dragging 45 px turns by 45 degrees: " + (await stats()));

  await page.check("#paths");
  check(await page.locator("#view.outline").count() === 1, "paths toggle outlines the view");
  await page.uncheck("#paths");

  // Recolour the first body: in three views where it is visible its pixels, and only its
  // pixels, change (antialiased pixels next to it may blend).
  const first = manifest.parts.find((p) => p.role === "body");
  const seen = manifest.views.map((v, i) => v.parts_visible.includes(first.id) ? i : -1).filter((i) => i >= 0).slice(0, 3);
  check(seen.length === 3, "the recoloured part is visible in three views");
  await page.evaluate(async (ids) => { window.before = []; for (const i of ids) window.before[i] = await rasterize(views[i].doc.documentElement); }, seen);
  const row = page.locator(`#parts .row[data-part="${first.id}"]`);
  await row.locator("input[type=color]").fill("#00ff00");
  const fills = await page.evaluate((id) => views.map((v) => [...v.doc.querySelectorAll(`[data-part="${id}"] path`)]
    .every((p) => p.getAttribute("fill") === "#00ff00")), first.id);
  check(fills.every(Boolean), "recolouring a part reaches every view");
  const diffs = await page.evaluate(async (ids) => {
    const out = [];
    for (const i of ids) {
      const a = window.before[i], b = await rasterize(views[i].doc.documentElement), size = manifest.size;
      const green = (k) => b[k] < 90 && b[k + 1] > 160 && b[k + 2] < 90;
      let changed = 0, stray = 0;
      for (let k = 0; k < a.length; k += 4) {
        if (Math.abs(a[k] - b[k]) + Math.abs(a[k + 1] - b[k + 1]) + Math.abs(a[k + 2] - b[k + 2]) + Math.abs(a[k + 3] - b[k + 3]) < 6) continue;
        changed++;
        if (green(k)) continue;
        // Partly covered pixels of the part (slivers, antialiasing) move towards the new colour.
        const dist = (c, k) => Math.abs(c[k]) + Math.abs(c[k + 1] - 255) + Math.abs(c[k + 2]);
        if (dist(b, k) < dist(a, k)) continue;
        const p = k / 4, x = p % size, y = (p - x) / size;
        let near = false;  // an antialiased pixel at the part's edge, or where it runs 2 px under a part in front
        for (let dy = -3; dy <= 3 && !near; dy++) for (let dx = -3; dx <= 3 && !near; dx++) {
          const xx = x + dx, yy = y + dy;
          if (xx >= 0 && yy >= 0 && xx < size && yy < size && green((yy * size + xx) * 4)) near = true;
        }
        if (!near) stray++;
      }
      out.push({ view: i, changed, stray });
    }
    return out;
  }, seen);
  for (const d of diffs) {
    check(d.changed > 50, `view ${d.view}: recolouring changes the part's pixels (${d.changed})`);
    check(d.stray === 0, `view ${d.view}: recolouring changes nothing else (${d.stray} stray pixels)`);
  }
  // Hiding it removes it: no green pixel is left in those views.
  await row.locator("input[type=checkbox]").uncheck();
  const left = await page.evaluate(async (ids) => {
    let n = 0;
    for (const i of ids) { const b = await rasterize(views[i].doc.documentElement); for (let k = 0; k < b.length; k += 4) n += b[k] < 90 && b[k + 1] > 160 && b[k + 2] < 90 && b[k + 3] > 200; }
    return n;
  }, seen);
  check(left === 0, "hiding the part removes its pixels (" + left + " left)");
  await row.locator("input[type=checkbox]").check();
  const last = manifest.parts[manifest.parts.length - 1];
  await page.locator(`#parts .row[data-part="${last.id}"] input[type=checkbox]`).uncheck();
  const hidden = await page.evaluate((id) => views.every((v) => [...v.doc.querySelectorAll(`[data-part="${id}"]`)]
    .every((g) => g.style.display === "none")), last.id);
  check(hidden, "hiding a part reaches every view");
  await page.screenshot({ path: shotDir + "/viewer-edited.png" });

  const [download] = await Promise.all([page.waitForEvent("download"), page.click("#download")]);
  const zipPath = shotDir + "/family.zip";
  await download.saveAs(zipPath);
  const zip = readFileSync(zipPath);
  check(zip.subarray(0, 2).toString() === "PK", "download is a zip");
  const entries = zip.toString("latin1").split("PK\x01\x02").length - 1;
  check(entries === manifest.views.length, `zip holds every view (${entries})`);
  check(zip.toString("latin1").includes("#00ff00"), "zip holds the edited colour");

  await page.click("#play");
  const before = await stats();
  await page.waitForTimeout(600);
  check((await stats()) !== before, "play spins the turntable");
  await page.click("#play");

  // A phone-sized screen still shows the view.
  await page.setViewportSize({ width: 390, height: 844 });
  const phone = await page.locator("#view").boundingBox();
  check(phone.width > 300 && phone.x + phone.width <= 390, "view fits a phone screen");
  await page.screenshot({ path: shotDir + "/viewer-phone.png", fullPage: true });
  // turntable.svg plays: the visible frame changes over time.
  await page.goto("file://" + outDir + "/turntable.svg");
  const frame = () => page.evaluate(() => [...document.querySelectorAll("svg > g")].findIndex((g) => getComputedStyle(g).visibility === "visible"));
  const f0 = await frame();
  await page.waitForTimeout(450);
  const f1 = await frame();
  check(f0 >= 0 && f1 >= 0 && f0 !== f1, `turntable.svg animates (frame ${f0} -> ${f1})`);
  check(errors.length === 0, "no page or console errors: " + errors.join("; "));
} finally {
  await browser.close();
}
console.log(`browser: ${passed} passed, ${failed} failed`);
process.exit(failed ? 1 : 0);
