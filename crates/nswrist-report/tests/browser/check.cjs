// Opens a report.html from disk in headless Chromium (playwright-core) and checks it.
// Usage: node check.cjs <playwright-core dir> <chromium> <report.html> <run|validate> <screenshot.png>
// Prints one JSON line of findings; exits 0 when it could run the checks (the Rust test
// judges the findings), 2 when it could not.
"use strict";
const [, , pwDir, chromium, file, kind, shot] = process.argv;
const { chromium: browserType } = require(pwDir);
const url = require("url");

(async () => {
  const browser = await browserType.launch({
    executablePath: chromium,
    args: [
      "--headless", "--no-sandbox", "--disable-gpu", "--no-first-run",
      "--disable-background-networking", "--disable-component-update", "--disable-sync",
    ],
  });
  const out = { console_errors: [], console_warnings: [], page_errors: [], requests: [] };
  try {
    const page = await browser.newPage({ viewport: { width: 1400, height: 1000 } });
    const pageUrl = url.pathToFileURL(file).href;
    page.on("console", (m) => {
      if (m.type() === "error") out.console_errors.push(m.text());
      // Chromium warns about this script's own repeated getImageData reads.
      else if (m.type() === "warning") out.console_warnings.push(m.text());
    });
    page.on("pageerror", (e) => out.page_errors.push(String(e)));
    page.on("request", (r) => { if (r.url() !== pageUrl) out.requests.push(r.url()); });
    await page.goto(pageUrl);
    await page.waitForFunction(() => window.nswristReport && window.nswristReport.ready, null, { timeout: 10000 });

    // Distinct colours in a canvas: a blank one has one.
    const colours = (sel) => page.$eval(sel, (c) => {
      const d = c.getContext("2d").getImageData(0, 0, c.width, c.height).data;
      const seen = new Set();
      for (let i = 0; i < d.length; i += 4 * 7) seen.add((d[i] << 16) | (d[i + 1] << 8) | d[i + 2]);
      return seen.size;
    });
    // Keep a canvas' pixels in the page; count the pixels that changed since.
    const pixels = (sel) => page.$eval(sel, (c) => { window.__snap = c.getContext("2d").getImageData(0, 0, c.width, c.height).data; return null; });
    const changed = (sel) => page.$eval(sel, (c) => {
      const a = window.__snap, b = c.getContext("2d").getImageData(0, 0, c.width, c.height).data;
      let n = 0;
      for (let i = 0; i < a.length; i += 4) if (a[i] !== b[i] || a[i + 1] !== b[i + 1] || a[i + 2] !== b[i + 2]) n++;
      return n;
    });

    if (kind === "run") {
      out.scene_colours = await colours("#scene");
      // JS rotation against Rust's R·B_i.
      out.joint_error = await page.evaluate(() => {
        const r = window.nswristReport;
        let worst = 0;
        for (const c of r.data.checkpoints) {
          const js = r.platformJoints(c.euler);
          for (let i = 0; i < 2; i++) for (let k = 0; k < 3; k++) worst = Math.max(worst, Math.abs(js[i][k] - c.joints[i][k]));
        }
        return { worst, count: r.data.checkpoints.length };
      });
      const T = await page.evaluate(() => window.nswristReport.data.t_end);
      const t0 = await page.evaluate(() => window.nswristReport.data.t0);
      // The slider, moved by its keyboard (Home: t0, End: T).
      await page.focus("#slider");
      await page.keyboard.press("Home");
      const timeStart = await page.textContent("#time");
      await pixels("#scene");
      await page.keyboard.press("End");
      const timeEnd = await page.textContent("#time");
      out.slider = { timeStart, timeEnd, changed_pixels: await changed("#scene"), t_after: await page.evaluate(() => window.nswristReport.time()), T, t0 };
      // Play from the start for a moment.
      await page.keyboard.press("Home");
      const t1 = await page.evaluate(() => window.nswristReport.time());
      await page.click("#play");
      await page.waitForTimeout(700);
      const t2 = await page.evaluate(() => window.nswristReport.time());
      await page.click("#play");
      out.play = { t1, t2, text: await page.textContent("#time") };
      // Click the middle of the first plot: the animation seeks there.
      const plot = await page.$(".plot canvas");
      const box = await plot.boundingBox();
      const left = 64, right = 12;
      const fx = 0.5;
      await page.mouse.click(box.x + left + fx * (box.width - left - right), box.y + box.height / 2);
      out.seek = { t: await page.evaluate(() => window.nswristReport.time()), expected: t0 + fx * (T - t0) };
      await page.mouse.move(box.x + left + 0.3 * (box.width - left - right), box.y + box.height / 2);
      out.hover = await page.$eval(".plot .tip", (t) => (t.style.display === "block" ? t.textContent : ""));
      // Orbit: a drag changes the picture.
      const sceneBox = await (await page.$("#scene")).boundingBox();
      await pixels("#scene");
      await page.mouse.move(sceneBox.x + 300, sceneBox.y + 250);
      await page.mouse.down();
      await page.mouse.move(sceneBox.x + 380, sceneBox.y + 270, { steps: 4 });
      await page.mouse.up();
      out.orbit_changed_pixels = await changed("#scene");
      await page.mouse.move(0, 0);
      await page.keyboard.press("Home");
      await page.evaluate(() => window.nswristReport.setTime(0.3 * window.nswristReport.data.t_end));
    } else {
      const charts = await page.$$(".charts canvas");
      out.charts = charts.length;
      out.chart_colours = [];
      out.chart_colours = await page.$$eval(".charts canvas", (cs) => cs.map((c) => {
        const d = c.getContext("2d").getImageData(0, 0, c.width, c.height).data;
        const seen = new Set();
        for (let i = 0; i < d.length; i += 4 * 7) seen.add((d[i] << 16) | (d[i + 1] << 8) | d[i + 2]);
        return seen.size;
      }));
      // Hover over every chart until one shows a read-out.
      out.hover = "";
      for (const c of charts) {
        await c.scrollIntoViewIfNeeded();
        const b = await c.boundingBox();
        for (let f = 0.1; f < 0.95 && !out.hover; f += 0.02) {
          await page.mouse.move(b.x + 64 + f * (b.width - 76), b.y + b.height - 40);
          out.hover = await page.evaluate(() => {
            const t = [...document.querySelectorAll(".charts .tip")].find((x) => x.style.display === "block");
            return t ? t.textContent : "";
          });
        }
        if (out.hover) break;
      }
      out.sections = await page.$$eval("section.check", (s) => s.length);
      out.verdict = await page.textContent(".verdict");
      out.copy_blocks = await page.$$eval("section.check pre", (p) => p.map((x) => x.textContent));
      out.scenario_blocks = await page.$$eval("section.check pre.failing-scenario", (p) => p.map((x) => x.textContent));
      out.inputs_blocks = await page.$$eval("section.check pre.failing-inputs", (p) => p.map((x) => x.textContent));
      // Click the first copy button: the clipboard or, where the page may not use it, the
      // selection; the findings keep the button's answer and what ended up selected.
      const button = await page.$("section.check .copy-button");
      if (button) {
        await button.scrollIntoViewIfNeeded();
        await button.click();
        await page.waitForFunction((b) => b.textContent !== "Copy", button, { timeout: 3000 }).catch(() => {});
        out.copy = await page.evaluate((b) => {
          const pre = b.closest("section.copy").querySelector("pre");
          const sel = window.getSelection();
          const range = sel.rangeCount ? sel.getRangeAt(0) : null;
          // The whole block selected: the range spans the <pre>'s contents.
          const selected = !!range && range.startContainer === pre && range.endContainer === pre
            && range.startOffset === 0 && range.endOffset === pre.childNodes.length;
          return { button: b.textContent, selected, selected_chars: String(sel).length, text_chars: pre.textContent.length, secure: window.isSecureContext };
        }, button);
        // Again without the clipboard API (a browser that does not offer it): the fallback.
        await page.evaluate((b) => {
          Object.defineProperty(navigator, "clipboard", { value: undefined, configurable: true });
          window.getSelection().removeAllRanges();
          b.textContent = "Copy";
        }, button);
        await button.click();
        out.copy_fallback = await page.evaluate((b) => ({ button: b.textContent, selected_chars: String(window.getSelection()).length }), button);
      }
      await page.mouse.move(0, 0);
      await page.evaluate(() => window.scrollTo(0, 0));
    }
    await page.screenshot({ path: shot, fullPage: false });
    out.screenshot = shot;
  } finally {
    await browser.close();
  }
  console.log(JSON.stringify(out));
})().catch((e) => {
  console.log(JSON.stringify({ fatal: String(e && e.stack || e) }));
  process.exit(2);
});
