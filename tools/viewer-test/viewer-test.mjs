// The viewer in a real browser: writes `dragline view` pages for every shipped model, opens
// each in the system Chromium (headless, through playwright-core: no browser download), and
// fails on any JavaScript error, failed request or request other than the page itself. It
// moves the slider and checks the decoded screenshots: the drawing is not empty, and the point
// that travels farthest is drawn where the page puts it at two times, which differ.
//
//   node viewer-test.mjs [--dragline PATH] [--chromium PATH] [--keep DIR]
import { chromium } from "playwright-core";
import { execFileSync } from "node:child_process";
import { mkdtempSync, readdirSync, rmSync, mkdirSync, statSync } from "node:fs";
import { tmpdir } from "node:os";
import { join, resolve, basename } from "node:path";
import { pathToFileURL, fileURLToPath } from "node:url";
import { decodePng, inked, colourNear } from "./png.mjs";

const here = fileURLToPath(new URL(".", import.meta.url));
const repo = resolve(here, "../..");
const opt = (name, fallback) => { const i = process.argv.indexOf(name); return i > 0 ? process.argv[i + 1] : fallback; };
const dragline = resolve(opt("--dragline", join(repo, "target/debug/dragline")));
const executablePath = opt("--chromium", "/usr/bin/chromium");
const keep = opt("--keep", null);
const POINT = [217, 72, 15]; // the viewer's point colour, #d9480f
export const FLAGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage", "--no-first-run",
  "--disable-background-networking", "--disable-component-update", "--disable-sync", "--disable-quic"];

class Failed extends Error {}
const check = (ok, message) => { if (!ok) throw new Failed(message); };

export async function launch() {
  const profile = mkdtempSync(join(tmpdir(), "dragline-chromium-"));
  // a persistent context is how playwright takes a --user-data-dir of our own
  const context = await chromium.launchPersistentContext(profile, {
    executablePath, headless: true, args: FLAGS, viewport: { width: 1200, height: 900 }, deviceScaleFactor: 1,
  });
  return { context, close: async () => { await context.close(); rmSync(profile, { recursive: true, force: true }); } };
}

// Opens `file` in a new tab, failing on any error or request but the file's own (and, with
// `allowDir`, files in that directory: a report's figures).
export async function open(context, file, allowDir = null) {
  const url = pathToFileURL(file).href, problems = [];
  const allowed = (u) => u === url || (allowDir !== null && u.startsWith(pathToFileURL(allowDir).href + "/"));
  const page = await context.newPage();
  page.on("pageerror", (e) => problems.push(`JavaScript error: ${e.message}`));
  page.on("console", (m) => { if (m.type() === "error") problems.push(`console error: ${m.text()}`); });
  page.on("requestfailed", (r) => problems.push(`failed request: ${r.url()} (${r.failure()?.errorText})`));
  await page.route("**/*", (route) => {
    if (allowed(route.request().url())) return route.continue();
    problems.push(`request outside the page: ${route.request().url()}`);
    return route.abort();
  });
  const start = performance.now();
  await page.goto(url, { waitUntil: "load" });
  await page.waitForFunction(() => window.draglineViewer !== undefined, null, { timeout: 10000 });
  return { page, problems, openMs: performance.now() - start };
}

async function shot(page, selector) { return decodePng(await page.locator(selector).screenshot()); }
const state = (page) => page.evaluate(() => ({ frame: window.draglineViewer.frame(), view: window.draglineViewer.view() }));
const where = (page, id, i, f) => page.evaluate(([id, i, f]) => window.draglineViewer.screen(id, i, f), [id, i, f]);

async function slide(page, frame) {
  await page.locator("#dv-slider").fill(String(frame));
  const s = await state(page);
  check(s.frame === frame, `the slider set frame ${s.frame}, not ${frame}`);
}

// The point drawn at its place in the canvas `id` at `frame`.
async function pointDrawn(page, id, i, frame, what) {
  const img = await shot(page, "#" + id), p = await where(page, id, i, frame);
  check(inked(img) > 500, `${id}: the drawing is empty at ${what} (${inked(img)} inked pixels)`);
  check(colourNear(img, p[0], p[1], POINT), `${id}: no point drawn at (${p[0].toFixed(0)}, ${p[1].toFixed(0)}) at ${what}`);
  return p;
}

