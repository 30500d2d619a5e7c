// The README's screenshot: the swing's page at t = 6 s, written to docs/figures/viewer/swing.png.
//
//   node screenshot.mjs [--dragline PATH]
import { execFileSync } from "node:child_process";
import { mkdtempSync, mkdirSync, rmSync, statSync } from "node:fs";
import { tmpdir } from "node:os";
import { join, resolve } from "node:path";
import { fileURLToPath } from "node:url";
import { launch, open } from "./viewer-test.mjs";

const repo = resolve(fileURLToPath(new URL(".", import.meta.url)), "../..");
const i = process.argv.indexOf("--dragline");
const dragline = resolve(i > 0 ? process.argv[i + 1] : join(repo, "target/debug/dragline"));
const dir = mkdtempSync(join(tmpdir(), "dragline-shot-")), file = join(dir, "swing.html");
execFileSync(dragline, ["view", "models/dragline_swing.loop", "--t-end", "10", "--dt", "0.05", "--out", file], { cwd: repo, stdio: "pipe" });
const { context, close } = await launch();
const { page, problems } = await open(context, file);
if (problems.length) throw new Error(problems.join("\n"));
await page.setViewportSize({ width: 1100, height: 760 });
await page.locator("#dv-slider").fill("120");
const out = join(repo, "docs/figures/viewer/swing.png");
mkdirSync(join(repo, "docs/figures/viewer"), { recursive: true });
await page.screenshot({ path: out });
await close();
rmSync(dir, { recursive: true, force: true });
console.log(`${out}: ${(statSync(out).size / 1024).toFixed(0)} kB`);
