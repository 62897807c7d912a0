"use strict";
// The 3D view of the wrist: vector helpers, an orbit camera with a perspective
// projection, and the scene drawn with the Canvas 2D API (painter's algorithm: every
// primitive carries the depth of its centre and is drawn far to near).
const View3D = (() => {
  const add = (a, b) => [a[0] + b[0], a[1] + b[1], a[2] + b[2]];
  const sub = (a, b) => [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
  const scale = (a, s) => [a[0] * s, a[1] * s, a[2] * s];
  const dot = (a, b) => a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
  const cross = (a, b) => [
    a[1] * b[2] - a[2] * b[1],
    a[2] * b[0] - a[0] * b[2],
    a[0] * b[1] - a[1] * b[0],
  ];
  const norm = (a) => Math.sqrt(dot(a, a));
  const unit = (a) => scale(a, 1 / norm(a));

  // R = Rz(gamma) Ry(beta) Rx(alpha), fixed XYZ Euler angles (eq. 1), row-major.
  function rotation(alpha, beta, gamma) {
    const ca = Math.cos(alpha), sa = Math.sin(alpha);
    const cb = Math.cos(beta), sb = Math.sin(beta);
    const cg = Math.cos(gamma), sg = Math.sin(gamma);
    return [
      [cg * cb, cg * sb * sa - sg * ca, cg * sb * ca + sg * sa],
      [sg * cb, sg * sb * sa + cg * ca, sg * sb * ca - cg * sa],
      [-sb, cb * sa, cb * ca],
    ];
  }
  const apply = (m, p) => [dot(m[0], p), dot(m[1], p), dot(m[2], p)];
  const applyT = (m, p) => [
    m[0][0] * p[0] + m[1][0] * p[1] + m[2][0] * p[2],
    m[0][1] * p[0] + m[1][1] * p[1] + m[2][1] * p[2],
    m[0][2] * p[0] + m[1][2] * p[1] + m[2][2] * p[2],
  ];

  // The platform joints R·B_i in base coordinates.
  function platformJoints(scene, euler) {
    const r = rotation(euler[0], euler[1], euler[2]);
    return scene.platform.map((b) => apply(r, b));
  }

  // An orbit camera about `target`, z up; yaw and pitch in radians, distance in metres.
  class Camera {
    constructor(target, dist) {
      this.target = target;
      this.yaw = -1.2;
      this.pitch = 0.32;
      this.dist = dist;
      this.fov = 0.8; // vertical field of view, rad
    }
    eye() {
      const cp = Math.cos(this.pitch);
      return add(this.target, scale([cp * Math.cos(this.yaw), cp * Math.sin(this.yaw), Math.sin(this.pitch)], this.dist));
    }
    // Screen coordinates (pixels) and depth of a point, for a w × h canvas; null behind.
    project(p, w, h) {
      const eye = this.eye();
      const f = unit(sub(this.target, eye));
      const r = unit(cross(f, [0, 0, 1]));
      const u = cross(r, f);
      const d = sub(p, eye);
      const z = dot(d, f);
      if (z < 1e-6) return null;
      const focal = (0.5 * h) / Math.tan(0.5 * this.fov);
      return { x: 0.5 * w + (focal * dot(d, r)) / z, y: 0.5 * h - (focal * dot(d, u)) / z, z, focal };
    }
  }

  // Blue (short) through green to red (long); outside the stroke: magenta.
  function strokeColor(share, alpha) {
    if (!(share >= 0 && share <= 1)) return `rgba(200,0,200,${alpha})`;
    const hue = 240 * (1 - share);
    return `hsla(${hue.toFixed(1)},80%,45%,${alpha})`;
  }

  class Scene {
    constructor(canvas, scene) {
      this.canvas = canvas;
      this.scene = scene;
      const reach = Math.max(...scene.base.map(norm), ...scene.platform.map(norm));
      this.camera = new Camera([0, 0, 0.4 * Math.min(scene.base[0][2], scene.base[1][2])], 3.1 * reach);
      this.reach = reach;
      this.trail = []; // the roller contact point in sphere (platform) coordinates
    }

    // The contact line: the points of the sphere that have touched the roller, kept in
    // the platform frame (R_k^T c for each frame k).
    setTrail(rotations) {
      const c = this.scene.roller;
      this.trail = rotations.map((m) => applyT(m, c));
    }

    draw(pose) {
      const cv = this.canvas;
      const ctx = cv.getContext("2d");
      const w = cv.width, h = cv.height;
      ctx.setTransform(1, 0, 0, 1, 0, 0);
      ctx.fillStyle = "#f7f8fa";
      ctx.fillRect(0, 0, w, h);
      const cam = this.camera;
      const P = (p) => cam.project(p, w, h);
      const items = [];
      // Declarations below are hoisted; platformItems uses them too.
      this.helpers = { polygon, segment, joint, cylinder };
      const s = this.scene;
      const rs = s.sphere_radius;
      const zBase = 0.5 * (s.base[0][2] + s.base[1][2]);

      // Base plate and base frame.
      const rBase = 1.35 * Math.max(...s.base.map((a) => Math.hypot(a[0], a[1])));
      const plate = [];
      for (let k = 0; k < 48; k++) {
        const a = (2 * Math.PI * k) / 48;
        plate.push([rBase * Math.cos(a), rBase * Math.sin(a), zBase]);
      }
      items.push(polygon(plate, "rgba(120,130,150,0.25)", "rgba(80,90,110,0.6)", 1e9));
      const axisLen = 0.5 * rBase;
      const o = [0, 0, zBase];
      items.push(segment(o, add(o, [axisLen, 0, 0]), "#c0392b", 2, "x_b"));
      items.push(segment(o, add(o, [0, axisLen, 0]), "#27ae60", 2, "y_b"));
      // The post that holds the sphere.
      items.push(segment(o, [0, 0, -rs], "#6b7280", 6));
      s.base.forEach((a, i) => items.push(joint(a, "#1f2937", `A${i + 1}`)));

      // The sphere, its roller (axis along x_b) and the contact line.
      items.push({ depth: null, at: [0, 0, 0], draw: (ctx) => drawSphere(ctx, P([0, 0, 0]), rs) });
      const rr = 0.35 * rs;
      const rc = add(s.roller, scale(unit(s.roller), rr));
      items.push(cylinder(add(rc, [-0.7 * rs, 0, 0]), add(rc, [0.7 * rs, 0, 0]), rr, "rgba(90,90,90,1)", null));
      const r = rotation(pose.euler[0], pose.euler[1], pose.euler[2]);
      const upto = Math.min(pose.index + 1, this.trail.length);
      for (let k = 1; k < upto; k++) {
        const a = scale(apply(r, this.trail[k - 1]), 1.01);
        const b = scale(apply(r, this.trail[k]), 1.01);
        items.push(segment(a, b, "#e67e22", 2.5));
      }

      // The platform (and the ghost of the estimate), the limbs.
      this.platformItems(items, r, pose.lengths, false);
      if (pose.estimate) {
        const re = rotation(pose.estimate[0], pose.estimate[1], pose.estimate[2]);
        this.platformItems(items, re, null, true);
      }

      for (const it of items) {
        if (it.depth === null) {
          const q = P(it.at);
          it.depth = q ? q.z : -1;
        }
      }
      items.sort((a, b) => b.depth - a.depth);
      for (const it of items) it.draw(ctx, P);

      function polygon(points, fill, stroke, depth, dash) {
        return {
          depth: depth === undefined ? null : depth,
          at: scale(points.reduce((acc, p) => add(acc, p), [0, 0, 0]), 1 / points.length),
          draw: (ctx, P) => {
            const q = points.map(P);
            if (q.some((x) => !x)) return;
            ctx.beginPath();
            q.forEach((x, i) => (i ? ctx.lineTo(x.x, x.y) : ctx.moveTo(x.x, x.y)));
            ctx.closePath();
            ctx.fillStyle = fill;
            ctx.fill();
            ctx.setLineDash(dash ? [5, 4] : []);
            ctx.strokeStyle = stroke;
            ctx.lineWidth = 1.2;
            ctx.stroke();
            ctx.setLineDash([]);
          },
        };
      }
      function segment(a, b, color, width, label, dash) {
        return {
          depth: null,
          at: scale(add(a, b), 0.5),
          draw: (ctx, P) => {
            const p = P(a), q = P(b);
            if (!p || !q) return;
            ctx.strokeStyle = color;
            ctx.lineWidth = width;
            ctx.setLineDash(dash ? [5, 4] : []);
            ctx.beginPath();
            ctx.moveTo(p.x, p.y);
            ctx.lineTo(q.x, q.y);
            ctx.stroke();
            ctx.setLineDash([]);
            if (label) {
              ctx.fillStyle = color;
              ctx.font = "12px sans-serif";
              ctx.fillText(label, q.x + 4, q.y - 4);
            }
          },
        };
      }
      function joint(p, color, label, ghost) {
        return {
          depth: null,
          at: p,
          draw: (ctx, P) => {
            const q = P(p);
            if (!q) return;
            const rad = Math.max(3, (q.focal * 0.012) / q.z);
            ctx.beginPath();
            ctx.arc(q.x, q.y, rad, 0, 2 * Math.PI);
            ctx.fillStyle = ghost ? "rgba(255,255,255,0.3)" : "#ffffff";
            ctx.fill();
            ctx.strokeStyle = color;
            ctx.lineWidth = 2;
            ctx.setLineDash(ghost ? [3, 3] : []);
            ctx.stroke();
            ctx.setLineDash([]);
            if (label) {
              ctx.fillStyle = color;
              ctx.font = "12px sans-serif";
              ctx.fillText(label, q.x + rad + 2, q.y + 4);
            }
          },
        };
      }
      function cylinder(a, b, radius, color, label, ghost) {
        return {
          depth: null,
          at: scale(add(a, b), 0.5),
          draw: (ctx, P) => drawCylinder(ctx, P(a), P(b), radius, color, label, ghost),
        };
      }
    }

    platformItems(items, r, lengths, ghost) {
      const s = this.scene;
      const { polygon, segment, joint, cylinder } = this.helpersFor();
      const zp = 0.5 * (s.platform[0][2] + s.platform[1][2]);
      const rp = 1.05 * Math.max(...s.platform.map((b) => Math.hypot(b[0], b[1])));
      const ring = [];
      for (let k = 0; k < 40; k++) {
        const a = (2 * Math.PI * k) / 40;
        ring.push(apply(r, [rp * Math.cos(a), rp * Math.sin(a), zp]));
      }
      const centre = apply(r, [0, 0, zp]);
      const alpha = ghost ? 0.25 : 0.9;
      items.push(polygon(ring, ghost ? "rgba(52,152,219,0.06)" : "rgba(52,152,219,0.22)", ghost ? "rgba(52,100,160,0.7)" : "rgba(30,80,140,0.9)", undefined, ghost));
      items.push(segment([0, 0, 0], centre, ghost ? "rgba(107,114,128,0.4)" : "#6b7280", 4, null, ghost));
      if (!ghost) {
        const len = 0.8 * rp;
        items.push(segment(centre, add(centre, apply(r, [len, 0, 0])), "#c0392b", 2.5, "x_p"));
        items.push(segment(centre, add(centre, apply(r, [0, len, 0])), "#27ae60", 2.5, "y_p"));
        items.push(segment(centre, add(centre, apply(r, [0, 0, len])), "#2c6fbb", 2.5, "z_p"));
      }
      const stroke = s.stroke;
      s.platform.forEach((bLocal, i) => {
        const b = apply(r, bLocal);
        const a = s.base[i];
        const d = lengths && Number.isFinite(lengths[i]) ? lengths[i] : norm(sub(b, a));
        const share = stroke ? (d - stroke[0]) / (stroke[1] - stroke[0]) : 0.5;
        items.push(cylinder(a, b, 0.011, strokeColor(share, alpha), ghost ? null : `d${i + 1}`, ghost));
        items.push(joint(b, ghost ? "rgba(31,41,55,0.5)" : "#1f2937", ghost ? null : `B${i + 1}`, ghost));
      });
    }

    helpersFor() {
      // The helpers are closures made by draw(); platformItems runs inside draw().
      if (!this.helpers) throw new Error("platformItems outside draw");
      return this.helpers;
    }
  }

  function drawSphere(ctx, c, radius) {
    if (!c) return;
    const rad = (c.focal * radius) / c.z;
    const g = ctx.createRadialGradient(c.x - 0.35 * rad, c.y - 0.35 * rad, 0.1 * rad, c.x, c.y, rad);
    g.addColorStop(0, "#fdfdfd");
    g.addColorStop(1, "#8c96a8");
    ctx.beginPath();
    ctx.arc(c.x, c.y, rad, 0, 2 * Math.PI);
    ctx.fillStyle = g;
    ctx.fill();
    ctx.strokeStyle = "rgba(60,70,90,0.6)";
    ctx.lineWidth = 1;
    ctx.stroke();
  }

  // A cylinder seen from outside: a quad between the two projected end discs, shaded
  // across its width, with round ends.
  function drawCylinder(ctx, p, q, radius, color, label, ghost) {
    if (!p || !q) return;
    const dx = q.x - p.x, dy = q.y - p.y;
    const len = Math.hypot(dx, dy) || 1;
    const nx = -dy / len, ny = dx / len;
    const wp = Math.max(1.5, (p.focal * radius) / p.z);
    const wq = Math.max(1.5, (q.focal * radius) / q.z);
    const g = ctx.createLinearGradient(p.x + nx * wp, p.y + ny * wp, p.x - nx * wp, p.y - ny * wp);
    g.addColorStop(0, "rgba(255,255,255,0.55)");
    g.addColorStop(0.35, color);
    g.addColorStop(1, "rgba(0,0,0,0.35)");
    ctx.beginPath();
    ctx.moveTo(p.x + nx * wp, p.y + ny * wp);
    ctx.lineTo(q.x + nx * wq, q.y + ny * wq);
    ctx.lineTo(q.x - nx * wq, q.y - ny * wq);
    ctx.lineTo(p.x - nx * wp, p.y - ny * wp);
    ctx.closePath();
    ctx.fillStyle = color;
    ctx.fill();
    if (!ghost) {
      ctx.fillStyle = g;
      ctx.fill();
    }
    ctx.setLineDash(ghost ? [5, 4] : []);
    ctx.strokeStyle = ghost ? "rgba(40,40,40,0.5)" : "rgba(0,0,0,0.45)";
    ctx.lineWidth = 1;
    ctx.stroke();
    ctx.setLineDash([]);
    if (label) {
      ctx.fillStyle = "#111827";
      ctx.font = "12px sans-serif";
      ctx.fillText(label, 0.5 * (p.x + q.x) + nx * (wp + 6), 0.5 * (p.y + q.y) + ny * (wp + 6));
    }
  }

  return { rotation, apply, platformJoints, Camera, Scene, strokeColor };
})();