async function testModel(context, name, file) {
  const { page, problems, openMs } = await open(context, file);
  const D = await page.evaluate(() => window.draglineViewer.data);
  const N = D.t.length, out = [];
  try {
    if (N <= 1) {
      const text = await page.locator("#dv-message").innerText();
      check(await page.locator("#dv-message").isVisible() && /stopped at its start/.test(text), `no stop message (found "${text}")`);
      out.push(`stops at its start; the page says: ${text.slice(0, 90)} ...`);
    } else {
      out.push(`${N} steps`);
      if (D.points.length) {
        out.push(D.spatial ? "3D" : "2D");
        // the point and time (of a few) that travel farthest on screen from frame 0
        const [k, i, far] = await page.evaluate((N) => {
          let best = [0, 0, -1];
          for (const s of [0.37, 0.5, 0.63, 0.8]) {
            const k = Math.round(s * (N - 1));
            window.draglineViewer.data.points.forEach((_, i) => {
              const a = window.draglineViewer.screen("dv-main", i, 0), b = window.draglineViewer.screen("dv-main", i, k);
              const d = Math.hypot(b[0] - a[0], b[1] - a[1]);
              if (d > best[2]) best = [k, i, d];
            });
          }
          return best;
        }, N);
        check(far > 4, `no point moves on screen (at most ${far.toFixed(1)} px)`);
        await slide(page, k);
        const pk = await pointDrawn(page, "dv-main", i, k, `frame ${k}`);
        await slide(page, 0);
        const p0 = await pointDrawn(page, "dv-main", i, 0, "frame 0");
        out.push(`point ${i} moved ${Math.hypot(pk[0] - p0[0], pk[1] - p0[1]).toFixed(0)} px (frame 0 -> ${k})`);
        if (D.spatial) out.push(...await spatial(page, i, k));
      } else {
        const k = Math.round(0.6 * (N - 1));
        const a = await page.locator(".dv-plot-canvas").first().screenshot();
        await slide(page, k);
        const b = await page.locator(".dv-plot-canvas").first().screenshot();
        let changed = 0;
        const da = decodePng(a).data, db = decodePng(b).data;
        for (let o = 0; o < da.length; o++) if (da[o] !== db[o]) changed++;
        check(changed > 0, "the plot cursor did not move with the slider");
        out.push(`no points (plots only), the cursor moved with the slider (${changed} bytes changed)`);
      }
      await keys(page, N);
      out.push(...await events(page, D));
    }
  } catch (e) {
    if (e instanceof Failed) problems.push(e.message); else throw e;
  }
  if (keep) await page.screenshot({ path: join(keep, name + ".png"), fullPage: true });
  await page.close();
  return { out, problems, openMs };
}

async function keys(page, N) {
  await page.locator("body").click({ position: { x: 2, y: 2 } });
  await page.keyboard.press("End");
  check((await state(page)).frame === N - 1, "End did not go to the last frame");
  await page.keyboard.press("Home");
  await page.keyboard.press("ArrowRight");
  check((await state(page)).frame === 1, "Home then ArrowRight did not give frame 1");
  await page.keyboard.press("Shift+ArrowRight");
  check((await state(page)).frame === Math.min(11, N - 1), "Shift+ArrowRight did not step by 10");
  await page.keyboard.press("Home");
  await page.keyboard.press(" ");
  await page.waitForFunction(() => window.draglineViewer.frame() > 0, null, { timeout: 5000 });
  await page.keyboard.press(" ");
}

async function spatial(page, i, k) {
  const out = [];
  await slide(page, k);
  const before = await where(page, "dv-main", i, k), box = await page.locator("#dv-main").boundingBox();
  const v0 = (await state(page)).view;
  await page.mouse.move(box.x + box.width / 2, box.y + box.height / 2);
  await page.mouse.down();
  await page.mouse.move(box.x + box.width / 2 + 120, box.y + box.height / 2 + 30, { steps: 6 });
  await page.mouse.up();
  const v1 = (await state(page)).view;
  check(v1.yaw !== v0.yaw && v1.pitch !== v0.pitch, "dragging did not orbit the 3D view");
  const orbited = await pointDrawn(page, "dv-main", i, k, "the orbited view");
  out.push(`orbit ${Math.hypot(orbited[0] - before[0], orbited[1] - before[1]).toFixed(0)} px`);
  await page.mouse.move(box.x + box.width / 2, box.y + box.height / 2);
  await page.mouse.wheel(0, -400);
  await page.waitForFunction((z) => window.draglineViewer.view().zoom > z, v1.zoom, { timeout: 3000 });
  const zoomed = await where(page, "dv-main", i, k);
  out.push(`zoom ${Math.hypot(zoomed[0] - orbited[0], zoomed[1] - orbited[1]).toFixed(0)} px`);
  for (const id of ["dv-top", "dv-side"]) await pointDrawn(page, id, i, k, `frame ${k}`);
  out.push("top and side drawn");
  return out;
}

