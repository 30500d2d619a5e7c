// How fast a viewer page opens and redraws (a measurement, not a test): for each run, the
// median and maximum of 5 loads (navigation to the first drawing), and the mean time to draw
// the page at another time (slider moves, 50 of them).
//
//   node open-time.mjs [--dragline PATH] [--chromium PATH]
import { execFileSync } from "node:child_process";
import { mkdtempSync, rmSync, statSync } from "node:fs";
import { tmpdir } from "node:os";
import { join, resolve } from "node:path";
import { fileURLToPath } from "node:url";
import { launch, open } from "./viewer-test.mjs";

const repo = resolve(fileURLToPath(new URL(".", import.meta.url)), "../..");
const i = process.argv.indexOf("--dragline");
const dragline = resolve(i > 0 ? process.argv[i + 1] : join(repo, "target/debug/dragline"));
const runs = [["fourbar", "0.01"], ["dragline", "0.01"], ["dragline_swing", "0.01"], ["dragline", "0.001"], ["dragline_swing", "0.001"]];
const dir = mkdtempSync(join(tmpdir(), "dragline-open-"));
const { context, close } = await launch();
console.log("| model | dt | steps | size | open (median / max of 5) | one step |\n|---|---|---|---|---|---|");
for (const [model, dt] of runs) {
  const file = join(dir, `${model}-${dt}.html`);
  execFileSync(dragline, ["view", `models/${model}.loop`, "--t-end", "10", "--dt", dt, "--out", file], { cwd: repo, stdio: "pipe" });
  const times = [];
  let step = 0, steps = 0;
  for (let k = 0; k < 5; k++) {
    const { page, problems, openMs } = await open(context, file);
    if (problems.length) throw new Error(problems.join("\n"));
    times.push(openMs);
    if (k === 0) {
      [step, steps] = await page.evaluate(() => {
        const v = window.draglineViewer, n = v.data.t.length, t0 = performance.now();
        for (let j = 1; j <= 50; j++) v.setFrame(Math.floor((j * n) / 51));
        return [(performance.now() - t0) / 50, n];
      });
    }
    await page.close();
  }
  times.sort((a, b) => a - b);
  const kb = (statSync(file).size / 1024).toFixed(0);
  console.log(`| ${model} | ${dt} | ${steps} | ${kb} kB | ${times[2].toFixed(0)} / ${times[4].toFixed(0)} ms | ${step.toFixed(1)} ms |`);
}
await close();
rmSync(dir, { recursive: true, force: true });
