"use strict";
// The page: reads the embedded data, builds the tables, the 3D view with its controls and
// the linked plots (simulate, plan), or the sections and charts (validate).
(() => {
  const data = JSON.parse(document.getElementById("report-data").textContent);
  const el = (tag, cls, text) => {
    const e = document.createElement(tag);
    if (cls) e.className = cls;
    if (text !== undefined) e.textContent = text;
    return e;
  };
  const fmt = Charts.fmt;
  const api = { data, ready: false };
  window.nswristReport = api;

  const header = el("header");
  header.append(el("h1", null, `nswrist ${data.kind}: ${data.title}`));
  document.body.append(header);
  const main = el("main");
  document.body.append(main);

  function table(parent, title, rows) {
    const sec = el("section", "table");
    sec.append(el("h2", null, title));
    const t = el("table");
    for (const [k, v] of rows) {
      const tr = el("tr");
      tr.append(el("th", null, k), el("td", null, v));
      t.append(tr);
    }
    sec.append(t);
    parent.append(sec);
    return sec;
  }

  // A block of text with a button that copies it.
  // The clipboard API where the page may use it, else the selected text and execCommand;
  // the text is selected first either way, so Ctrl+C works whatever the browser allows.
  function copyable(parent, title, text, cls) {
    const sec = el("section", "copy");
    const h = el("h2", null, title);
    const button = el("button", "copy-button", "Copy");
    const pre = el("pre", cls, text);
    button.addEventListener("click", () => {
      const range = document.createRange();
      range.selectNodeContents(pre);
      const sel = window.getSelection();
      sel.removeAllRanges();
      sel.addRange(range);
      const done = () => { button.textContent = "Copied"; };
      try {
        if (navigator.clipboard && window.isSecureContext) {
          navigator.clipboard.writeText(text).then(done, () => { button.textContent = "Selected: press Ctrl+C"; });
        } else if (document.execCommand("copy")) {
          done();
        } else {
          button.textContent = "Selected: press Ctrl+C";
        }
      } catch (e) {
        button.textContent = "Selected: press Ctrl+C";
      }
    });
    h.append(button);
    sec.append(h, pre);
    parent.append(sec);
  }

  if (data.kind === "validate") {
    validatePage();
  } else {
    runPage();
  }
  api.ready = true;

  function validatePage() {
    const r = data.report;
    const verdict = el("p", r.passed ? "verdict pass" : "verdict fail", r.passed ? "PASSED" : "FAILED");
    main.append(verdict);
    main.append(el("p", "note", `seed ${r.seed}, samples ${r.samples}${r.quick ? ", quick" : ""}, base scenario ${r.scenario}${r.fault ? ", injected fault " + r.fault : ""}. ${r.timing_note}.`));
    const sum = el("table", "sections");
    const head = el("tr");
    for (const c of ["section", "verdict", "trials", "first failure"]) head.append(el("th", null, c));
    sum.append(head);
    for (const s of r.sections) {
      const tr = el("tr");
      const v = s.judged ? (s.passed ? "pass" : "FAIL") : (s.passed ? "reported (not judged)" : "not run (not judged)");
      const link = el("a", null, s.name);
      link.href = `#section-${s.name}`;
      const name = el("td"); name.append(link);
      tr.append(name, el("td", s.judged ? (s.passed ? "pass" : "fail") : "info", v), el("td", null, String(s.trials)), el("td", null, s.first_failure || ""));
      sum.append(tr);
    }
    main.append(sum);
    const charts = el("section", "charts");
    charts.append(el("h2", null, "Figures (hover for values)"));
    const grid = el("div", "chart-grid");
    charts.append(grid);
    main.append(charts);
    // Every cell first, so each chart measures its final width.
    const cells = data.charts.map(() => {
      const cell = el("div", "chart-cell");
      grid.append(cell);
      return cell;
    });
    api.charts = data.charts.map((c, i) => Charts.validationChart(cells[i], c));
    for (const s of r.sections) {
      const sec = el("section", "check");
      sec.id = `section-${s.name}`;
      const v = s.judged ? (s.passed ? "pass" : "FAIL") : "not judged";
      const h = el("h2", null, `${s.name}: `);
      h.append(el("span", s.judged ? (s.passed ? "pass" : "fail") : "info", v));
      sec.append(h, el("p", null, `${s.trials} trials`));
      const cols = el("div", "cols");
      sec.append(cols);
      if (s.thresholds.length) {
        const box = el("div");
        box.append(el("h3", null, "Thresholds"));
        const ul = el("ul");
        for (const t of s.thresholds) ul.append(el("li", null, t));
        box.append(ul);
        cols.append(box);
      }
      const rows = [];
      flatten("", s.figures, rows);
      if (rows.length) table(cols, "Figures", rows);
      // Tables of the section (e.g. sampling: one row per law and sample period).
      for (const t of s.tables || []) {
        const box = el("section", "table wide");
        box.append(el("h3", null, t.title));
        const tab = el("table", "grid");
        const head = el("tr");
        for (const c of t.columns) head.append(el("th", null, c));
        tab.append(head);
        for (const r of t.rows) {
          const tr = el("tr");
          for (const c of r) tr.append(el("td", null, c));
          tab.append(tr);
        }
        box.append(tab);
        sec.append(box);
      }
      if (s.judged && !s.passed) {
        // The failing trial's own scenario or inputs when the check gives them, else the
        // base scenario; each headed by the command that repeats the whole validation.
        const repeat = `# the whole validation again: ${data.repeat}\n`;
        if (s.first_failure_scenario) {
          copyable(sec, "The failing trial's scenario (save as FILE.toml, run nswrist simulate --scenario FILE.toml)", repeat + s.first_failure_scenario, "failing-scenario");
        } else if (s.first_failure_inputs) {
          copyable(sec, "The failing trial's inputs", repeat + s.first_failure_inputs, "failing-inputs");
        } else {
          const text = `# ${s.name} failed: ${s.first_failure || "see the thresholds"}\n${repeat}${data.base_scenario}`;
          copyable(sec, "Failing run: the base scenario and the command that repeats it", text, "base-scenario");
        }
      }
      main.append(sec);
    }
  }

  // Nested figures as "a.b.c" rows.
  function flatten(prefix, v, rows) {
    if (v === null || v === undefined) { if (prefix) rows.push([prefix, "–"]); return; }
    if (Array.isArray(v)) {
      if (v.length <= 8 && v.every((x) => typeof x !== "object" || x === null)) rows.push([prefix, v.map((x) => (typeof x === "number" ? fmt(x) : String(x))).join(", ")]);
      else v.forEach((x, i) => flatten(`${prefix}[${i}]`, x, rows));
      return;
    }
    if (typeof v === "object") {
      for (const k of Object.keys(v)) flatten(prefix ? `${prefix}.${k}` : k, v[k], rows);
      return;
    }
    rows.push([prefix, typeof v === "number" ? fmt(v) : String(v)]);
  }

  function runPage() {
    const F = data.frames;
    const n = F.t.length;
    const t0 = data.t0, T = data.t_end;
    const layout = el("div", "layout");
    const left = el("div", "view");
    const right = el("div", "plots");
    layout.append(left, right);
    main.append(layout);

    const canvas = el("canvas");
    canvas.id = "scene";
    canvas.width = 620;
    canvas.height = 520;
    left.append(canvas);
    const controls = el("div", "controls");
    const play = el("button", null, "▶ play");
    play.id = "play";
    const speed = el("select");
    speed.id = "speed";
    for (const s of [0.1, 0.25, 0.5, 1, 2, 5, 10]) {
      const o = el("option", null, `${s}×`);
      o.value = String(s);
      if (s === 1) o.selected = true;
      speed.append(o);
    }
    const slider = el("input");
    slider.id = "slider";
    slider.type = "range";
    slider.min = String(t0);
    slider.max = String(T);
    slider.step = "any";
    slider.value = String(t0);
    controls.append(play, speed, slider);
    left.append(controls);
    const info = el("div", "info");
    const timeText = el("div", null); timeText.id = "time";
    const stageText = el("div", null); stageText.id = "stage";
    const anglesText = el("div", null); anglesText.id = "angles";
    const limbText = el("div", null); limbText.id = "limbs";
    info.append(timeText, stageText, anglesText, limbText);
    left.append(info);
    left.append(el("p", "note", "Drag to orbit, wheel to zoom. Limbs are coloured by the share of the stroke they use (blue: shortest, red: longest, magenta: outside). Orange: the roller's contact line on the sphere." + (F.estimate ? " Dashed: the estimated pose." : "")));

    const scene = new View3D.Scene(canvas, data.scene);
    const rotations = [];
    for (let k = 0; k < n; k++) rotations.push(View3D.rotation(F.alpha[k], F.beta[k], F.gamma[k]));
    scene.setTrail(rotations);

    // Orbit and zoom.
    let drag = null;
    canvas.addEventListener("mousedown", (e) => { drag = { x: e.clientX, y: e.clientY }; });
    window.addEventListener("mouseup", () => { drag = null; });
    window.addEventListener("mousemove", (e) => {
      if (!drag) return;
      const cam = scene.camera;
      cam.yaw -= 0.01 * (e.clientX - drag.x);
      cam.pitch = Math.max(-1.45, Math.min(1.45, cam.pitch + 0.01 * (e.clientY - drag.y)));
      drag = { x: e.clientX, y: e.clientY };
      render();
    });
    canvas.addEventListener("wheel", (e) => {
      e.preventDefault();
      const cam = scene.camera;
      cam.dist = Math.max(0.2 * scene.reach, Math.min(20 * scene.reach, cam.dist * Math.exp(0.001 * e.deltaY)));
      render();
    }, { passive: false });

    const seek = (t) => setTime(t);
    const plots = data.plots.map((p) => {
      const box = el("div", "plot");
      right.append(box);
      return new Charts.TimePlot(box, p, [t0, T], data.stages, seek);
    });

    for (const t of data.tables) table(main, t.title, t.rows);
    copyable(main, data.kind === "plan" ? "The plan request" : "The resolved scenario (TOML)", data.scenario_toml);

    let time = t0;
    let playing = false;
    let last = null;

    // The pose at time t: angles interpolated between the two nearest frames.
    function poseAt(t) {
      let lo = 0, hi = n - 1;
      if (t <= F.t[0]) hi = 0;
      while (hi - lo > 1) { const mid = (lo + hi) >> 1; if (F.t[mid] <= t) lo = mid; else hi = mid; }
      const span = F.t[hi] - F.t[lo];
      const w = span > 0 ? Math.min(1, Math.max(0, (t - F.t[lo]) / span)) : 0;
      const mix = (a) => a[lo] + w * (a[hi] - a[lo]);
      const est = F.estimate ? [mix(F.estimate.alpha), mix(F.estimate.beta), mix(F.estimate.gamma)] : null;
      return {
        index: w < 0.5 ? lo : hi,
        euler: [mix(F.alpha), mix(F.beta), mix(F.gamma)],
        estimate: est && est.every(Number.isFinite) ? est : null,
        lengths: F.lengths ? [mix(F.lengths[0]), mix(F.lengths[1])] : null,
        stage: F.stage[w < 0.5 ? lo : hi],
      };
    }

    function render() {
      const pose = poseAt(time);
      scene.draw(pose);
      timeText.textContent = `t = ${time.toFixed(3)} s of ${T.toFixed(3)} s`;
      stageText.textContent = pose.stage ? `stage S${pose.stage}` : "stage –";
      const [a, b, g] = pose.euler;
      anglesText.textContent = `(α, β, γ) = (${a.toFixed(4)}, ${b.toFixed(4)}, ${g.toFixed(4)}) rad`;
      const joints = View3D.platformJoints(data.scene, pose.euler);
      const d = pose.lengths || joints.map((p, i) => Math.hypot(p[0] - data.scene.base[i][0], p[1] - data.scene.base[i][1], p[2] - data.scene.base[i][2]));
      limbText.textContent = `(d1, d2) = (${d[0].toFixed(4)}, ${d[1].toFixed(4)}) m`;
      for (const p of plots) p.draw(time);
    }

    function setTime(t) {
      time = Math.min(T, Math.max(t0, t));
      slider.value = String(time);
      render();
    }

    function tick(now) {
      if (!playing) return;
      if (last !== null) {
        time += ((now - last) / 1000) * Number(speed.value);
        if (time >= T) { time = T; pause(); }
        slider.value = String(time);
        render();
      }
      last = now;
      if (playing) requestAnimationFrame(tick);
    }
    function start() {
      if (time >= T) time = t0;
      playing = true; last = null; play.textContent = "❚❚ pause";
      requestAnimationFrame(tick);
    }
    function pause() { playing = false; play.textContent = "▶ play"; }
    play.addEventListener("click", () => (playing ? pause() : start()));
    slider.addEventListener("input", () => { setTime(Number(slider.value)); });

    Object.assign(api, {
      time: () => time,
      setTime,
      playing: () => playing,
      platformJoints: (euler) => View3D.platformJoints(data.scene, euler),
      project: (p) => scene.camera.project(p, canvas.width, canvas.height),
    });
    render();
  }
})();