// Each bound event listed, and its message shown at its time.
async function events(page, D) {
  const out = [], k = D.events.findIndex((e) => e.kind === "bound");
  if (k < 0) return out;
  await page.locator(`.dv-event[data-k="${k}"]`).click();
  const text = await page.locator("#dv-active").innerText();
  check(text.includes(D.events[k].message), `the bound event's message is not shown at its time (found "${text}")`);
  out.push(`bound event shown at ${D.events[k].t_start.toFixed(4)} s`);
  return out;
}

async function main() {
  const start = performance.now();
  const dir = keep ? resolve(keep) : mkdtempSync(join(tmpdir(), "dragline-view-"));
  mkdirSync(dir, { recursive: true });
  // `view` tracks, so only models with as many constraints as coordinates (`dof` 0)
  const tracks = (f) => JSON.parse(execFileSync(dragline, ["check", "--json", join("models", f)], { cwd: repo }).toString()).dof === 0;
  const models = readdirSync(join(repo, "models")).filter((f) => f.endsWith(".loop") && tracks(f)).sort();
  const { context, close } = await launch();
  let failed = 0;
  try {
    for (const f of models) {
      const name = basename(f, ".loop"), page = join(dir, name + ".html"), t = performance.now();
      execFileSync(dragline, ["view", join("models", f), "--t-end", "10", "--dt", "0.05", "--out", page], { cwd: repo, stdio: "pipe" });
      const r = await testModel(context, name, page);
      const ms = (performance.now() - t).toFixed(0), kb = (statSync(page).size / 1024).toFixed(0);
      if (r.problems.length) {
        failed++;
        console.log(`${name}: FAILED (${kb} kB) [${ms} ms]\n  ${r.problems.join("\n  ")}`);
      } else console.log(`${name}: ${r.out.join(", ")} (${kb} kB) [${ms} ms]`);
    }
    // the same viewer inside a report's index.html, beside its figures
    const rep = join(dir, "report"), t = performance.now();
    execFileSync(dragline, ["report", "models/fourbar.loop", "--t-end", "2", "--dt", "0.02", "--out", rep], { cwd: repo, stdio: "pipe" });
    const { page, problems } = await open(context, join(rep, "index.html"), rep);
    try {
      const N = await page.evaluate(() => window.draglineViewer.data.t.length);
      await slide(page, Math.round(0.37 * (N - 1)));
      await pointDrawn(page, "dv-main", 3, Math.round(0.37 * (N - 1)), "the report's viewer");
      const broken = await page.evaluate(() => [...document.images].filter((i) => !i.complete || i.naturalWidth === 0).map((i) => i.src));
      check(broken.length === 0, `figures not shown: ${broken.join(", ")}`);
    } catch (e) { if (e instanceof Failed) problems.push(e.message); else throw e; }
    const figures = await page.evaluate(() => document.images.length);
    await page.close();
    if (problems.length) { failed++; console.log(`report (fourbar): FAILED\n  ${problems.join("\n  ")}`); }
    else console.log(`report (fourbar): the viewer draws point 3 at its place, ${figures} figures shown [${(performance.now() - t).toFixed(0)} ms]`);
  } finally {
    await close();
    if (!keep) rmSync(dir, { recursive: true, force: true });
  }
  const s = ((performance.now() - start) / 1000).toFixed(1);
  if (failed) { console.log(`${failed} of ${models.length + 1} pages failed (${s} s)`); process.exit(1); }
  console.log(`all ${models.length} view pages and the report passed in ${s} s`);
}

if (process.argv[1] && resolve(process.argv[1]) === fileURLToPath(import.meta.url)) {
  main().catch((e) => { console.error(e); process.exit(1); });
}
