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
  await page.goto("file://" + outDir + "/index.html");
  const manifest = JSON.parse(readFileSync(outDir + "/manifest.json", "utf8"));
  const stats = () => page.textContent("#stats");
  check((await stats()).startsWith("view 0:"), "starts on view 0");
  check(await page.locator("#view svg path").count() === manifest.views[0].paths, "view 0 shows its paths");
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

  // Recolour the first body in every view, hide the last part everywhere.
  const first = manifest.parts.find((p) => p.role === "body");
  const row = page.locator(`#parts .row[data-part="${first.id}"]`);
  await row.locator("input[type=color]").fill("#00ff00");
  const fills = await page.evaluate((id) => views.map((v) => [...v.doc.querySelectorAll(`[data-part="${id}"] path`)]
    .every((p) => p.getAttribute("fill") === "#00ff00")), first.id);
  check(fills.every(Boolean), "recolouring a part reaches every view");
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
  check(errors.length === 0, "no page errors: " + errors.join("; "));
} finally {
  await browser.close();
}
console.log(`browser: ${passed} passed, ${failed} failed`);
process.exit(failed ? 1 : 0);
