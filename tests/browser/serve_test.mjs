// The page of `svg360 serve` as a designer meets it, in headless Chromium: upload a dev SVG
// through the file input, wait for its views, drag the turntable, move a part's thickness
// slider and check that the yaw-90 view widens (in pixels), recolour a part, undo, download the
// zip and check its files. Usage: node serve_test.mjs URL SVG SHOT_DIR
import { chromium } from "playwright-core";
import { mkdirSync, writeFileSync } from "node:fs";
import { execFileSync } from "node:child_process";

const [url, svg, shotDir] = process.argv.slice(2);
mkdirSync(shotDir, { recursive: true });
let passed = 0, failed = 0;
function check(ok, what) { if (ok) passed++; else { failed++; console.log("FAIL: " + what); } console.log((ok ? "ok   " : "FAIL ") + what); }

const browser = await chromium.launch({
  executablePath: "/usr/bin/chromium",
  args: ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
         "--disable-background-networking", "--disable-component-update", "--disable-sync"],
});
try {
  const context = await browser.newContext({ viewport: { width: 1400, height: 900 }, acceptDownloads: true });
  const page = await context.newPage();
  const errors = [];
  page.on("pageerror", (e) => errors.push(String(e)));
  page.on("console", (m) => { if (m.type() === "error") errors.push(m.text()); });
  await page.goto(url);
  await page.waitForFunction(() => window.svg360Ready === true);
  // Page-side helper: the width in pixels of what the shown view draws (columns with alpha).
  await page.evaluate(() => {
    window.drawnWidth = async () => {
      const svg = document.querySelector("#view svg");
      const img = new Image();
      img.src = "data:image/svg+xml;charset=utf-8," + encodeURIComponent(new XMLSerializer().serializeToString(svg));
      await img.decode();
      const c = document.createElement("canvas");
      c.width = c.height = 256;
      const ctx = c.getContext("2d");
      ctx.drawImage(img, 0, 0, 256, 256);
      const px = ctx.getImageData(0, 0, 256, 256).data;
      let columns = 0;
      for (let x = 0; x < 256; x++) {
        let any = false;
        for (let y = 0; y < 256 && !any; y++) any = px[(y * 256 + x) * 4 + 3] > 0;
        columns += any;
      }
      return columns;
    };
  });
  const revision = () => page.evaluate(() => +(document.querySelector("#view").dataset.revision || 0));
  const waitRevision = async (not) => {
    await page.waitForFunction((r) => +(document.querySelector("#view").dataset.revision || 0) !== r &&
                                     +(document.querySelector("#view").dataset.revision || 0) > 0, not, { timeout: 60000 });
    return revision();
  };
  const turnTo = (yaw) => page.evaluate((y) => { const s = document.querySelector("#yaw"); s.value = String(y); s.dispatchEvent(new Event("input")); }, yaw);

  // 1. upload through the file input; the views appear.
  await page.setInputFiles("#file", svg);
  const r1 = await waitRevision(0);
  check(r1 === 1, "the upload's first revision is on the page (" + r1 + ")");
  check(await page.locator("#library li").count() === 1, "the library lists the family");
  check(await page.locator("#view svg path").count() > 3, "view 0 shows paths");
  check(await page.locator("#parts .part").count() > 1, "the parts panel lists the parts");
  await page.screenshot({ path: shotDir + "/serve-uploaded.png" });

  // 2. drag the turntable: the shown view turns.
  const box = await page.locator("#view").boundingBox();
  await page.mouse.move(box.x + box.width / 2, box.y + box.height / 2);
  await page.mouse.down();
  await page.mouse.move(box.x + box.width / 2 - 150, box.y + box.height / 2, { steps: 8 });
  await page.mouse.up();
  const yawAfterDrag = await page.evaluate(() => +document.querySelector("#view").dataset.yaw);
  check(yawAfterDrag >= 60 && yawAfterDrag <= 120, "dragging 150 px turns the family to yaw " + yawAfterDrag);

  // 3. the thickness slider of the largest body: the yaw-90 view widens.
  await turnTo(90);
  const before = await page.evaluate(() => drawnWidth());
  const part = await page.evaluate(() => {
    const body = [...document.querySelectorAll("#parts .part")].find((d) => d.querySelector(".depth"));
    return body ? body.dataset.part : null;
  });
  check(part !== null, "a body part has a thickness slider (" + part + ")");
  await page.evaluate((p) => {
    const s = document.querySelector('#parts .part[data-part="' + p + '"] .depth');
    s.value = "1";  // x2
    s.dispatchEvent(new Event("input"));
    s.dispatchEvent(new Event("change"));
  }, part);
  const r2 = await waitRevision(r1);
  await turnTo(90);
  const after = await page.evaluate(() => drawnWidth());
  check(r2 === 2, "the thickness change is revision 2 (" + r2 + ")");
  check(after > before * 1.15, "thickness x2 widens the yaw-90 view: " + before + " -> " + after + " px");
  await page.screenshot({ path: shotDir + "/serve-thicker.png" });

  // 4. recolour that part: its paths in the shown view take the colour.
  await turnTo(0);
  await page.evaluate((p) => {
    const c = document.querySelector('#parts .part[data-part="' + p + '"] .fill');
    c.value = "#ff00aa";
    c.dispatchEvent(new Event("change"));
  }, part);
  const r3 = await waitRevision(r2);
  const fills = await page.evaluate((p) => {
    const g = [...document.querySelectorAll("#view svg g")].find((n) => n.getAttribute("data-part") === p || n.id === "part-" + p);
    return g ? [...g.querySelectorAll("path")].map((q) => q.getAttribute("fill")) : [];
  }, part);
  check(r3 === 3 && fills.length > 0 && fills.includes("#ff00aa"), "recolouring reaches the view (" + fills.slice(0, 3).join(",") + ")");
  const manifestColour = await page.evaluate((p) => document.querySelector('#parts .part[data-part="' + p + '"] .fill').value, part);
  check(manifestColour === "#ff00aa", "the part's colour control shows the new colour");

  // 5. download the zip: the family's files under one folder.
  const [download] = await Promise.all([page.waitForEvent("download"), page.click("#dl-zip")]);
  const zipPath = shotDir + "/family.zip";
  await download.saveAs(zipPath);
  const listing = execFileSync("unzip", ["-Z1", zipPath]).toString().split("\n").filter(Boolean);
  check(listing.some((f) => /\/manifest\.json$/.test(f)) && listing.filter((f) => /\/views\/.*\.svg$/.test(f)).length === 51,
        "the zip holds manifest.json and 51 view SVGs (" + listing.length + " files)");
  const zipManifest = JSON.parse(execFileSync("unzip", ["-p", zipPath, listing.find((f) => /\/manifest\.json$/.test(f))]).toString());
  check(zipManifest.parts.find((p) => p.id === part).color === "#ff00aa", "the zip's manifest has the recolour");

  // 6. undo: back to revision 2's colours.
  await page.click("#undo");
  const r4 = await waitRevision(r3);
  check(r4 === 2, "undo goes back to revision 2 (" + r4 + ")");
  const timings = await page.evaluate(() => window.svg360Timings);
  writeFileSync(shotDir + "/timings.json", JSON.stringify(timings));
  console.log("timings (ms): " + JSON.stringify(timings));
  check(errors.length === 0, "no console errors (" + errors.join(" | ") + ")");
} finally {
  await browser.close();
}
console.log(passed + " passed, " + failed + " failed");
process.exit(failed ? 1 : 0);
